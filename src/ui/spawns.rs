//! One section per spawn rule: on/off, how many, and what the new particles take.

use bevy::prelude::*;
use bevy_egui::egui;

use super::panel::PanelState;
use super::widgets;
use crate::rules::spawns::{MAX_SPAWN_COUNT, SpawnOn, SpawnRule, SpawnRules};

/// The spawn rules under one collapsing heading (none without rules).
pub(super) fn spawn_sections(ui: &mut egui::Ui, world: &mut World, state: &mut PanelState) {
    let Some(rules) = world.get_resource::<SpawnRules>() else {
        return;
    };
    let list = rules.rules().to_vec();
    if list.is_empty() {
        return;
    }
    egui::CollapsingHeader::new(format!("Spawns ({})", list.len()))
        .id_salt("ips-spawns")
        .show(ui, |ui| {
            for (index, rule) in list.into_iter().enumerate() {
                let when = match rule.on {
                    SpawnOn::Death { .. } => "dies",
                    SpawnOn::Birth => "is born",
                    SpawnOn::Alive => "lives (each tick)",
                };
                let heading = format!("{} — {} {when} → {}", rule.name, rule.from, rule.emit);
                egui::CollapsingHeader::new(heading)
                    .id_salt(("ips-spawn", index, &rule.name))
                    .show(ui, |ui| {
                        let mut edited = rule.clone();
                        if spawn_controls(ui, &mut edited) {
                            let result = world.resource_mut::<SpawnRules>().set(index, edited);
                            state.check(result);
                        }
                    });
            }
        });
}

/// The rule's editable fields; returns whether any changed.
fn spawn_controls(ui: &mut egui::Ui, rule: &mut SpawnRule) -> bool {
    let mut changed = ui.checkbox(&mut rule.enabled, "enabled").changed();
    changed |= ui
        .horizontal(|ui| {
            let label = ui.label("particles each");
            let drag = egui::DragValue::new(&mut rule.count).range(0..=MAX_SPAWN_COUNT);
            ui.add(drag.speed(0.2)).labelled_by(label.id).changed()
        })
        .inner;
    changed |= widgets::number(
        ui,
        "inherits its velocity ×",
        &mut rule.inherit_velocity,
        -2.0..=2.0,
        0.01,
    );
    changed |= ui
        .checkbox(&mut rule.inherit_color, "takes its colour")
        .changed();
    changed
}
