//! The demo's scene: a campfire to keep alive under a storm, a torch the player carries, and
//! the heat they give the air.

use bevy::prelude::*;

use super::heat::{FLAME_HEAT, HEAT, heat_field, heat_rules};
use super::{EffectSpec, SceneParams, thesis_spec, world};
use crate::sim::{EmitterShape, ParticleBlend, UniformF32, presets};

/// The heat a torch flame gives the air, per second: half a campfire flame's, so the
/// torch melts and boils what it passes but cannot keep the campfire's bed warm by itself.
pub const TORCH_HEAT: f32 = FLAME_HEAT * 0.5;

/// The heat variant's rules, with rain boiling within a tenth of a second above 100° (it
/// falls through a torch's heat in about that) and snow melting within a quarter.
fn demo_rules() -> Vec<crate::rules::ReactionRule> {
    let mut rules = heat_rules();
    for r in &mut rules {
        let rate = match &*r.name {
            "rain boils" => 10.0,
            "snow melts" => 4.0,
            _ => continue,
        };
        if let crate::rules::Trigger::Field { per_second, .. } = &mut r.trigger {
            *per_second = rate;
        }
    }
    rules
}

impl EffectSpec {
    /// The demo's systems and chemistry: the campfire (6000), a torch drawn as light (1500 at
    /// 600/s, short-lived), rain and snow falling from the middle of the top edge (4000 each),
    /// steam (1500), both fires warming a heat field, and the heat variant's chemistry: rain
    /// and snow put the campfire out (not the torch), snow melts above 0°, rain boils above
    /// 100°, steam condenses below 60°.
    pub fn demo(params: SceneParams) -> EffectSpec {
        let b = world(&params);
        let campfire = presets::thesis::fire()
            .at(Vec2::new(0.0, b.min.y + 0.2))
            .with_capacity(6000)
            .with_deposit(HEAT, FLAME_HEAT);
        let mut torch = presets::thesis::fire()
            .named("torch")
            .with_capacity(1500)
            .with_draw_order(5)
            .with_blend(ParticleBlend::Additive);
        torch.template.lifetime = UniformF32::new(0.4, 1.2);
        torch.template.velocity_y = UniformF32::new(0.1, 0.3);
        torch.template.size = UniformF32::new(0.015, 0.035);
        torch = torch
            .with_rate(600.0)
            .at(Vec2::new(0.6, -0.2))
            .with_deposit(HEAT, TORCH_HEAT);
        if let Some((e, _)) = &mut torch.emitter {
            e.shape = EmitterShape::Point {
                spread: Vec2::splat(0.02),
            };
        }
        let mut rain = presets::thesis::rain(b).with_capacity(4000);
        let mut snow = presets::thesis::snow(b).with_capacity(4000);
        for (p, half) in [(&mut rain, 0.45), (&mut snow, 0.6)] {
            if let Some((e, pos)) = &mut p.emitter {
                e.shape = EmitterShape::Line {
                    start: Vec2::new(-half, 0.0),
                    end: Vec2::new(half, 0.0),
                };
                *pos = Vec2::new(0.0, b.max.y);
            }
        }
        let steam = presets::thesis::steam().with_capacity(1500);
        EffectSpec {
            name: "demo".into(),
            bounds: b,
            systems: vec![campfire, torch, rain, snow, steam],
            rules: demo_rules(),
            fields: vec![heat_field()],
            ..thesis_spec()
        }
    }
}
