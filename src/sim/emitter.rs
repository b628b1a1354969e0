//! Emitters: entities with a [`Transform`] that feed one particle system through the
//! [`EmitsInto`] relationship. Several emitters may feed one system.

use bevy::prelude::*;
use rand::rngs::Xoshiro256PlusPlus;

use super::pool::{OverflowPolicy, ParticlePool};
use super::system::ParticleSystem;
use super::template::ParticleTemplate;
use crate::config::IpsConfig;
use crate::error::{IpsError, at_most, finite, non_negative};
use crate::math::rng::stream_rng;
use crate::schedule::IpsTick;

mod shape;
pub use shape::EmitterShape;

/// Marks an emitter entity to despawn once its queued burst has been emitted (or dropped): a
/// one-shot emitter ([`Emitter::one_shot`]). Its random stream is keyed by the tick too, so two
/// one-shots never repeat each other's pattern.
#[derive(Component, Debug, Clone, Copy, Default, PartialEq, Eq, Reflect)]
#[reflect(Component)]
pub struct OneShot;

/// The relationship from an emitter to the particle system it feeds.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq)]
#[relationship(relationship_target = Emitters)]
pub struct EmitsInto(pub Entity);

/// The emitters that feed this particle system (kept by Bevy from [`EmitsInto`]).
#[derive(Component, Debug, Default)]
#[relationship_target(relationship = EmitsInto)]
pub struct Emitters(Vec<Entity>);

impl Emitters {
    /// The emitter entities.
    pub fn entities(&self) -> &[Entity] {
        &self.0
    }
}

/// Creates particles for the system named by its [`EmitsInto`]: continuously at `rate` per second
/// (a fractional accumulator carries the remainder between ticks), in bursts, or once to fill the
/// pool (`prefill`, used by the soup scenes).
///
/// The first tick emits `rate * dt`, never a burst for start-up time.
#[derive(Component, Debug, Clone, Reflect)]
#[require(Transform)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields, default))]
#[reflect(Component)]
pub struct Emitter {
    /// Particles per second (`0..=`[`MAX_RATE`](Self::MAX_RATE); 0 means bursts and prefill
    /// only). Negative, non-finite or larger rates are refused by [`try_new`](Self::try_new) and
    /// [`set_rate`](Self::set_rate); one written directly is reported once and the emitter
    /// skipped.
    ///
    /// Whatever the rate, a tick creates at most as many particles as the pool has room for
    /// (its capacity under [`OverflowPolicy::ReplaceOldest`](super::OverflowPolicy)); the rest
    /// are counted as dropped without being drawn.
    pub rate: f32,
    /// Where particles appear.
    pub shape: EmitterShape,
    /// Distributions to use instead of the system's [`ParticleTemplate`].
    pub template: Option<ParticleTemplate>,
    /// When false the emitter emits nothing (its accumulator is kept).
    pub enabled: bool,
    /// Fill the target pool to capacity on the first tick.
    pub prefill: bool,
    /// Added to every new particle's velocity: what the particles inherit from what emits
    /// them (a moving torch, a ricochet), in world units per second.
    pub velocity: Vec2,
    /// Particles still to emit at once (a burst; see [`once`](Self::once)).
    #[cfg_attr(feature = "effects", serde(default))]
    burst: u32,
    #[cfg_attr(feature = "effects", serde(skip))]
    accumulator: f32,
    #[cfg_attr(feature = "effects", serde(skip))]
    prefilled: bool,
    #[reflect(ignore)]
    #[cfg_attr(feature = "effects", serde(skip))]
    rng: Option<Xoshiro256PlusPlus>,
}

/// A point emitter with no spread emitting nothing (rate 0): what an effect file's emitter
/// starts from before its fields are read.
impl Default for Emitter {
    fn default() -> Self {
        Self::new(EmitterShape::Point { spread: Vec2::ZERO }, 0.0)
    }
}

impl Emitter {
    /// An emitter with `shape` emitting `rate` particles per second.
    ///
    /// # Panics
    /// If `rate` is negative, not finite or above [`MAX_RATE`](Self::MAX_RATE); use
    /// [`try_new`](Self::try_new) to get an error instead.
    pub fn new(shape: EmitterShape, rate: f32) -> Self {
        Self::try_new(shape, rate).unwrap_or_else(|e| panic!("{e}"))
    }

    /// Like [`new`](Self::new), returning an error for a bad rate.
    pub fn try_new(shape: EmitterShape, rate: f32) -> Result<Self, IpsError> {
        let e = Self {
            rate,
            shape,
            template: None,
            enabled: true,
            prefill: false,
            velocity: Vec2::ZERO,
            burst: 0,
            accumulator: 0.0,
            prefilled: false,
            rng: None,
        };
        e.validate()?;
        Ok(e)
    }

    /// An emitter that fills the pool once over `shape` and then stays idle.
    pub fn prefill(shape: EmitterShape) -> Self {
        let mut e = Self::new(shape, 0.0);
        e.prefill = true;
        e
    }

    /// An emitter that emits `count` particles over `shape` on its first tick and is then
    /// despawned: put it beside [`OneShot`] (see [`one_shot`](Self::one_shot)).
    pub fn once(shape: EmitterShape, count: u32) -> Self {
        let mut e = Self::new(shape, 0.0);
        e.burst = count;
        e
    }

    /// A one-shot emitter entity's components: [`once`](Self::once) and the [`OneShot`] marker
    /// that despawns it when its burst is out. Spawn it with [`EmitsInto`] and a `Transform`.
    pub fn one_shot(shape: EmitterShape, count: u32) -> (Self, OneShot) {
        (Self::once(shape, count), OneShot)
    }

    /// Adds `velocity` to every new particle's (builder style): see
    /// [`velocity`](Self#structfield.velocity).
    pub fn with_velocity(mut self, velocity: Vec2) -> Self {
        self.velocity = velocity;
        self
    }

    /// Particles queued for the next tick's burst.
    pub fn queued(&self) -> u32 {
        self.burst
    }

    /// Uses `template` instead of the system's own distributions (builder style).
    pub fn with_template(mut self, template: ParticleTemplate) -> Self {
        self.template = Some(template);
        self
    }

    /// The highest rate accepted, particles per second.
    pub const MAX_RATE: f32 = 1e9;

    /// Sets the rate, with the same checks as [`try_new`](Self::try_new).
    pub fn set_rate(&mut self, rate: f32) -> Result<(), IpsError> {
        check_rate(rate)?;
        self.rate = rate;
        Ok(())
    }

    /// Takes `other`'s settings (rate, shape, template, enabled, prefill, velocity) and keeps
    /// this emitter's running state (its accumulator, queued burst and random stream): how a
    /// reloaded effect changes an emitter in place.
    pub fn set_settings(&mut self, other: &Emitter) {
        self.rate = other.rate;
        self.shape = other.shape;
        self.template = other.template;
        self.enabled = other.enabled;
        self.prefill = other.prefill;
        self.velocity = other.velocity;
    }

    /// Whether `other` has the same settings (everything [`set_settings`](Self::set_settings)
    /// copies).
    pub fn same_settings(&self, other: &Emitter) -> bool {
        self.rate == other.rate
            && self.shape == other.shape
            && self.template == other.template
            && self.enabled == other.enabled
            && self.prefill == other.prefill
            && self.velocity == other.velocity
    }

    /// Queues `n` particles to be emitted on the next tick, on top of the rate.
    pub fn burst(&mut self, n: u32) {
        self.burst = self.burst.saturating_add(n);
    }

    /// Forgets the accumulator, queued bursts and prefill state, and the random stream (it is
    /// re-seeded from the config seed on the next tick): as if newly spawned.
    pub fn reset(&mut self) {
        self.burst = 0;
        self.accumulator = 0.0;
        self.prefilled = false;
        self.rng = None;
    }

    /// Checks the rate, the shape and the template override.
    pub fn validate(&self) -> Result<(), IpsError> {
        check_rate(self.rate)?;
        let check = |field, v: Vec2| {
            finite(field, v.x as f64)?;
            finite(field, v.y as f64)
        };
        match self.shape {
            EmitterShape::Point { spread } => check("EmitterShape::Point::spread", spread)?,
            EmitterShape::Rect { half_extents } => {
                check("EmitterShape::Rect::half_extents", half_extents)?
            }
            EmitterShape::Line { start, end } => {
                check("EmitterShape::Line::start", start)?;
                check("EmitterShape::Line::end", end)?
            }
            EmitterShape::Lattice { columns, spacing } => {
                crate::error::positive("EmitterShape::Lattice::columns", columns as f64)?;
                crate::error::positive("EmitterShape::Lattice::spacing", spacing as f64)?
            }
        }
        check("Emitter::velocity", self.velocity)?;
        if let Some(t) = &self.template {
            t.validate()?;
        }
        Ok(())
    }

    /// How many particles to emit this tick, advancing the accumulator.
    fn take_count(&mut self, dt: f32, free: usize) -> usize {
        let mut n = core::mem::take(&mut self.burst) as usize;
        if self.prefill && !self.prefilled {
            self.prefilled = true;
            n = n.saturating_add(free);
        }
        self.accumulator += self.rate * dt;
        let whole = self.accumulator.floor();
        self.accumulator -= whole;
        // `as` saturates: a huge step cannot overflow.
        n.saturating_add(whole as usize)
    }
}

/// Checks a rate: finite, `>= 0` and at most [`Emitter::MAX_RATE`].
fn check_rate(rate: f32) -> Result<(), IpsError> {
    non_negative("Emitter::rate", rate)?;
    at_most("Emitter::rate", rate as f64, Emitter::MAX_RATE as f64)
}

/// What emission reads of an emitter entity.
type EmitterItem = (
    Entity,
    &'static mut Emitter,
    &'static Transform,
    Option<&'static ChildOf>,
    &'static EmitsInto,
    Has<OneShot>,
);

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
    mut systems: Query<(
        &mut ParticlePool,
        &ParticleTemplate,
        Option<&ParticleSystem>,
        Option<&Emitters>,
    )>,
    mut warned: Local<bevy::platform::collections::HashSet<Entity>>,
    mut order: Local<Vec<Entity>>,
) {
    let dt = time.delta_secs();
    // Entity order, in a buffer kept between ticks.
    order.clear();
    order.extend(emitters.iter().map(|(e, ..)| e));
    order.sort_unstable();
    for &entity in order.iter() {
        let Ok((entity, mut emitter, transform, parent, target, once)) = emitters.get_mut(entity)
        else {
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
        let Ok((mut pool, template, system, feeders)) = systems.get_mut(target.0) else {
            continue;
        };
        let free = pool.capacity().saturating_sub(pool.len());
        let wanted = emitter.take_count(dt, free);
        // No draws for spawns that cannot happen: a full pool drops them, and replacing more
        // than a pool's worth in one tick would overwrite this tick's own particles.
        let room = match pool.overflow() {
            OverflowPolicy::DropNew => free,
            OverflowPolicy::ReplaceOldest => pool.capacity(),
        };
        let n = wanted.min(room);
        pool.count_dropped((wanted - n) as u64);
        if n == 0 {
            continue;
        }
        let template = emitter.template.unwrap_or(*template);
        // The emitter's own Transform is read directly, so a newly spawned or moved emitter emits
        // at its place this tick; a parent's GlobalTransform is as of the last propagation.
        let local = transform.translation;
        let origin = match parent.and_then(|p| parents.get(p.parent()).ok()) {
            Some(g) => g.transform_point(local),
            None => local,
        }
        .truncate();
        let (shape, velocity) = (emitter.shape, emitter.velocity);
        let seed = config.seed;
        let rng = emitter.rng.get_or_insert_with(|| {
            let place = feeders
                .and_then(|f| f.entities().iter().position(|&e| e == entity))
                .unwrap_or(0);
            let name = system.map_or("", |s| &s.name);
            let when = if once { tick.0 << 24 } else { 0 };
            stream_rng(seed, name_key(name), (0xE417_0000 + place as u64) ^ when)
        });
        let mut k = 0;
        pool.spawn_batch(n, || {
            let offset = shape.offset(k, rng);
            k += 1;
            let mut p = template.sample(origin + offset, rng);
            if velocity != Vec2::ZERO {
                p.velocity += velocity;
            }
            p
        });
    }
}

/// `Emit`, after emission: one-shot emitters whose burst is out are despawned.
pub(crate) fn despawn_spent(
    spent: Query<(Entity, &Emitter), With<OneShot>>,
    mut commands: Commands,
) {
    for (e, emitter) in &spent {
        if emitter.enabled && emitter.burst == 0 {
            commands.entity(e).despawn();
        }
    }
}

/// A stable 64-bit key of a system name (Bevy's fixed-seed hasher, as for the state hash).
pub(crate) fn name_key(name: &str) -> u64 {
    use core::hash::BuildHasher;
    bevy::platform::hash::FixedHasher.hash_one(name)
}
