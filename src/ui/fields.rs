//! The fields in the panel: the wind, and each field's figures and parameters.

use bevy::prelude::*;
use bevy_egui::egui;

use super::panel::PanelState;
use super::widgets;
use crate::fields::{FieldSpec, Fields, MAX_FIELD_RATE};

/// "Fields (N)": the wind, then per field its total and maximum and its conductivity,
/// relaxation and ambient value; nothing without fields. Every edit goes through the fields'
/// own checks ([`Fields::set_wind`], [`Fields::replace`]); a refused one is shown and the
/// last good value stays.
pub(super) fn field_sections(ui: &mut egui::Ui, world: &mut World, state: &mut PanelState) {
    let Some(fields) = world.get_resource::<Fields>().filter(|f| !f.is_empty()) else {
        return;
    };
    let wind = fields.wind();
    let specs: Vec<(FieldSpec, f64, f32)> = fields
        .iter()
        .map(|f| (f.spec().clone(), f.total(), f.max()))
        .collect();
    egui::CollapsingHeader::new(format!("Fields ({})", specs.len()))
        .id_salt("ips-fields")
        .show(ui, |ui| {
            let mut w = wind;
            let mut changed = widgets::number(ui, "wind x", &mut w.x, -1e4..=1e4, 0.1);
            changed |= widgets::number(ui, "wind y", &mut w.y, -1e4..=1e4, 0.1);
            if changed && let Some(mut fields) = world.get_resource_mut::<Fields>() {
                state.check(fields.set_wind(w));
            }
            for (spec, total, max) in specs {
                let name = spec.name.clone();
                ui.label(format!("{name}: total {total:.3}, max {max:.2}"));
                let mut edited = spec;
                let rates = 0.0..=MAX_FIELD_RATE;
                let label = |what: &str| format!("{name}: {what}");
                let d = &mut edited.conductivity;
                let mut changed =
                    widgets::number(ui, &label("conductivity"), d, rates.clone(), 0.001);
                let k = &mut edited.relaxation;
                changed |= widgets::number(ui, &label("relaxation"), k, rates, 0.01);
                let a = &mut edited.ambient;
                changed |= widgets::number(ui, &label("ambient"), a, -1e6..=1e6, 0.1);
                if changed && let Some(mut fields) = world.get_resource_mut::<Fields>() {
                    state.check(fields.replace(edited));
                }
            }
        });
}
