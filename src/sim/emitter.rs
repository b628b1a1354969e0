//! Emitters: entities with a [`Transform`] that feed one particle system through the
//! [`EmitsInto`] relationship. Several emitters may feed one system.

use bevy::prelude::*;
use rand::rngs::Xoshiro256PlusPlus;

use super::template::ParticleTemplate;
use crate::error::{IpsError, at_most, finite, non_negative};

mod emit;
mod shape;
pub(crate) use emit::{despawn_spent, draw_local_anchors, emit_particles};
pub use shape::{EmitDirection, EmitterShape};

/// Where an emitter's particles live: in the world (the default: once emitted they go their own
/// way), or in the emitter's local space (they move with it — its translation and rotation,
/// their velocities turned with it — so a torch carried by a player carries its flames).
///
/// Local-space particles are still stored and seen at their world positions: the grid, the
/// fields, the colliders, the force rules and every reaction meet them where they are drawn.
/// Each fixed tick, before emission, every local particle is carried by its emitter's motion
/// since the last tick (read as emission reads it); accelerations, drag and the wind then act
/// on the velocity relative to the emitter, and a collider bounces or stops that relative
/// motion (the carry itself is not swept against colliders). A despawned emitter, or one
/// switched to world space, leaves its particles in the world where they are.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
pub enum SimulationSpace {
    /// Particles move on their own once emitted.
    #[default]
    World,
    /// Particles move with the emitter that spawned them.
    Local,
}

impl SimulationSpace {
    /// Both spaces, for pickers.
    pub const ALL: [SimulationSpace; 2] = [SimulationSpace::World, SimulationSpace::Local];

    /// A short lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            SimulationSpace::World => "world",
            SimulationSpace::Local => "local",
        }
    }

    /// Whether this is world space (the default, not written to effect files).
    pub fn is_world(&self) -> bool {
        *self == SimulationSpace::World
    }
}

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
    /// Which way new particles move: the template's velocity turned by the emitter's
    /// rotation (the default), or its speed away from the shape's centre, or along the
    /// emitter's up.
    #[cfg_attr(
        feature = "effects",
        serde(skip_serializing_if = "EmitDirection::is_template")
    )]
    pub direction: EmitDirection,
    /// The share of the emitter's own velocity (its motion over the last fixed tick, so the
    /// same at any frame rate) that new particles take: 0 (the default) none, 1 all of it.
    #[cfg_attr(feature = "effects", serde(skip_serializing_if = "is_zero"))]
    pub inherit_velocity: f32,
    /// Particles per world unit the emitter travels, on top of `rate` (`0..=`
    /// [`MAX_RATE`](Self::MAX_RATE)): a fast emitter leaves an even line, one particle each
    /// `1 / per_distance` along its path.
    #[cfg_attr(feature = "effects", serde(skip_serializing_if = "is_zero"))]
    pub per_distance: f32,
    /// Whether the particles move with the emitter (see [`SimulationSpace`]).
    #[cfg_attr(
        feature = "effects",
        serde(skip_serializing_if = "SimulationSpace::is_world")
    )]
    pub space: SimulationSpace,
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
    /// Where the emitter was at the last tick (its motion since, for the path and the
    /// inherited velocity), and how far it has travelled past its last particle by distance.
    #[cfg_attr(feature = "effects", serde(skip))]
    last: Option<Vec2>,
    #[cfg_attr(feature = "effects", serde(skip))]
    travelled: f32,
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
            direction: EmitDirection::Template,
            inherit_velocity: 0.0,
            per_distance: 0.0,
            space: SimulationSpace::World,
            burst: 0,
            accumulator: 0.0,
            prefilled: false,
            rng: None,
            last: None,
            travelled: 0.0,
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

    /// Gives new particles `share` of the emitter's own velocity (builder style): see
    /// [`inherit_velocity`](Self#structfield.inherit_velocity).
    pub fn inheriting(mut self, share: f32) -> Self {
        self.inherit_velocity = share;
        self
    }

    /// Emits `per_unit` particles per world unit travelled as well (builder style): see
    /// [`per_distance`](Self#structfield.per_distance).
    pub fn per_distance(mut self, per_unit: f32) -> Self {
        self.per_distance = per_unit;
        self
    }

    /// Keeps the particles in `space` (builder style): see [`SimulationSpace`].
    pub fn in_space(mut self, space: SimulationSpace) -> Self {
        self.space = space;
        self
    }

    /// Moves new particles `direction` (builder style).
    pub fn moving(mut self, direction: EmitDirection) -> Self {
        self.direction = direction;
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

    /// Takes `other`'s settings (rate, shape, template, enabled, prefill, velocity,
    /// direction, inherited share, rate by distance, space) and keeps this emitter's running state
    /// (its accumulators, queued burst, random stream and last place): how a reloaded effect
    /// changes an emitter in place.
    pub fn set_settings(&mut self, other: &Emitter) {
        self.rate = other.rate;
        self.shape = other.shape;
        self.template = other.template;
        self.enabled = other.enabled;
        self.prefill = other.prefill;
        self.velocity = other.velocity;
        self.direction = other.direction;
        self.inherit_velocity = other.inherit_velocity;
        self.per_distance = other.per_distance;
        self.space = other.space;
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
            && self.direction == other.direction
            && self.inherit_velocity == other.inherit_velocity
            && self.per_distance == other.per_distance
            && self.space == other.space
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
        self.last = None;
        self.travelled = 0.0;
    }

    /// Checks the rate, the shape and the template override.
    pub fn validate(&self) -> Result<(), IpsError> {
        check_rate(self.rate)?;
        let check = |field, v: Vec2| {
            finite(field, v.x as f64)?;
            finite(field, v.y as f64)
        };
        self.shape.validate()?;
        check("Emitter::velocity", self.velocity)?;
        finite("Emitter::inherit_velocity", self.inherit_velocity as f64)?;
        non_negative("Emitter::per_distance", self.per_distance)?;
        at_most(
            "Emitter::per_distance",
            self.per_distance as f64,
            Self::MAX_RATE as f64,
        )?;
        if let Some(t) = &self.template {
            t.validate()?;
        }
        Ok(())
    }

    /// The particles to emit at once this tick: the queued burst, and the pool's room on a
    /// prefill's first tick.
    fn take_at_once(&mut self, free: usize) -> usize {
        let mut n = core::mem::take(&mut self.burst) as usize;
        if self.prefill && !self.prefilled {
            self.prefilled = true;
            n = n.saturating_add(free);
        }
        n
    }

    /// How many particles to emit this tick by rate, advancing the accumulator.
    fn take_count(&mut self, dt: f32) -> usize {
        self.accumulator += self.rate * dt;
        let whole = self.accumulator.floor();
        self.accumulator -= whole;
        // `as` saturates: a huge step cannot overflow.
        whole as usize
    }
}

/// Whether a setting is at its default 0 (not written to effect files).
#[cfg(feature = "effects")]
fn is_zero(v: &f32) -> bool {
    *v == 0.0
}

/// Checks a rate: finite, `>= 0` and at most [`Emitter::MAX_RATE`].
fn check_rate(rate: f32) -> Result<(), IpsError> {
    non_negative("Emitter::rate", rate)?;
    at_most("Emitter::rate", rate as f64, Emitter::MAX_RATE as f64)
}

/// A stable 64-bit key of a system name (Bevy's fixed-seed hasher, as for the state hash).
pub(crate) fn name_key(name: &str) -> u64 {
    use core::hash::BuildHasher;
    bevy::platform::hash::FixedHasher.hash_one(name)
}
