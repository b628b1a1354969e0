//! The shelter: a game-like scene in pixel units. Rain falls on a house, whose roof stops it, and
//! on a campfire, which it puts out; a torch beside the fire boils the rain that touches it into
//! steam.

use bevy::prelude::*;

use super::{EffectSpec, SceneParams, annihilate_all, world};
use crate::rules::colliders::{ColliderOutcome, ColliderRule, IpsCollider};
use crate::sim::presets;

/// Pixels per thesis unit in the shelter: the thesis world is 1280 × 720 pixels.
pub const SHELTER_UNITS: f32 = 360.0;

/// Where the house stands (thesis units): its roof's two slopes meet above this point.
pub const HOUSE: Vec2 = Vec2::new(-0.8, -0.35);

/// Where the campfire burns (thesis units).
pub const CAMPFIRE: Vec2 = Vec2::new(0.7, -0.85);

/// Where the torch stands in the headless scene (thesis units).
pub const TORCH: Vec2 = Vec2::new(0.35, -0.45);

impl EffectSpec {
    /// The shelter, in pixels ([`SHELTER_UNITS`] a thesis unit): rain over the whole world
    /// (capacity and rate times `params.scale`), a campfire the rain puts out (its rules notify:
    /// `fire+rain` under exact methods, `fire dies` and `rain dies` under the probabilistic one,
    /// so the game hears every drop that hits the fire), a house whose roof (two sloped
    /// colliders, "roof stops rain") kills the rain, and a torch collider that turns rain into
    /// steam ("torch boils rain", whose hits notify).
    pub fn shelter(params: SceneParams) -> EffectSpec {
        let bounds = world(&params);
        let fire = presets::thesis::fire().at(CAMPFIRE);
        let mut steam = presets::thesis::steam();
        steam.emitter = None;
        let slope = |side: f32| {
            let at = HOUSE + Vec2::new(side * 0.2, 0.0);
            let t = Transform::from_translation(at.extend(0.0))
                .with_rotation(Quat::from_rotation_z(-side * 0.35));
            (IpsCollider::rect("roof", Vec2::new(0.23, 0.015)), t)
        };
        let torch = (
            IpsCollider::circle("torch", 0.08),
            Transform::from_translation(TORCH.extend(0.0)),
        );
        let mut rules = annihilate_all(&["fire", "rain"]);
        for r in &mut rules {
            r.notify = true;
        }
        EffectSpec {
            name: "shelter".into(),
            bounds,
            systems: vec![
                Self::scale(fire, params.scale),
                Self::scale(presets::thesis::rain(bounds), params.scale),
                Self::scale(steam, params.scale),
            ],
            rules,
            colliders: vec![slope(-1.0), slope(1.0), torch],
            collider_rules: vec![
                ColliderRule::new("roof stops rain", "rain", "roof", ColliderOutcome::Die),
                ColliderRule::new(
                    "torch boils rain",
                    "rain",
                    "torch",
                    ColliderOutcome::TurnInto("steam".into()),
                )
                .notify(),
            ],
            cell_size: Some(crate::config::THESIS_CELL_SIZE),
            method: None,
            air: None,
            uses: Vec::new(),
            fields: Vec::new(),
        }
        .scaled(SHELTER_UNITS)
    }
}
