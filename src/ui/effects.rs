//! The effect files' section: per running [`IpsEffect`], its file, whether the panel has edited
//! it since it was loaded, saved or reverted, Save (writes the running effect back, formatted)
//! and Revert (back to the file).
//!
//! "Edited" is what the panel changed, not what the game changes at run time: after each of
//! its passes the panel notes every effect one of whose parts (or the rules, fields and world
//! they share) it changed in that pass, by Bevy's change ticks. Nothing is captured or
//! compared per frame.

use bevy::ecs::change_detection::{ComponentTicks, Tick};
use bevy::prelude::*;
use bevy_egui::egui;

use super::panel::PanelState;
use crate::config::{DetectionMethod, IpsConfig};
use crate::effects::{EffectParts, EffectState, EffectStats, IpsEffect, save_effect};
use crate::fields::Fields;
use crate::rules::ReactionRules;
use crate::rules::colliders::ColliderRules;

/// The effects the panel edited, each with its [`EffectState::baseline`] then: edited while the
/// effect has not become its file whole again since.
#[derive(Resource, Default)]
pub(crate) struct PanelEdits(Vec<(Entity, u64)>);

impl PanelEdits {
    fn edited(&self, effect: Entity, baseline: u64) -> bool {
        self.0.iter().any(|&(e, b)| e == effect && b == baseline)
    }
}

/// After a pass of the panel that began at change tick `start`: notes each effect that the pass
/// edited (a component of one of its parts changed, or a resource the effects share).
pub(super) fn note_edits(world: &mut World, start: Tick) {
    let now = world.change_tick();
    let changed = |t: Option<ComponentTicks>| t.is_some_and(|t| t.is_changed(start, now));
    let shared = changed(world.get_resource_change_ticks::<ReactionRules>())
        || changed(world.get_resource_change_ticks::<ColliderRules>())
        || changed(world.get_resource_change_ticks::<Fields>())
        || changed(world.get_resource_change_ticks::<IpsConfig>())
        || changed(world.get_resource_change_ticks::<DetectionMethod>());
    let mut effects = world.query::<(Entity, &EffectState, Option<&EffectParts>)>();
    let edited: Vec<(Entity, u64)> = effects
        .iter(world)
        .filter(|(_, _, parts)| {
            shared
                || parts
                    .is_some_and(|p| p.entities().iter().any(|&e| touched(world, e, start, now)))
        })
        .map(|(e, state, _)| (e, state.baseline()))
        .collect();
    if edited.is_empty() {
        return;
    }
    let mut edits = world.get_resource_or_init::<PanelEdits>();
    edits.0.retain(|(e, _)| !edited.iter().any(|(x, _)| x == e));
    edits.0.extend(edited);
}

/// Whether a component of `entity` changed after `start`.
fn touched(world: &World, entity: Entity, start: Tick, now: Tick) -> bool {
    let Ok(e) = world.get_entity(entity) else {
        return false;
    };
    e.archetype().components().iter().any(|&id| {
        e.get_change_ticks_by_id(id)
            .is_some_and(|t| t.is_changed(start, now))
    })
}

/// One line per effect with its buttons, and the last file error; nothing without effects.
pub(super) fn effect_sections(ui: &mut egui::Ui, world: &mut World, state: &mut PanelState) {
    let effects: Vec<Entity> = world
        .query_filtered::<Entity, With<IpsEffect>>()
        .iter(world)
        .collect();
    if effects.is_empty() {
        return;
    }
    for effect in effects {
        effect_line(ui, world, state, effect);
    }
    if let Some(stats) = world.get_resource::<EffectStats>() {
        ui.label(format!("reloads {}", stats.reloads));
        if let Some(line) = &stats.last_error {
            ui.colored_label(egui::Color32::LIGHT_RED, format!("file refused: {line}"));
        }
    }
    ui.separator();
}

/// `effect NAME (file) [edited] [Save] [Revert]`.
fn effect_line(ui: &mut egui::Ui, world: &mut World, state: &mut PanelState, effect: Entity) {
    let Some(state_of) = world.get::<EffectState>(effect) else {
        return;
    };
    let Some(applied) = state_of.applied() else {
        ui.label("effect loading…");
        return;
    };
    let name = applied.name.to_string();
    let edited = world
        .get_resource::<PanelEdits>()
        .is_some_and(|edits| edits.edited(effect, state_of.baseline()));
    let file = world
        .get::<IpsEffect>(effect)
        .and_then(|e| world.resource::<AssetServer>().get_path(e.handle.id()))
        .map_or_else(|| "(made in code)".to_string(), |p| p.to_string());
    ui.horizontal_wrapped(|ui| {
        ui.label(format!("effect {name}"));
        ui.weak(file);
    });
    // The buttons on a line of their own, first, so that they stay where they are when
    // "edited" appears after them.
    ui.horizontal(|ui| {
        if ui.button("Save").clicked() {
            match save_effect(world, effect) {
                Ok(path) => info!("tuning panel: saved effect '{name}' to {path}"),
                Err(e) => {
                    warn!("tuning panel: cannot save effect '{name}': {e}");
                    state.refusal = Some(format!("save: {e}"));
                }
            }
        }
        if ui.button("Revert").clicked() {
            IpsEffect::revert(world, effect);
        }
        if edited {
            ui.colored_label(egui::Color32::YELLOW, "edited");
        }
    });
}
