//! The game's colliders in the panel: each collider rule (on/off, notify, the outcome's amount)
//! and each collider's size.

use bevy::prelude::*;
use bevy_egui::egui;

use super::panel::PanelState;
use super::widgets;
use crate::rules::colliders::{ColliderOutcome, ColliderRules, ColliderShape, IpsCollider};

/// "Colliders (N)": one section per collider rule, then the colliders' sizes; nothing without
/// collider rules or colliders.
pub(super) fn collider_sections(ui: &mut egui::Ui, world: &mut World, state: &mut PanelState) {
    let rules = world
        .get_resource::<ColliderRules>()
        .map(|r| r.rules().to_vec())
        .unwrap_or_default();
    let colliders: Vec<(Entity, IpsCollider)> = world
        .query::<(Entity, &IpsCollider)>()
        .iter(world)
        .map(|(e, c)| (e, c.clone()))
        .collect();
    if rules.is_empty() && colliders.is_empty() {
        return;
    }
    let heading = format!("Colliders ({} rules)", rules.len());
    egui::CollapsingHeader::new(heading)
        .id_salt("ips-colliders")
        .show(ui, |ui| {
            for (index, rule) in rules.into_iter().enumerate() {
                let mut edited = rule.clone();
                // Each switch says which rule it is (unique labels for tools and tests).
                let label = format!("{}: {} hits {}", rule.name, rule.subject, rule.group);
                let mut changed = ui.checkbox(&mut edited.enabled, label).changed();
                let notify = format!("{}: tell the game", rule.name);
                changed |= ui.checkbox(&mut edited.notify, notify).changed();
                changed |= outcome_amount(ui, &mut edited.outcome);
                if changed && let Some(mut all) = world.get_resource_mut::<ColliderRules>() {
                    state.check(all.set(index, edited));
                }
            }
            for (entity, collider) in colliders {
                collider_size(ui, world, entity, collider);
            }
        });
}

/// The amount of an outcome that has one (seconds of life lost, restitution).
fn outcome_amount(ui: &mut egui::Ui, outcome: &mut ColliderOutcome) -> bool {
    match outcome {
        ColliderOutcome::LoseLife { seconds } => {
            widgets::number(ui, "loses seconds", seconds, 0.0..=3600.0, 0.01)
        }
        ColliderOutcome::Bounce { restitution } => {
            widgets::number(ui, "restitution", restitution, 0.0..=1.0, 0.01)
        }
        other => {
            ui.label(format!("outcome: {other:?}").to_lowercase());
            false
        }
    }
}

/// A collider's radius or half size (in its entity's frame).
fn collider_size(ui: &mut egui::Ui, world: &mut World, entity: Entity, mut c: IpsCollider) {
    let name = format!("{} size", c.group);
    let changed = match &mut c.shape {
        ColliderShape::Circle { radius } => widgets::number(ui, &name, radius, 0.0..=1e6, 0.01),
        ColliderShape::Rect { half_size } => widgets::vec2(ui, &name, half_size, 0.0..=1e6, 0.01),
    };
    if changed {
        world.entity_mut(entity).insert(c);
    }
}
