//! Bursts from gameplay: `commands.ips_burst("sparks", position, 30)` emits particles of a
//! system at a point on the next tick, with an optional inherited velocity.

use std::borrow::Cow;

use bevy::prelude::*;

use super::emitter::{EmitterShape, name_key};
use super::pool::{OverflowPolicy, ParticlePool};
use super::registry::ParticleSystemRegistry;
use super::template::ParticleTemplate;
use crate::config::IpsConfig;
use crate::error::{IpsError, finite};
use crate::math::rng::stream_rng;
use crate::schedule::IpsTick;

/// A one-time emission of `count` particles of the system called `system`, at `position` over
/// `shape`, each with `velocity` added to its sampled one. Queue it with
/// [`IpsCommandsExt::ips_burst`] or [`BurstQueue::push`]; it is emitted in the next tick's
/// `Emit`, through the pool's overflow policy like any emission.
#[derive(Debug, Clone, PartialEq)]
pub struct IpsBurst {
    /// The particle system's name.
    pub system: Cow<'static, str>,
    /// Where, in world units.
    pub position: Vec2,
    /// How many particles.
    pub count: u32,
    /// Added to each particle's velocity (what they inherit from what made them).
    pub velocity: Vec2,
    /// Where around `position` they appear (default: the point itself).
    pub shape: EmitterShape,
}

impl IpsBurst {
    /// `count` particles of `system` at `position`, at rest relative to it.
    pub fn new(system: impl Into<Cow<'static, str>>, position: Vec2, count: u32) -> Self {
        Self {
            system: system.into(),
            position,
            count,
            velocity: Vec2::ZERO,
            shape: EmitterShape::Point { spread: Vec2::ZERO },
        }
    }

    /// With an inherited velocity (builder style).
    pub fn with_velocity(mut self, velocity: Vec2) -> Self {
        self.velocity = velocity;
        self
    }

    /// Over `shape` around the position (builder style).
    pub fn with_shape(mut self, shape: EmitterShape) -> Self {
        self.shape = shape;
        self
    }

    /// Checks the numbers: position, velocity and shape finite. (The system's name is checked
    /// when the burst is emitted, against the systems that exist then.)
    pub fn validate(&self) -> Result<(), IpsError> {
        let check = |field, v: Vec2| {
            finite(field, v.x as f64)?;
            finite(field, v.y as f64)
        };
        check("IpsBurst::position", self.position)?;
        check("IpsBurst::velocity", self.velocity)?;
        super::Emitter::new(self.shape, 0.0).validate()
    }

    /// The order bursts are emitted in: by what they are, not by who queued them first.
    fn key(&self) -> (&str, u32, u32, u32, u32, u32) {
        let b = |x: f32| x.to_bits();
        (
            &self.system,
            b(self.position.x),
            b(self.position.y),
            self.count,
            b(self.velocity.x),
            b(self.velocity.y),
        )
    }
}

/// The bursts queued for the next tick.
#[derive(Resource, Debug, Default)]
pub struct BurstQueue {
    pending: Vec<IpsBurst>,
}

impl BurstQueue {
    /// Queues `burst` for the next tick, or refuses it with an error naming the field and the
    /// value (a NaN position, say); nothing is queued then.
    pub fn push(&mut self, burst: IpsBurst) -> Result<(), IpsError> {
        burst.validate()?;
        self.pending.push(burst);
        Ok(())
    }

    /// Bursts waiting for the next tick.
    pub fn pending(&self) -> &[IpsBurst] {
        &self.pending
    }
}

/// Bursts from [`Commands`].
pub trait IpsCommandsExt {
    /// Emits `count` particles of the system called `system` at `position` on the next tick.
    /// A bad burst (a NaN position) or an unknown system is logged with the field and the value
    /// and emits nothing.
    fn ips_burst(
        &mut self,
        system: impl Into<Cow<'static, str>>,
        position: Vec2,
        count: u32,
    ) -> &mut Self;

    /// Queues `burst` (with a velocity or a shape) for the next tick.
    fn ips_burst_with(&mut self, burst: IpsBurst) -> &mut Self;
}

impl IpsCommandsExt for Commands<'_, '_> {
    fn ips_burst(
        &mut self,
        system: impl Into<Cow<'static, str>>,
        position: Vec2,
        count: u32,
    ) -> &mut Self {
        self.ips_burst_with(IpsBurst::new(system, position, count))
    }

    fn ips_burst_with(&mut self, burst: IpsBurst) -> &mut Self {
        self.queue(move |world: &mut World| {
            let result = world.get_resource_or_init::<BurstQueue>().push(burst);
            if let Err(e) = result {
                error!("{e} (the burst is dropped)");
            }
        });
        self
    }
}

/// `Emit`, after the emitters: the queued bursts, in [`IpsBurst::key`] order, each drawing from
/// a stream keyed by the seed, the tick, its system and its place in that order, so the result
/// does not depend on the order gameplay queued them in.
pub(crate) fn emit_bursts(
    config: Res<IpsConfig>,
    tick: Res<IpsTick>,
    registry: Res<ParticleSystemRegistry>,
    mut queue: ResMut<BurstQueue>,
    mut pools: Query<(&mut ParticlePool, &ParticleTemplate)>,
) {
    if queue.pending.is_empty() {
        return;
    }
    let mut pending = core::mem::take(&mut queue.pending);
    pending.sort_by(|a, b| a.key().cmp(&b.key()));
    for (k, burst) in pending.drain(..).enumerate() {
        let Some((mut pool, template)) = registry
            .index_of(&burst.system)
            .and_then(|i| pools.get_mut(registry.entity(i)).ok())
        else {
            let e = IpsError::UnknownSystem {
                context: "a burst".into(),
                name: burst.system.into_owned(),
            };
            error!("{e} (the burst is dropped)");
            continue;
        };
        emit_one(&burst, &mut pool, template, (config.seed, tick.0, k as u64));
    }
    // The buffer goes back, so nothing is allocated once warm.
    queue.pending = pending;
}

/// Emits one burst into `pool` (bounded by its room, the rest counted as dropped).
fn emit_one(
    burst: &IpsBurst,
    pool: &mut ParticlePool,
    template: &ParticleTemplate,
    (seed, tick, place): (u64, u64, u64),
) {
    let free = pool.capacity().saturating_sub(pool.len());
    let room = match pool.overflow() {
        OverflowPolicy::DropNew => free,
        OverflowPolicy::ReplaceOldest => pool.capacity(),
    };
    let wanted = burst.count as usize;
    let n = wanted.min(room);
    pool.count_dropped((wanted - n) as u64);
    let mut rng = stream_rng(
        seed,
        name_key(&burst.system),
        0xB075_0000_0000 ^ (tick << 16) ^ place,
    );
    let mut k = 0;
    pool.spawn_batch(n, || {
        let offset = burst.shape.offset(k, &mut rng);
        k += 1;
        let mut p = template.sample(burst.position + offset, &mut rng);
        if burst.velocity != Vec2::ZERO {
            p.velocity += burst.velocity;
        }
        p
    });
}
