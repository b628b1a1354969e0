//! `Integrate`: ageing, forces, drag and motion, then deaths by age, by leaving the world and by
//! invalid (non-finite) state.

use bevy::prelude::*;
use bevy::tasks::{ComputeTaskPool, ParallelSliceMut};

use super::pool::{DeathCause, ParticlePool};
use super::system::{Acceleration, Drag, EdgeBehavior};
use crate::plugin::IpsConfig;

/// Matching slices of positions, velocities, lives and lifetimes.
type Chunk<'a> = (&'a mut [Vec2], &'a mut [Vec2], &'a mut [f32], &'a [f32]);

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
/// Per particle: `life -= dt`; `position += velocity*dt + acceleration*dt²/2` and
/// `velocity += acceleration*dt` (exact under constant acceleration); then drag
/// `velocity -= velocity * k(life/lifetime) * dt`; then the edge behaviour. A particle dies when
/// its life is `<= 0` (within a thousandth of a tick, [`DeathCause::Age`]), when it is outside the bounds of a `Die` system
/// ([`DeathCause::Bounds`]), or when its position or velocity is not finite
/// ([`DeathCause::Invalid`]). Deaths are removed keeping the order of the survivors.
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
    let ParticlePool {
        position,
        velocity,
        life,
        lifetime,
        ..
    } = pool;
    let step = |p: &mut [Vec2], v: &mut [Vec2], l: &mut [f32], t: &[f32]| {
        step_chunk(p, v, l, t, motion, dt);
    };
    if n >= PARALLEL_MIN {
        let tasks = ComputeTaskPool::get();
        // Split the four arrays into matching chunks and step them on the task pool.
        let mut pv: Vec<Chunk> = position
            .chunks_mut(CHUNK)
            .zip(velocity.chunks_mut(CHUNK))
            .zip(life.chunks_mut(CHUNK))
            .zip(lifetime.chunks(CHUNK))
            .map(|(((p, v), l), t)| (p, v, l, t))
            .collect();
        pv.par_splat_map_mut(tasks, None, |_, chunks| {
            for (p, v, l, t) in chunks.iter_mut() {
                step(p, v, l, t);
            }
        });
    } else {
        step(position, velocity, life, lifetime);
    }

    causes.clear();
    causes.resize(n, None);
    let mut deaths = 0usize;
    let die_at_edge = motion.edge == EdgeBehavior::Die;
    // Life is decremented by `dt` each tick in f32; a thousandth of a tick absorbs the rounding
    // so that a 1 s particle dies on tick 60 at 60 Hz, not tick 61.
    let expired = dt * 1e-3;
    let b = motion.bounds;
    for (((c, p), v), l) in causes
        .iter_mut()
        .zip(pool.position.iter())
        .zip(pool.velocity.iter())
        .zip(pool.life.iter())
    {
        let cause = if !(p.is_finite() && v.is_finite()) {
            Some(DeathCause::Invalid)
        } else if *l <= expired {
            Some(DeathCause::Age)
        } else if die_at_edge && !contains(b, *p) {
            Some(DeathCause::Bounds)
        } else {
            None
        };
        deaths += cause.is_some() as usize;
        *c = cause;
    }
    if deaths > 0 {
        pool.compact(causes);
    }
}

#[inline]
fn contains(b: Rect, p: Vec2) -> bool {
    p.x >= b.min.x && p.x <= b.max.x && p.y >= b.min.y && p.y <= b.max.y
}

#[inline]
fn step_chunk(
    position: &mut [Vec2],
    velocity: &mut [Vec2],
    life: &mut [f32],
    lifetime: &[f32],
    m: &Motion,
    dt: f32,
) {
    let a = m.acceleration;
    let half_a_dt2 = 0.5 * a * dt * dt;
    let a_dt = a * dt;
    for (l, _) in life.iter_mut().zip(lifetime) {
        *l -= dt;
    }
    for (p, v) in position.iter_mut().zip(velocity.iter_mut()) {
        *p += *v * dt + half_a_dt2;
        *v += a_dt;
    }
    if let Some(drag) = m.drag {
        for ((v, l), t) in velocity.iter_mut().zip(life.iter()).zip(lifetime) {
            let f = (*l / *t).clamp(0.0, 1.0);
            let k = drag.old.lerp(drag.young, f);
            *v -= *v * k * dt;
        }
    }
    let b = m.bounds;
    match m.edge {
        EdgeBehavior::Die => {}
        EdgeBehavior::Bounce => {
            for (p, v) in position.iter_mut().zip(velocity.iter_mut()) {
                bounce_axis(&mut p.x, &mut v.x, b.min.x, b.max.x);
                bounce_axis(&mut p.y, &mut v.y, b.min.y, b.max.y);
            }
        }
        EdgeBehavior::Wrap => {
            let size = b.size();
            for p in position.iter_mut() {
                if !contains(b, *p) {
                    p.x = b.min.x + (p.x - b.min.x).rem_euclid(size.x);
                    p.y = b.min.y + (p.y - b.min.y).rem_euclid(size.y);
                }
            }
        }
    }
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
