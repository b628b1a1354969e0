//! The effect files' section: per running [`IpsEffect`], its file, whether what runs differs
//! from the file, Save (writes the running effect back, formatted) and Revert (back to the file).

use bevy::prelude::*;
use bevy_egui::egui;

use super::panel::PanelState;
use crate::effects::effect_to_ron;
use crate::effects::{EffectState, EffectStats, IpsEffect, capture_effect, save_effect};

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
    let Some(applied) = world.get::<EffectState>(effect).and_then(|s| s.applied()) else {
        ui.label("effect loading…");
        return;
    };
    let name = applied.name.to_string();
    let edited = capture_effect(world, effect)
        .is_some_and(|now| effect_to_ron(&now) != effect_to_ron(applied));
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
