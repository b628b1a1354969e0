//! `Emit`: every emitter adds its particles to its pool, from where it is and how it moved.
//!
//! An emitter's place this tick is its `Transform` under its parent's `GlobalTransform` (as of
//! the last propagation: a parent moved in `Update` is seen the same frame when propagation ran
//! before the fixed step, else one tick late). Its rotation turns its shape and its particles'
//! velocities; its motion since the last tick (kept in the emitter, so the same at any frame
//! rate) gives the velocity it passes on and the path its particles are spread along: the
//! particles by rate evenly over the path, those by distance one each `1 / per_distance` along
//! it, a burst or a prefill at its place.

use bevy::prelude::*;

use super::super::pool::{
    NO_ANCHOR, NO_STRAND, OverflowPolicy, ParticlePool, Pose, emitter_strand,
};
use super::super::system::ParticleSystem;
use super::super::template::ParticleTemplate;
use super::{EmitDirection, EmitsInto, Emitter, Emitters, OneShot, SimulationSpace, name_key};
use crate::config::IpsConfig;
use crate::math::rng::stream_rng;
use crate::schedule::IpsTick;

/// What emission reads of an emitter entity.
type EmitterItem = (
    Entity,
    &'static mut Emitter,
    &'static Transform,
    Option<&'static ChildOf>,
    &'static EmitsInto,
    Has<OneShot>,
);

/// What emission reads of a particle system.
type SystemItem = (
    &'static mut ParticlePool,
    &'static ParticleTemplate,
    Option<&'static ParticleSystem>,
    Option<&'static Emitters>,
);

/// An emitter's place this tick, its place at the last, its rotation (as `(cos, sin)`, `None`
/// for none) and its velocity over the tick.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Anchor {
    origin: Vec2,
    last: Vec2,
    turn: Option<Vec2>,
    velocity: Vec2,
}

impl Anchor {
    fn of(
        transform: &Transform,
        parent: Option<&GlobalTransform>,
        last: Option<Vec2>,
        dt: f32,
    ) -> Self {
        let (origin, rotation) = match parent {
            Some(g) => (
                g.transform_point(transform.translation),
                g.rotation() * transform.rotation,
            ),
            None => (transform.translation, transform.rotation),
        };
        let origin = origin.truncate();
        let turn = (rotation != Quat::IDENTITY)
            .then(|| (rotation * Vec3::X).truncate().normalize_or(Vec2::X));
        let last = last.unwrap_or(origin);
        let velocity = if dt > 0.0 {
            (origin - last) / dt
        } else {
            Vec2::ZERO
        };
        Self {
            origin,
            last,
            turn,
            velocity,
        }
    }

    /// Its place and turn, as its local-space particles follow it.
    fn pose(&self) -> Pose {
        Pose::new(self.origin, self.turn.unwrap_or(Vec2::X))
    }

    fn turned(&self, v: Vec2) -> Vec2 {
        self.turn.map_or(v, |t| t.rotate(v))
    }

    /// The point a share `f` of the way along the tick's path (the place itself when the
    /// emitter did not move).
    fn along(&self, f: f32) -> Vec2 {
        if self.last == self.origin {
            self.origin
        } else {
            self.last.lerp(self.origin, f)
        }
    }
}

/// This tick's particles of one emitter: at once (a burst, a prefill), by rate, by distance;
/// and the distance accumulator as it was before the tick.
#[derive(Clone, Copy, Debug)]
struct Counts {
    at_once: usize,
    by_rate: usize,
    by_distance: usize,
    travelled: f32,
    per_step: f32,
}

impl Counts {
    fn total(&self) -> usize {
        self.at_once
            .saturating_add(self.by_rate)
            .saturating_add(self.by_distance)
    }

    /// Where on the path each particle of the batch starts (a share of the path), in the
    /// order they are made: those at once, then those by rate and by distance merged by their
    /// place on the path, so that the batch runs along the path (a ribbon's order).
    fn shares(&self) -> impl Iterator<Item = f32> + '_ {
        let by_rate = (0..self.by_rate).map(|k| (k + 1) as f32 / self.by_rate as f32);
        let by_distance = (0..self.by_distance)
            .map(|j| (((j + 1) as f32 - self.travelled) / self.per_step).clamp(0.0, 1.0));
        let (mut a, mut b) = (by_rate.peekable(), by_distance.peekable());
        let merged = core::iter::from_fn(move || match (a.peek(), b.peek()) {
            (Some(x), Some(y)) if y < x => b.next(),
            (Some(_), _) => a.next(),
            (None, _) => b.next(),
        });
        core::iter::repeat_n(1.0, self.at_once).chain(merged)
    }
}

/// `Emit`: every enabled emitter adds its particles to its target pool.
///
/// Emitters are visited in entity order, so the result depends only on the seed and the order in
/// which the game spawned them. An emitter's random stream is keyed by its system's name and its
/// place among that system's emitters, not by its entity id, so unrelated entities and resources
/// (which shift the ids) do not change the simulation.
pub(crate) fn emit_particles(
    (config, time, tick): (Res<IpsConfig>, Res<Time>, Res<IpsTick>),
    mut emitters: Query<EmitterItem>,
    parents: Query<&GlobalTransform>,
    mut systems: Query<SystemItem>,
    mut warned: Local<bevy::platform::collections::HashSet<Entity>>,
    mut order: Local<Vec<(Entity, Anchor, Option<u16>)>>,
) {
    let dt = time.delta_secs();
    // Entity order, in a buffer kept between ticks; each emitter's place this tick, and the
    // anchor slot of a local-space one.
    order.clear();
    for (entity, mut emitter, transform, parent, target, _) in &mut emitters {
        let parent = parent.and_then(|p| parents.get(p.parent()).ok());
        let anchor = Anchor::of(transform, parent, emitter.last, dt);
        emitter.last = Some(anchor.origin);
        let slot = match (emitter.space, systems.get_mut(target.0)) {
            (SimulationSpace::Local, Ok((mut pool, ..))) => {
                pool.claim_anchor(entity, anchor.pose())
            }
            _ => None,
        };
        order.push((entity, anchor, slot));
    }
    order.sort_unstable_by_key(|(e, ..)| *e);
    // Local-space particles are carried by their anchors' motion this tick in `Integrate`.
    for (mut pool, ..) in &mut systems {
        if pool.anchors.is_some() {
            pool.settle_anchors();
        }
    }
    for &(entity, anchor, slot) in order.iter() {
        let Ok((entity, mut emitter, _, _, target, once)) = emitters.get_mut(entity) else {
            continue;
        };
        if !emitter.enabled {
            continue;
        }
        if let Err(e) = emitter.validate() {
            if warned.insert(entity) {
                error!("{e} (emitter {entity} disabled)");
            }
            continue;
        }
        let Ok(system) = systems.get_mut(target.0) else {
            continue;
        };
        let stream = (config.seed, entity, once.then_some(tick.0));
        let at = (&anchor, slot.unwrap_or(NO_ANCHOR));
        emit_one(&mut emitter, system, at, dt, stream);
    }
}

/// Emits one emitter's particles into its system.
fn emit_one(
    emitter: &mut Emitter,
    (mut pool, template, system, feeders): bevy::ecs::query::QueryItem<SystemItem>,
    (anchor, slot): (&Anchor, u16),
    dt: f32,
    (seed, entity, once): (u64, Entity, Option<u64>),
) {
    let free = pool.capacity().saturating_sub(pool.len());
    let counts = emitter.take_counts(dt, free, anchor.origin.distance(anchor.last));
    let wanted = counts.total();
    // No draws for spawns that cannot happen: a full pool drops them, and replacing more than
    // a pool's worth in one tick would overwrite this tick's own particles.
    let room = match pool.overflow() {
        OverflowPolicy::DropNew => free,
        OverflowPolicy::ReplaceOldest => pool.capacity(),
    };
    let n = wanted.min(room);
    pool.count_dropped((wanted - n) as u64);
    if n == 0 {
        return;
    }
    let template = emitter.template.unwrap_or(*template);
    let (shape, direction) = (emitter.shape, emitter.direction);
    let given = match emitter.inherit_velocity {
        0.0 => emitter.velocity,
        share => emitter.velocity + anchor.velocity * share,
    };
    let rng = emitter.rng.get_or_insert_with(|| {
        let place = feeders
            .and_then(|f| f.entities().iter().position(|&e| e == entity))
            .unwrap_or(0);
        let name = system.map_or("", |s| &s.name);
        let when = once.map_or(0, |t| t << 24);
        stream_rng(seed, name_key(name), (0xE417_0000 + place as u64) ^ when)
    });
    let mut k = 0;
    let mut shares = counts.shares();
    // A world-space emitter that moved made each particle at its place on the path, that much
    // of the tick ago: it has aged and moved since.
    let moved = slot == NO_ANCHOR && anchor.last != anchor.origin;
    // A local-space emitter's particles move with it (its slot; none in world space): made
    // where it is, they start back by its motion this tick, which the integrator then carries
    // them by, with its older particles.
    let back = pool.carry_back(slot);
    pool.spawn_with_anchor(slot);
    pool.spawn_in_strand(emitter_strand(entity));
    pool.spawn_batch(n, || {
        let offset = shape.offset(k as u32, rng);
        let share = shares.next().unwrap_or(1.0);
        // Local-space particles start at the anchor as it is (they move with it from now on).
        let base = match slot {
            NO_ANCHOR => anchor.along(share),
            _ => anchor.origin,
        };
        k += 1;
        let mut p = template.sample(base + anchor.turned(offset), rng);
        if direction != EmitDirection::Template {
            p.velocity = direction.velocity(p.velocity, offset);
        }
        p.velocity = anchor.turned(p.velocity);
        if given != Vec2::ZERO {
            p.velocity += given;
        }
        if !back.is_still() {
            (p.position, p.velocity) = (back.point(p.position), back.velocity(p.velocity));
        }
        if moved && share < 1.0 {
            let since = (1.0 - share) * dt;
            p.position += p.velocity * since;
            p.life = (p.life - since).max(f32::MIN_POSITIVE);
        }
        p
    });
    pool.spawn_with_anchor(NO_ANCHOR);
    pool.spawn_in_strand(NO_STRAND);
}

impl Emitter {
    /// How many particles to emit this tick (at once, by rate, by distance over
    /// `moved`), advancing the accumulators.
    fn take_counts(&mut self, dt: f32, free: usize, moved: f32) -> Counts {
        let at_once = self.take_at_once(free);
        let by_rate = self.take_count(dt);
        let travelled = self.travelled;
        let per_step = moved * self.per_distance;
        self.travelled += per_step;
        let whole = self.travelled.floor();
        self.travelled -= whole;
        Counts {
            at_once,
            by_rate,
            by_distance: whole as usize,
            travelled,
            per_step,
        }
    }
}

/// `Emit`, after emission: one-shot emitters whose burst is out are despawned.
pub(crate) fn despawn_spent(
    spent: Query<(Entity, &Emitter), With<OneShot>>,
    mut commands: Commands,
) {
    for (e, emitter) in &spent {
        if emitter.enabled && emitter.queued() == 0 {
            commands.entity(e).despawn();
        }
    }
}

/// `PostUpdate`, after transform propagation: where each local-space anchor is drawn this
/// frame (its emitter's `GlobalTransform`), so that the renderer draws local particles with
/// their emitter as the game moved it in `Update`, between fixed ticks. A pool is written (and
/// repacked) only when a drawn pose changed.
pub(crate) fn draw_local_anchors(
    mut pools: Query<&mut ParticlePool>,
    transforms: Query<&GlobalTransform, With<Emitter>>,
) {
    let pose_of = |e: Entity| transforms.get(e).ok().map(Pose::of);
    for mut pool in &mut pools {
        if pool.anchors.is_some() && pool.drawn_anchors_differ(pose_of) {
            pool.set_drawn_anchors(pose_of);
        }
    }
}
