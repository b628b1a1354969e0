//! `Integrate`: ageing, forces, drag and motion, then deaths by age, by leaving the world and by
//! invalid (non-finite) state.

use bevy::prelude::*;
use bevy::tasks::{ComputeTaskPool, ParallelSliceMut};

use super::pool::{DeathCause, ParticlePool};
use super::system::{Acceleration, Drag, EdgeBehavior};
use crate::plugin::IpsConfig;

/// Matching slices of positions, velocities, lives, lifetimes and death causes.
type Chunk<'a> = (
    &'a mut [Vec2],
    &'a mut [Vec2],
    &'a mut [f32],
    &'a [f32],
    &'a mut [Option<DeathCause>],
);

/// Pools at least this large are integrated in parallel chunks on Bevy's compute task pool.
const PARALLEL_MIN: usize = 32 * 1024;
const CHUNK: usize = 16 * 1024;

/// The per-system motion parameters of one tick.
#[derive(Debug, Clone, Copy)]
pub struct Motion {
    /// Constant acceleration.
    pub acceleration: Vec2,
    /// Optional age-dependent drag.
    pub drag: Option<Drag>,
    /// What happens at the world edge.
    pub edge: EdgeBehavior,
    /// The world bounds.
    pub bounds: Rect,
}

/// Advances every particle of `pool` by `dt` seconds, then removes the dead.
///
/// Per particle, in one pass: `life -= dt`; `position += velocity*dt + acceleration*dt²/2` and
/// `velocity += acceleration*dt` (exact under constant acceleration); then drag
/// `velocity -= velocity * k(life/lifetime) * dt`; then the edge behaviour. A particle dies when
/// its life is `<= 0` (within a thousandth of a tick, [`DeathCause::Age`]), when it is outside the
/// bounds of a `Die` system ([`DeathCause::Bounds`]), or when its position or velocity is not
/// finite ([`DeathCause::Invalid`]). Deaths are removed keeping the order of the survivors.
pub fn integrate_pool(
    pool: &mut ParticlePool,
    motion: &Motion,
    dt: f32,
    causes: &mut Vec<Option<DeathCause>>,
) {
    let n = pool.len();
    if n == 0 {
        return;
    }
    causes.clear();
    causes.resize(n, None);
    let ParticlePool {
        position,
        velocity,
        life,
        lifetime,
        ..
    } = pool;
    let step = |(p, v, l, t, c): &mut Chunk| -> usize {
        match (motion.edge, motion.drag.is_some()) {
            (EdgeBehavior::Die, false) => step_chunk::<EDGE_DIE, false>(p, v, l, t, c, motion, dt),
            (EdgeBehavior::Die, true) => step_chunk::<EDGE_DIE, true>(p, v, l, t, c, motion, dt),
            (EdgeBehavior::Bounce, false) => {
                step_chunk::<EDGE_BOUNCE, false>(p, v, l, t, c, motion, dt)
            }
            (EdgeBehavior::Bounce, true) => {
                step_chunk::<EDGE_BOUNCE, true>(p, v, l, t, c, motion, dt)
            }
            (EdgeBehavior::Wrap, false) => {
                step_chunk::<EDGE_WRAP, false>(p, v, l, t, c, motion, dt)
            }
            (EdgeBehavior::Wrap, true) => step_chunk::<EDGE_WRAP, true>(p, v, l, t, c, motion, dt),
        }
    };
    let chunk = if n >= PARALLEL_MIN { CHUNK } else { n };
    let mut chunks: Vec<Chunk> = position
        .chunks_mut(chunk)
        .zip(velocity.chunks_mut(chunk))
        .zip(life.chunks_mut(chunk))
        .zip(lifetime.chunks(chunk))
        .zip(causes.chunks_mut(chunk))
        .map(|((((p, v), l), t), c)| (p, v, l, t, c))
        .collect();
    let deaths: usize = if chunks.len() > 1 {
        chunks
            .par_splat_map_mut(ComputeTaskPool::get(), None, |_, cs| {
                cs.iter_mut().map(step).sum::<usize>()
            })
            .into_iter()
            .sum()
    } else {
        chunks.iter_mut().map(step).sum()
    };
    if deaths > 0 {
        pool.compact(causes);
    }
}

const EDGE_DIE: u8 = 0;
const EDGE_BOUNCE: u8 = 1;
const EDGE_WRAP: u8 = 2;

#[inline]
fn contains(b: Rect, p: Vec2) -> bool {
    p.x >= b.min.x && p.x <= b.max.x && p.y >= b.min.y && p.y <= b.max.y
}

/// One fused pass over a chunk; returns the number of deaths marked in `causes`.
#[inline]
fn step_chunk<const EDGE: u8, const DRAG: bool>(
    position: &mut [Vec2],
    velocity: &mut [Vec2],
    life: &mut [f32],
    lifetime: &[f32],
    causes: &mut [Option<DeathCause>],
    m: &Motion,
    dt: f32,
) -> usize {
    let a = m.acceleration;
    let half_a_dt2 = 0.5 * a * dt * dt;
    let a_dt = a * dt;
    let b = m.bounds;
    let size = b.size();
    let drag = m.drag.unwrap_or_default();
    // Life is decremented by `dt` each tick in f32; a thousandth of a tick absorbs the rounding
    // so that a 1 s particle dies on tick 60 at 60 Hz, not tick 61.
    let expired = dt * 1e-3;
    let mut deaths = 0;
    for ((((p, v), l), t), c) in position
        .iter_mut()
        .zip(velocity.iter_mut())
        .zip(life.iter_mut())
        .zip(lifetime)
        .zip(causes.iter_mut())
    {
        *l -= dt;
        let mut pp = *p + *v * dt + half_a_dt2;
        let mut vv = *v + a_dt;
        if DRAG {
            let f = (*l / *t).clamp(0.0, 1.0);
            let k = drag.old.lerp(drag.young, f);
            vv -= vv * k * dt;
        }
        if EDGE == EDGE_BOUNCE {
            bounce_axis(&mut pp.x, &mut vv.x, b.min.x, b.max.x);
            bounce_axis(&mut pp.y, &mut vv.y, b.min.y, b.max.y);
        } else if EDGE == EDGE_WRAP && !contains(b, pp) {
            pp.x = b.min.x + (pp.x - b.min.x).rem_euclid(size.x);
            pp.y = b.min.y + (pp.y - b.min.y).rem_euclid(size.y);
        }
        *p = pp;
        *v = vv;
        let cause = if !(pp.is_finite() && vv.is_finite()) {
            Some(DeathCause::Invalid)
        } else if *l <= expired {
            Some(DeathCause::Age)
        } else if EDGE == EDGE_DIE && !contains(b, pp) {
            Some(DeathCause::Bounds)
        } else {
            None
        };
        deaths += cause.is_some() as usize;
        *c = cause;
    }
    deaths
}

#[inline]
fn bounce_axis(p: &mut f32, v: &mut f32, min: f32, max: f32) {
    if *p < min {
        *p = (2.0 * min - *p).min(max);
        *v = v.abs();
    } else if *p > max {
        *p = (2.0 * max - *p).max(min);
        *v = -v.abs();
    }
}

/// Scratch kept between ticks so integration allocates nothing once warm.
#[derive(Default)]
pub(crate) struct IntegrateScratch(Vec<Option<DeathCause>>);

/// `Integrate`: runs [`integrate_pool`] on every particle system.
pub(crate) fn integrate_particles(
    config: Res<IpsConfig>,
    time: Res<Time>,
    mut systems: Query<(
        &mut ParticlePool,
        Option<&Acceleration>,
        Option<&Drag>,
        &EdgeBehavior,
    )>,
    mut scratch: Local<IntegrateScratch>,
) {
    let dt = time.delta_secs();
    if dt <= 0.0 {
        return;
    }
    for (mut pool, acceleration, drag, edge) in &mut systems {
        let motion = Motion {
            acceleration: acceleration.map_or(Vec2::ZERO, |a| a.0),
            drag: drag.copied(),
            edge: *edge,
            bounds: config.bounds,
        };
        integrate_pool(&mut pool, &motion, dt, &mut scratch.0);
    }
}
