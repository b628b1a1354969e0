//! The controls of the emitters that feed one particle system: on/off, rate, burst, shape,
//! direction, motion and position.

use bevy::prelude::*;
use bevy_egui::egui;

use super::panel::PanelState;
use super::particle_systems::{Scale, finite_vec};
use super::widgets;
use crate::sim::{EmitDirection, Emitter, EmitterShape, Emitters, SimulationSpace};

/// The highest rate the panel sets, particles per second.
const MAX_RATE: f32 = 100_000.0;

/// The shape kinds, for the picker.
#[derive(Clone, Copy, PartialEq, Eq)]
enum ShapeKind {
    Point,
    Line,
    Rect,
    RectEdge,
    Circle,
    Ring,
    Arc,
}

impl ShapeKind {
    const ALL: [ShapeKind; 7] = [
        ShapeKind::Point,
        ShapeKind::Line,
        ShapeKind::Rect,
        ShapeKind::RectEdge,
        ShapeKind::Circle,
        ShapeKind::Ring,
        ShapeKind::Arc,
    ];

    fn of(shape: &EmitterShape) -> Self {
        match shape {
            EmitterShape::Point { .. } => ShapeKind::Point,
            EmitterShape::Line { .. } => ShapeKind::Line,
            EmitterShape::Rect { .. } | EmitterShape::Lattice { .. } => ShapeKind::Rect,
            EmitterShape::RectEdge { .. } => ShapeKind::RectEdge,
            EmitterShape::Circle { .. } => ShapeKind::Circle,
            EmitterShape::Ring { .. } => ShapeKind::Ring,
            EmitterShape::Arc { .. } => ShapeKind::Arc,
        }
    }

    fn name(self) -> &'static str {
        match self {
            ShapeKind::Point => "point",
            ShapeKind::Line => "line",
            ShapeKind::Rect => "rectangle",
            ShapeKind::RectEdge => "rectangle's edge",
            ShapeKind::Circle => "circle",
            ShapeKind::Ring => "ring",
            ShapeKind::Arc => "arc",
        }
    }

    /// A shape of this kind of about the size of `from`.
    fn convert(self, from: &EmitterShape) -> EmitterShape {
        let half = match *from {
            EmitterShape::Point { spread } => spread,
            EmitterShape::Rect { half_extents } => half_extents,
            EmitterShape::Line { start, end } => (end - start).abs() * 0.5,
            EmitterShape::Lattice { columns, spacing } => {
                Vec2::splat(columns as f32 * spacing * 0.5)
            }
            EmitterShape::RectEdge { half_extents } => half_extents,
            EmitterShape::Circle { radius }
            | EmitterShape::Ring { radius }
            | EmitterShape::Arc { radius, .. } => Vec2::splat(radius),
        };
        let radius = half.max_element();
        match self {
            ShapeKind::Point => EmitterShape::Point { spread: half },
            ShapeKind::Rect => EmitterShape::Rect { half_extents: half },
            ShapeKind::RectEdge => EmitterShape::RectEdge { half_extents: half },
            ShapeKind::Line => EmitterShape::Line {
                start: Vec2::new(-half.x, 0.0),
                end: Vec2::new(half.x, 0.0),
            },
            ShapeKind::Circle => EmitterShape::Circle { radius },
            ShapeKind::Ring => EmitterShape::Ring { radius },
            ShapeKind::Arc => EmitterShape::Arc {
                radius,
                start: 0.0,
                sweep: core::f32::consts::PI,
            },
        }
    }
}

/// Every emitter of the system on `system`, in the order the system lists them.
pub(super) fn emitter_controls(
    ui: &mut egui::Ui,
    world: &mut World,
    state: &mut PanelState,
    system: Entity,
    scale: Scale,
) {
    let Some(feeders) = world.get::<Emitters>(system) else {
        ui.label("no emitter");
        return;
    };
    let feeders = feeders.entities().to_vec();
    for (k, entity) in feeders.into_iter().enumerate() {
        ui.push_id(("ips-emitter", k), |ui| {
            ui.label(format!("emitter {}", k + 1));
            one_emitter(ui, world, state, entity, scale);
        });
    }
}

fn one_emitter(
    ui: &mut egui::Ui,
    world: &mut World,
    state: &mut PanelState,
    entity: Entity,
    scale: Scale,
) {
    let Some(emitter) = world.get::<Emitter>(entity) else {
        return;
    };
    let mut edited = emitter.clone();
    let mut changed = ui.checkbox(&mut edited.enabled, "emitting").changed();
    let slider = egui::Slider::new(&mut edited.rate, 0.0..=MAX_RATE)
        .text("rate /s")
        .logarithmic(true);
    changed |= ui.add(slider).changed();
    let burst = ui
        .horizontal(|ui| {
            let clicked = ui.button("burst").clicked();
            let r = ui.add(egui::DragValue::new(&mut state.burst).range(1..=100_000));
            widgets::label_widget(ui, &r, "burst size");
            clicked
        })
        .inner;
    if burst {
        edited.burst(state.burst);
        changed = true;
    }
    changed |= shape_controls(ui, &mut edited.shape, scale);
    changed |= motion_controls(ui, &mut edited, scale);
    changed |= ui
        .checkbox(&mut edited.prefill, "fill the pool at start")
        .changed();
    if changed {
        let result = edited.validate();
        state.check(result.clone());
        if result.is_ok()
            && let Some(mut emitter) = world.get_mut::<Emitter>(entity)
        {
            *emitter = edited;
        }
    }
    position_controls(ui, world, state, entity, scale);
}

/// The shape's kind and extents.
fn shape_controls(ui: &mut egui::Ui, shape: &mut EmitterShape, scale: Scale) -> bool {
    let mut kind = ShapeKind::of(shape);
    let mut changed = widgets::choice(ui, "ips-shape", "shape", &mut kind, &ShapeKind::ALL, |k| {
        k.name().to_string()
    });
    if changed {
        *shape = kind.convert(shape);
    }
    let (speed, reach) = (scale.speed(), scale.reach());
    changed |= match shape {
        EmitterShape::Point { spread } => {
            widgets::vec2(ui, "spread", spread, 0.0..=*reach.end(), speed)
        }
        EmitterShape::Rect { half_extents } => {
            widgets::vec2(ui, "half extents", half_extents, 0.0..=*reach.end(), speed)
        }
        EmitterShape::Line { start, end } => {
            widgets::vec2(ui, "line start", start, reach.clone(), speed)
                | widgets::vec2(ui, "line end", end, reach, speed)
        }
        EmitterShape::Lattice { spacing, .. } => {
            let low = *reach.end() * 1e-4;
            widgets::number(ui, "lattice spacing", spacing, low..=*reach.end(), speed)
        }
        EmitterShape::RectEdge { half_extents } => {
            widgets::vec2(ui, "half extents", half_extents, 0.0..=*reach.end(), speed)
        }
        EmitterShape::Circle { radius } | EmitterShape::Ring { radius } => {
            widgets::number(ui, "radius", radius, 0.0..=*reach.end(), speed)
        }
        EmitterShape::Arc {
            radius,
            start,
            sweep,
        } => {
            let tau = core::f32::consts::TAU;
            widgets::number(ui, "radius", radius, 0.0..=*reach.end(), speed)
                | widgets::number(ui, "arc start (rad)", start, -tau..=tau, 0.01)
                | widgets::number(ui, "arc sweep (rad)", sweep, -tau..=tau, 0.01)
        }
    };
    changed
}

/// Which way the particles go, the velocity added and inherited, the rate by distance.
fn motion_controls(ui: &mut egui::Ui, edited: &mut Emitter, scale: Scale) -> bool {
    let mut changed = widgets::choice(
        ui,
        "ips-direction",
        "direction",
        &mut edited.direction,
        &EmitDirection::ALL,
        |d| d.name().to_string(),
    );
    changed |= widgets::choice(
        ui,
        "ips-space",
        "particles live in",
        &mut edited.space,
        &SimulationSpace::ALL,
        |s| s.name().to_string(),
    );
    changed |= widgets::vec2(
        ui,
        "added velocity",
        &mut edited.velocity,
        scale.reach(),
        scale.speed(),
    );
    changed |= widgets::number(
        ui,
        "inherits its velocity ×",
        &mut edited.inherit_velocity,
        0.0..=2.0,
        0.01,
    );
    let per = 1.0 / scale.speed().max(1e-6);
    changed |= widgets::number(
        ui,
        "per unit travelled",
        &mut edited.per_distance,
        0.0..=100.0 * per,
        0.01 * per,
    );
    changed
}

/// The emitter's position (its `Transform`, relative to its parent if it has one); a position
/// set here is what Save writes for it (`SavesPlace`).
fn position_controls(
    ui: &mut egui::Ui,
    world: &mut World,
    state: &mut PanelState,
    entity: Entity,
    scale: Scale,
) {
    let Some(transform) = world.get::<Transform>(entity) else {
        return;
    };
    let mut at = transform.translation.truncate();
    if widgets::vec2(ui, "position", &mut at, scale.reach(), scale.speed()) {
        let result = finite_vec("Transform::translation", at);
        state.check(result.clone());
        if result.is_ok()
            && let Some(mut t) = world.get_mut::<Transform>(entity)
        {
            t.translation = at.extend(t.translation.z);
            #[cfg(feature = "effects")]
            world.entity_mut(entity).insert(crate::effects::SavesPlace);
        }
    }
}
