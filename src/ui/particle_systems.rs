//! One collapsing section per particle system: its emitters, pool, spawn distributions, motion
//! and look.
//!
//! Sections are ordered by (draw order, name) and keyed by the system's name, not by their
//! heading: the heading shows the live count, and egui keys a plain `collapsing` by its text, so
//! a section keyed that way would close again every frame particles die. Keyed by name, a
//! section stays open through count changes, method switches and scene resets (which respawn
//! the system entities).

use bevy::prelude::*;
use bevy_egui::egui;

use super::panel::PanelState;
use super::{emitters, widgets};
use crate::config::IpsConfig;
use crate::error::IpsError;
use crate::sim::{
    Acceleration, ColorDist, ColorOverLife, Drag, EdgeBehavior, OverflowPolicy, ParticleBlend,
    ParticleLiquid, ParticlePool, ParticleRibbon, ParticleSystem, ParticleTemplate,
    ParticleTexture,
};

/// The largest capacity the panel offers (32 bytes a particle: 128 MiB a pool).
pub(super) const MAX_CAPACITY: usize = 4_000_000;

/// How fast drag values move and how far they reach, from the world's size: the same panel
/// suits the thesis world (3.6 units wide) and a pixel-unit game.
#[derive(Clone, Copy)]
pub(super) struct Scale {
    /// The world's larger side.
    pub extent: f32,
}

impl Scale {
    fn of(world: &World) -> Self {
        let extent = world
            .get_resource::<IpsConfig>()
            .map_or(1.0, |c| c.bounds.size().max_element());
        Self { extent }
    }

    /// Drag speed for lengths: a five-hundredth of the world a point.
    pub fn speed(self) -> f32 {
        self.extent / 500.0
    }

    /// Bounds for positions, offsets, speeds and accelerations.
    pub fn reach(self) -> core::ops::RangeInclusive<f32> {
        -100.0 * self.extent..=100.0 * self.extent
    }
}

/// Every system's section, in (draw order, name) order.
pub(super) fn system_sections(ui: &mut egui::Ui, world: &mut World, state: &mut PanelState) {
    let mut list: Vec<(i32, String, Entity)> = world
        .query::<(Entity, &ParticleSystem)>()
        .iter(world)
        .map(|(e, s)| (s.draw_order, s.name.to_string(), e))
        .collect();
    list.sort();
    let scale = Scale::of(world);
    for (_, name, entity) in list {
        let Some(pool) = world.get::<ParticlePool>(entity) else {
            continue;
        };
        let heading = format!("{name} — {} / {}", pool.len(), pool.capacity());
        egui::CollapsingHeader::new(heading)
            .id_salt(("ips-system", &name))
            .show(ui, |ui| {
                emitters::emitter_controls(ui, world, state, entity, scale);
                pool_controls(ui, world, state, entity, &name);
                template_controls(ui, world, state, entity, scale);
                motion_controls(ui, world, state, entity, &name, scale);
                look_controls(ui, world, entity, &name);
                super::curves::drawing_controls(ui, world, state, entity);
            });
    }
}

/// Capacity and overflow policy.
fn pool_controls(
    ui: &mut egui::Ui,
    world: &mut World,
    state: &mut PanelState,
    entity: Entity,
    name: &str,
) {
    let Some(mut pool) = world.get_mut::<ParticlePool>(entity) else {
        return;
    };
    let mut capacity = pool.capacity();
    let slider = egui::Slider::new(&mut capacity, 1..=MAX_CAPACITY)
        .text("capacity")
        .logarithmic(true);
    if ui.add(slider).changed() {
        state.check(pool.set_capacity(capacity));
    }
    let mut overflow = pool.overflow();
    let id = ("ips-overflow", name);
    if widgets::choice(
        ui,
        id,
        "when full",
        &mut overflow,
        &OverflowPolicy::ALL,
        |p| p.name().to_string(),
    ) {
        pool.set_overflow(overflow);
    }
}

/// The spawn distributions: velocity, size, lifetime, colour.
fn template_controls(
    ui: &mut egui::Ui,
    world: &mut World,
    state: &mut PanelState,
    entity: Entity,
    scale: Scale,
) {
    let Some(&template) = world.get::<ParticleTemplate>(entity) else {
        return;
    };
    ui.label("new particles");
    let mut t = template;
    let (speed, reach) = (scale.speed(), scale.reach());
    let mut changed = widgets::range(ui, "velocity x", &mut t.velocity_x, reach.clone(), speed);
    changed |= widgets::range(ui, "velocity y", &mut t.velocity_y, reach, speed);
    changed |= widgets::range(ui, "size", &mut t.size, 0.0..=scale.extent, speed / 10.0);
    changed |= widgets::range(ui, "lifetime s", &mut t.lifetime, 0.001..=3600.0, 0.01);
    changed |= match &mut t.color {
        ColorDist::Fixed(c) => widgets::color(ui, "colour", c),
        ColorDist::Mix(a, b) => {
            widgets::color(ui, "colour from", a) | widgets::color(ui, "colour to", b)
        }
    };
    if changed {
        write_checked(world, state, entity, t, ParticleTemplate::validate);
    }
}

/// Acceleration (gravity), drag and what happens at the world's edge. A system without an
/// [`Acceleration`] or [`Drag`] gets one when the value is first edited.
fn motion_controls(
    ui: &mut egui::Ui,
    world: &mut World,
    state: &mut PanelState,
    entity: Entity,
    name: &str,
    scale: Scale,
) {
    ui.label("motion");
    let mut accel = world
        .get::<Acceleration>(entity)
        .copied()
        .unwrap_or_default();
    if widgets::vec2(
        ui,
        "acceleration",
        &mut accel.0,
        scale.reach(),
        scale.speed(),
    ) {
        write_checked(world, state, entity, accel, |a| {
            finite_vec("Acceleration", a.0)
        });
    }
    let mut drag = world.get::<Drag>(entity).copied().unwrap_or_default();
    let a = widgets::vec2(ui, "drag young /s", &mut drag.young, 0.0..=100.0, 0.01);
    let b = widgets::vec2(ui, "drag old /s", &mut drag.old, 0.0..=100.0, 0.01);
    if a || b {
        write_checked(world, state, entity, drag, |d| {
            finite_vec("Drag::young", d.young)?;
            finite_vec("Drag::old", d.old)
        });
    }
    let label = |e: EdgeBehavior| e.name().to_string();
    pick_component(
        ui,
        world,
        entity,
        ("ips-edge", name),
        "at the edge",
        &EdgeBehavior::ALL,
        label,
    );
}

/// The colour a particle fades to, the texture and the blend mode.
fn look_controls(ui: &mut egui::Ui, world: &mut World, entity: Entity, name: &str) {
    if let Some(mut curve) = world.get::<ColorOverLife>(entity).cloned() {
        let ways = curve.0.times.len().saturating_sub(1);
        let eased = super::curves::eases(ui, "colour over life", &mut curve.1, ways);
        if color_stops(ui, &mut curve) | eased {
            world.entity_mut(entity).insert(curve);
        }
    }
    let label = |t: ParticleTexture| t.name().to_string();
    pick_component(
        ui,
        world,
        entity,
        ("ips-texture", name),
        "texture",
        ParticleTexture::ALL,
        label,
    );
    let label = |b: ParticleBlend| b.name().to_string();
    pick_component(
        ui,
        world,
        entity,
        ("ips-blend", name),
        "blend",
        &ParticleBlend::ALL,
        label,
    );
    liquid_controls(ui, world, entity);
    ribbon_controls(ui, world, entity);
}

/// Whether the system is drawn as ribbons, and their taper (the range
/// [`ParticleRibbon::validate`] accepts).
fn ribbon_controls(ui: &mut egui::Ui, world: &mut World, entity: Entity) {
    let current = world.get::<ParticleRibbon>(entity).copied();
    let mut on = current.is_some();
    if ui.checkbox(&mut on, "drawn as ribbons").changed() {
        if on {
            world.entity_mut(entity).insert(ParticleRibbon::default());
        } else {
            world.entity_mut(entity).remove::<ParticleRibbon>();
        }
        return;
    }
    let Some(mut ribbon) = current else {
        return;
    };
    if widgets::number(ui, "ends taper over", &mut ribbon.taper, 0.0..=0.5, 0.01)
        && ribbon.validate().is_ok()
    {
        world.entity_mut(entity).insert(ribbon);
    }
}

/// Whether the system is drawn as a liquid's surface, and the surface's threshold and spread
/// (the widgets' ranges are the ones [`ParticleLiquid::validate`] accepts).
fn liquid_controls(ui: &mut egui::Ui, world: &mut World, entity: Entity) {
    let current = world.get::<ParticleLiquid>(entity).copied();
    let mut on = current.is_some();
    if ui.checkbox(&mut on, "drawn as a liquid").changed() {
        if on {
            world.entity_mut(entity).insert(ParticleLiquid::default());
        } else {
            world.entity_mut(entity).remove::<ParticleLiquid>();
        }
        return;
    }
    let Some(mut liquid) = current else {
        return;
    };
    let a = widgets::number(ui, "surface at", &mut liquid.threshold, 0.05..=4.0, 0.01);
    let b = widgets::number(ui, "disk spread", &mut liquid.spread, 0.5..=6.0, 0.05);
    if (a || b) && liquid.validate().is_ok() {
        world.entity_mut(entity).insert(liquid);
    }
}

/// One button per colour stop of the colour over life, in time order (a stop that is the
/// particle's own colour shows as "own"); true when one changed.
fn color_stops(ui: &mut egui::Ui, curve: &mut ColorOverLife) -> bool {
    ui.horizontal_wrapped(|ui| {
        let label = ui.label("colour over life").id;
        let mut changed = false;
        for stop in curve.0.samples.iter_mut() {
            if stop.base != 0.0 {
                ui.label("own");
                continue;
            }
            let mut c = Color::from(stop.tint);
            if widgets::color_button(ui, &mut c, label) {
                *stop = c.into();
                changed = true;
            }
        }
        changed
    })
    .inner
}

/// A drop-down over the values of a small enum component; a system without the component shows
/// its default and gets the component when another value is picked.
fn pick_component<C: Component + Copy + PartialEq + Default>(
    ui: &mut egui::Ui,
    world: &mut World,
    entity: Entity,
    id: impl core::hash::Hash + core::fmt::Debug,
    name: &str,
    options: &[C],
    label: impl Fn(C) -> String,
) {
    let mut value = world.get::<C>(entity).copied().unwrap_or_default();
    if widgets::choice(ui, id, name, &mut value, options, label) {
        world.entity_mut(entity).insert(value);
    }
}

/// Inserts `value` on `entity` if `check` accepts it; otherwise shows the refusal and keeps the
/// old value.
pub(super) fn write_checked<C: Component>(
    world: &mut World,
    state: &mut PanelState,
    entity: Entity,
    value: C,
    check: impl FnOnce(&C) -> Result<(), IpsError>,
) {
    match check(&value) {
        Ok(()) => {
            world.entity_mut(entity).insert(value);
        }
        Err(e) => state.check(Err(e)),
    }
}

/// Both components finite.
pub(super) fn finite_vec(field: &'static str, v: Vec2) -> Result<(), IpsError> {
    crate::error::finite(field, v.x as f64)?;
    crate::error::finite(field, v.y as f64)
}
