//! A system's drawing controls beyond colour: draw order, layer z, rotation, and the opacity and
//! size curves over life (their stops' values and the ease of each way between two; the ages
//! stay where the effect put them).

use bevy::prelude::*;
use bevy_egui::egui;

use super::panel::PanelState;
use super::particle_systems::write_checked;
use super::widgets;
use bevy::math::curve::easing::EaseFunction;

use crate::sim::{
    OpacityOverLife, ParticleLayer, ParticleRotation, ParticleSystem, SizeOverLife, every_ease,
};

/// Draw order, layer, rotation, opacity and size over life.
pub(super) fn drawing_controls(
    ui: &mut egui::Ui,
    world: &mut World,
    state: &mut PanelState,
    entity: Entity,
) {
    order_and_layer(ui, world, state, entity);
    rotation(ui, world, state, entity);
    if let Some(mut curve) = world.get::<OpacityOverLife>(entity).cloned() {
        let name = "opacity over life";
        let ways = curve.0.times.len().saturating_sub(1);
        if stops(ui, name, &mut curve.0.samples, 1.0) | eases(ui, name, &mut curve.1, ways) {
            world.entity_mut(entity).insert(curve);
        }
    }
    if let Some(mut curve) = world.get::<SizeOverLife>(entity).cloned() {
        let name = "size over life";
        let ways = curve.0.times.len().saturating_sub(1);
        if stops(ui, name, &mut curve.0.samples, 100.0) | eases(ui, name, &mut curve.1, ways) {
            world.entity_mut(entity).insert(curve);
        }
    }
}

/// A drop-down for the ease of each of a curve's `ways` between two stops (a curve without
/// eases gets them, all straight, when one is picked); true when one changed.
pub(super) fn eases(
    ui: &mut egui::Ui,
    name: &str,
    eases: &mut Vec<EaseFunction>,
    ways: usize,
) -> bool {
    let options = every_ease();
    let mut picked = eases.clone();
    picked.resize(ways, EaseFunction::Linear);
    let mut changed = false;
    // Folded: a gradient of many stops has as many drop-downs.
    ui.collapsing(format!("{name} eases"), |ui| {
        for (k, ease) in picked.iter_mut().enumerate() {
            let label = format!("{name} ease {k}");
            changed |= widgets::choice(ui, (&label, k), &label, ease, &options, |e| {
                format!("{e:?}")
            });
        }
    });
    if changed {
        *eases = picked;
    }
    changed
}

/// The draw order, and the layer's z (a system without a layer gets one when z is edited).
fn order_and_layer(ui: &mut egui::Ui, world: &mut World, state: &mut PanelState, entity: Entity) {
    if let Some(system) = world.get::<ParticleSystem>(entity) {
        let mut order = system.draw_order;
        let changed = ui
            .horizontal(|ui| {
                let label = ui.label("draw order");
                let r = ui.add(egui::DragValue::new(&mut order).range(-1000..=1000));
                r.labelled_by(label.id).changed()
            })
            .inner;
        if changed && let Some(mut s) = world.get_mut::<ParticleSystem>(entity) {
            s.draw_order = order;
        }
    }
    let mut layer = world
        .get::<ParticleLayer>(entity)
        .copied()
        .unwrap_or_default();
    if widgets::number(ui, "layer z", &mut layer.z, -1e6..=1e6, 0.1) {
        write_checked(world, state, entity, layer, |l| {
            crate::error::finite("ParticleLayer::z", l.z as f64)
        });
    }
}

/// "rotate" on or off; when on, the angle at birth and the spin (radians, radians a second).
fn rotation(ui: &mut egui::Ui, world: &mut World, state: &mut PanelState, entity: Entity) {
    let current = world.get::<ParticleRotation>(entity).copied();
    let mut on = current.is_some();
    if ui.checkbox(&mut on, "rotate").changed() {
        if on {
            world
                .entity_mut(entity)
                .insert(ParticleRotation::tumbling(1.0));
        } else {
            world.entity_mut(entity).remove::<ParticleRotation>();
        }
        return;
    }
    let Some(mut r) = current else { return };
    let tau = core::f32::consts::TAU;
    let a = widgets::range(ui, "angle", &mut r.angle, -tau..=tau, 0.01);
    let b = widgets::range(ui, "spin /s", &mut r.spin, -100.0..=100.0, 0.01);
    if a || b {
        write_checked(world, state, entity, r, ParticleRotation::validate);
    }
}

/// One number per stop of a curve over life, `0..=max`; true when one changed.
fn stops(ui: &mut egui::Ui, name: &str, values: &mut [f32], max: f32) -> bool {
    ui.horizontal_wrapped(|ui| {
        ui.label(name);
        let mut changed = false;
        for (i, v) in values.iter_mut().enumerate() {
            let r = ui.add(egui::DragValue::new(v).range(0.0..=max).speed(0.01));
            widgets::label_widget(ui, &r, &format!("{name} {i}"));
            changed |= r.changed();
        }
        changed
    })
    .inner
}
