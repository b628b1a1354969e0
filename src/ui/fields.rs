//! The fields in the panel: the air (wind, lift), each field's figures and parameters, and which
//! field the renderer draws as a colour map.

use bevy::prelude::*;
use bevy_egui::egui;

use super::panel::PanelState;
use super::widgets;
use crate::fields::{AirSpec, FieldEdges, FieldSpec, Fields, MAX_FIELD_RATE};
use crate::render::FieldOverlay;

/// "Fields (N)": the air, then per field its total and maximum, its conductivity, relaxation,
/// ambient value and edges, and whether it is drawn; nothing without fields. Every edit goes
/// through the fields' own checks ([`Fields::set_air`], [`Fields::replace`]); a refused one is
/// shown and the last good value stays.
pub(super) fn field_sections(ui: &mut egui::Ui, world: &mut World, state: &mut PanelState) {
    let Some(fields) = world.get_resource::<Fields>().filter(|f| !f.is_empty()) else {
        return;
    };
    let air = fields.air().clone();
    let specs: Vec<(FieldSpec, f64, f32)> = fields
        .iter()
        .map(|f| (f.spec().clone(), f.total(), f.max()))
        .collect();
    egui::CollapsingHeader::new(format!("Fields ({})", specs.len()))
        .id_salt("ips-fields")
        .show(ui, |ui| {
            air_controls(ui, world, state, air);
            overlay_controls(ui, world);
            for (spec, total, max) in specs {
                ui.label(format!("{}: total {total:.3}, max {max:.2}", spec.name));
                field_controls(ui, world, state, spec);
            }
        });
}

/// The wind and, when a field lifts the air, the lift and its drag.
fn air_controls(ui: &mut egui::Ui, world: &mut World, state: &mut PanelState, air: AirSpec) {
    let mut edited = air;
    let w = &mut edited.wind;
    let mut changed = widgets::number(ui, "wind x", &mut w.x, -1e4..=1e4, 0.1);
    changed |= widgets::number(ui, "wind y", &mut w.y, -1e4..=1e4, 0.1);
    if edited.lift_field.is_some() {
        let rates = 0.0..=MAX_FIELD_RATE;
        changed |= widgets::number(ui, "air lift", &mut edited.lift, rates.clone(), 0.001);
        changed |= widgets::number(ui, "air drag", &mut edited.drag, rates, 0.01);
    }
    if changed && let Some(mut fields) = world.get_resource_mut::<Fields>() {
        state.check(fields.set_air(edited));
    }
}

/// Whether the drawn field goes over the particles (with a renderer); greyed out while no field
/// is drawn, so the rows below never move under the pointer.
fn overlay_controls(ui: &mut egui::Ui, world: &mut World) {
    let Some(mut overlay) = world.get_resource_mut::<FieldOverlay>() else {
        return;
    };
    let mut over = overlay.over_particles;
    let drawn = overlay.field.is_some();
    let check = egui::Checkbox::new(&mut over, "draw over the particles");
    if ui.add_enabled(drawn, check).changed() {
        overlay.over_particles = over;
    }
}

/// One field's parameters, and its "draw" toggle (one field is drawn at a time).
fn field_controls(ui: &mut egui::Ui, world: &mut World, state: &mut PanelState, spec: FieldSpec) {
    let name = spec.name.clone();
    let label = |what: &str| format!("{name}: {what}");
    if let Some(mut overlay) = world.get_resource_mut::<FieldOverlay>() {
        let mut drawn = overlay.field.as_deref() == Some(&*name);
        if ui.checkbox(&mut drawn, label("draw")).changed() {
            overlay.field = drawn.then(|| name.clone());
        }
    }
    let mut edited = spec;
    let rates = 0.0..=MAX_FIELD_RATE;
    let d = &mut edited.conductivity;
    let mut changed = widgets::number(ui, &label("conductivity"), d, rates.clone(), 0.001);
    let k = &mut edited.relaxation;
    changed |= widgets::number(ui, &label("relaxation"), k, rates, 0.01);
    let a = &mut edited.ambient;
    changed |= widgets::number(ui, &label("ambient"), a, -1e6..=1e6, 0.1);
    let mut closed = edited.edges == FieldEdges::Closed;
    if ui.checkbox(&mut closed, label("closed edges")).changed() {
        edited.edges = if closed {
            FieldEdges::Closed
        } else {
            FieldEdges::Ambient
        };
        changed = true;
    }
    if changed && let Some(mut fields) = world.get_resource_mut::<Fields>() {
        state.check(fields.replace(edited));
    }
}
