//! One section per force rule: on/off, the radius, and each part (separation, pressure,
//! viscosity, cohesion, friction); the solver's iterations, substeps (the least and the most) and
//! neighbour cap; what the
//! pass did.

use core::ops::RangeInclusive;

use bevy::prelude::*;
use bevy_egui::egui;

use super::panel::PanelState;
use super::widgets;
use crate::rules::forces::{
    ForceRule, ForceRules, ForceSolver, ForceStats, MAX_FORCE_ITERATIONS, MAX_FORCE_NEIGHBOURS,
    MAX_FORCE_SUBSTEPS, Pressure, Viscosity,
};

/// The force rules and the solver under one collapsing heading (none without rules).
pub(super) fn force_sections(ui: &mut egui::Ui, world: &mut World, state: &mut PanelState) {
    let Some(rules) = world.get_resource::<ForceRules>() else {
        return;
    };
    let list = rules.rules().to_vec();
    if list.is_empty() {
        return;
    }
    let stats = world
        .get_resource::<ForceStats>()
        .cloned()
        .unwrap_or_default();
    egui::CollapsingHeader::new(format!("Forces ({})", list.len()))
        .id_salt("ips-forces")
        .show(ui, |ui| {
            ui.label(format!(
                "{} particles · {:.1} neighbours each",
                stats.particles,
                stats.neighbours_each()
            ));
            let plural = if stats.substeps == 1 { "" } else { "s" };
            ui.label(format!(
                "fastest {:.0} · capped {} · {} substep{plural}",
                stats.max_speed, stats.capped, stats.substeps
            ));
            solver_controls(ui, world, state);
            for (index, rule) in list.into_iter().enumerate() {
                let (a, b) = &rule.between;
                egui::CollapsingHeader::new(format!("{} — {a} · {b}", rule.name))
                    .id_salt(("ips-force", index, &rule.name))
                    .show(ui, |ui| {
                        let mut edited = rule.clone();
                        if force_controls(ui, &mut edited) {
                            let result = world.resource_mut::<ForceRules>().set(index, edited);
                            state.check(result);
                        }
                    });
            }
        });
}

/// The solver's iterations, substeps (the least and the most) and neighbour cap.
fn solver_controls(ui: &mut egui::Ui, world: &mut World, state: &mut PanelState) {
    let mut solver = world
        .get_resource::<ForceSolver>()
        .copied()
        .unwrap_or_default();
    let its = 1..=MAX_FORCE_ITERATIONS;
    let mut changed = whole(ui, "iterations", &mut solver.iterations, its);
    let subs = 1..=MAX_FORCE_SUBSTEPS;
    changed |= whole(ui, "substeps", &mut solver.substeps, subs.clone());
    changed |= whole(ui, "most substeps", &mut solver.max_substeps, subs);
    let cap = 4..=MAX_FORCE_NEIGHBOURS;
    changed |= whole(ui, "most neighbours", &mut solver.max_neighbours, cap);
    if changed {
        let result = solver.validate();
        if result.is_ok() {
            world.insert_resource(solver);
        }
        state.check(result);
    }
}

/// `name [value]`: a whole number in `range`, dragged or typed.
fn whole(ui: &mut egui::Ui, name: &str, value: &mut u32, range: RangeInclusive<u32>) -> bool {
    ui.horizontal(|ui| {
        let label = ui.label(name);
        let r = ui.add(egui::DragValue::new(value).range(range).speed(0.05));
        r.labelled_by(label.id).changed()
    })
    .inner
}

/// The rule's editable fields; returns whether any changed.
fn force_controls(ui: &mut egui::Ui, rule: &mut ForceRule) -> bool {
    let reach = 10.0 * rule.radius.max(1.0);
    let mut changed = ui.checkbox(&mut rule.enabled, "enabled").changed();
    changed |= widgets::number(ui, "radius", &mut rule.radius, 1e-3..=reach, 0.05);
    changed |= widgets::number(ui, "separation", &mut rule.separation, 0.0..=1.0, 0.005);
    changed |= widgets::number(ui, "cohesion", &mut rule.cohesion, 0.0..=1e6, 10.0);
    changed |= widgets::number(ui, "friction", &mut rule.friction, 0.0..=10.0, 0.01);
    changed |= optional(
        ui,
        "pressure",
        &mut rule.pressure,
        default_pressure,
        |ui, p| {
            widgets::number(ui, "rest density", &mut p.rest_density, 1e-3..=1e3, 0.01)
                | widgets::number(ui, "stiffness", &mut p.stiffness, 0.0..=1e7, 10.0)
                | widgets::number(ui, "near stiffness", &mut p.near_stiffness, 0.0..=1e7, 10.0)
        },
    );
    changed |= optional(
        ui,
        "viscosity",
        &mut rule.viscosity,
        default_viscosity,
        |ui, v| {
            widgets::number(ui, "linear", &mut v.linear, 0.0..=1e4, 0.1)
                | widgets::number(ui, "quadratic", &mut v.quadratic, 0.0..=1e2, 0.001)
        },
    );
    changed
}

fn default_pressure() -> Pressure {
    Pressure {
        rest_density: 1.5,
        stiffness: 8000.0,
        near_stiffness: 16000.0,
    }
}

fn default_viscosity() -> Viscosity {
    Viscosity {
        linear: 15.0,
        quadratic: 0.04,
    }
}

/// A part that may be off: a checkbox, and its controls while it is on.
fn optional<T>(
    ui: &mut egui::Ui,
    name: &str,
    part: &mut Option<T>,
    fresh: fn() -> T,
    controls: impl FnOnce(&mut egui::Ui, &mut T) -> bool,
) -> bool {
    let mut on = part.is_some();
    let mut changed = ui.checkbox(&mut on, name).changed();
    if changed {
        *part = on.then(fresh);
    }
    if let Some(p) = part {
        changed |= ui.indent(name, |ui| controls(ui, p)).inner;
    }
    changed
}
