//! `Integrate`: ageing, acceleration, drag and motion, then deaths by age, by leaving the world
//! and by invalid (non-finite) state.

use bevy::prelude::*;
use bevy::tasks::ParallelSliceMut;

use super::cell_keys::CellKeying;
use super::pool::{AnchorMove, DeathCause, ParticlePool};
use super::system::{Acceleration, CarriedByWind, Drag, EdgeBehavior};
use crate::config::IpsConfig;
use crate::fields::Fields;
use crate::math::CellGeometry;
use crate::math::par::CHUNK;

/// Matching slices of positions, velocities, lives, lifetimes, cell keys and anchor links
/// (empty when there are none, or no anchor moved).
type Chunk<'a> = (
    &'a mut [Vec2],
    &'a mut [Vec2],
    &'a mut [f32],
    &'a [f32],
    &'a mut [u32],
    &'a [u16],
);

/// The per-system motion parameters of one tick.
#[derive(Debug, Clone, Copy)]
pub struct Motion {
    /// Constant acceleration.
    pub acceleration: Vec2,
    /// Optional age-dependent drag.
    pub drag: Option<Drag>,
    /// The velocity the drag pulls toward: the air's for a system the wind carries
    /// ([`CarriedByWind`](super::CarriedByWind)), else zero (rest).
    pub air: Vec2,
    /// What happens at the world edge.
    pub edge: EdgeBehavior,
    /// The world bounds.
    pub bounds: Rect,
    /// The grid to write each particle's cell key for (see [`CellKeying`]), or `None`.
    pub cells: Option<CellGeometry>,
}

/// Advances every particle of `pool` by `dt` seconds, then removes the dead.
///
/// Per particle, in one pass: `life -= dt`; `position += velocity*dt + acceleration*dt²/2` and
/// `velocity += acceleration*dt` (exact under constant acceleration); then drag
/// `velocity -= (velocity − air) * k(life/lifetime) * dt` (`air` zero unless the wind carries the
/// system), with `k` at most `1 / dt` (a drag that strong
/// stops the particle in one tick instead of reversing it: stable for any drag and timestep);
/// then the edge behaviour. A particle dies when
/// its life is `<= 0` (within a thousandth of a tick, [`DeathCause::Age`]), when it is outside the
/// bounds of a `Die` system ([`DeathCause::Bounds`]), or when its position or velocity is not
/// finite ([`DeathCause::Invalid`]). Deaths are removed keeping the order of the survivors.
///
/// With [`Motion::cells`] set, the pass also writes each particle's cell key, for the grid to take.
///
/// A local-space particle ([`SimulationSpace::Local`](super::SimulationSpace)) is first carried
/// by its emitter's motion this tick (place and velocity turned, place moved), chunk by chunk; a
/// pool whose particles all follow one emitter that only moved folds the shift into the step.
///
/// The motion pass is branch-free and writes no per-particle death mark, so it vectorises: it
/// only counts the deaths of each chunk. The cause of a death is a function of the particle's new
/// state alone, so the compaction that follows (only when someone died, and only from the first
/// chunk with a death) works it out again as it moves the survivors.
pub fn integrate_pool(pool: &mut ParticlePool, motion: &Motion, dt: f32) {
    let n = pool.len();
    if n == 0 {
        return;
    }
    let chunk = if crate::math::par::parallel(n) {
        CHUNK
    } else {
        n
    };
    pool.cell_keys.geometry = None;
    let keys = &mut pool.cell_keys.keys;
    if motion.cells.is_some() {
        keys.resize(n, 0);
    } else {
        keys.clear();
    }
    macro_rules! run {
        ($edge:expr, $drag:expr) => {
            if motion.cells.is_some() {
                run::<$edge, $drag, true>(pool, motion, dt, chunk)
            } else {
                run::<$edge, $drag, false>(pool, motion, dt, chunk)
            }
        };
    }
    let first_death = match (motion.edge, motion.drag.is_some()) {
        (EdgeBehavior::Die, false) => run!(EDGE_DIE, false),
        (EdgeBehavior::Die, true) => run!(EDGE_DIE, true),
        (EdgeBehavior::Bounce, false) => run!(EDGE_BOUNCE, false),
        (EdgeBehavior::Bounce, true) => run!(EDGE_BOUNCE, true),
        (EdgeBehavior::Wrap, false) => run!(EDGE_WRAP, false),
        (EdgeBehavior::Wrap, true) => run!(EDGE_WRAP, true),
        (EdgeBehavior::Keep, false) => run!(EDGE_KEEP, false),
        (EdgeBehavior::Keep, true) => run!(EDGE_KEEP, true),
        (EdgeBehavior::Stop, false) => run!(EDGE_STOP, false),
        (EdgeBehavior::Stop, true) => run!(EDGE_STOP, true),
    };
    if let Some(first) = first_death {
        let (bounds, expired, die) = (motion.bounds, expiry(dt), motion.edge == EdgeBehavior::Die);
        pool.compact_from(first * chunk, |p, v, l, _| {
            cause_of(p, v, l, expired, die, bounds)
        });
    }
    // The keys were compacted with the particles: they match the survivors.
    pool.cell_keys.geometry = motion.cells;
}

/// Runs the motion pass over `pool` in chunks of `chunk`; returns the first chunk with a death.
fn run<const EDGE: u8, const DRAG: bool, const KEYS: bool>(
    pool: &mut ParticlePool,
    motion: &Motion,
    dt: f32,
    chunk: usize,
) -> Option<usize> {
    let ParticlePool {
        position,
        velocity,
        life,
        lifetime,
        cell_keys,
        anchors,
        ..
    } = pool;
    let (moves, links, fold) = carry::plan(anchors.as_deref_mut().and_then(|a| a.take_moves()));
    let cells = motion.cells.unwrap_or_default();
    let step = |c: &mut Chunk| step_chunk::<EDGE, DRAG, KEYS>(c, motion, &cells, moves, fold, dt);
    if chunk >= position.len() {
        // One piece: no chunk list (nothing is allocated on the serial path).
        let keys: &mut [u32] = &mut cell_keys.keys;
        let mut c: Chunk = (
            &mut position[..],
            &mut velocity[..],
            &mut life[..],
            &lifetime[..],
            keys,
            links,
        );
        return (step(&mut c) > 0).then_some(0);
    }
    // Without keys (an empty key array) every chunk gets an empty key slice.
    let key_chunks = cell_keys
        .keys
        .chunks_mut(chunk)
        .chain(core::iter::repeat_with(|| -> &mut [u32] { &mut [] }));
    let link_chunks = links
        .chunks(chunk)
        .chain(core::iter::repeat_with(|| -> &[u16] { &[] }));
    let mut chunks: Vec<Chunk> = position
        .chunks_mut(chunk)
        .zip(velocity.chunks_mut(chunk))
        .zip(life.chunks_mut(chunk))
        .zip(lifetime.chunks(chunk))
        .zip(key_chunks)
        .zip(link_chunks)
        .map(|(((((p, v), l), t), k), a)| (p, v, l, t, k, a))
        .collect();
    // Each group of chunks gives its length and its first chunk with a death; the groups come
    // back in order, so the offsets add up.
    // (Every chunk is stepped: no short-circuit.)
    let first_in = |cs: &mut [Chunk]| {
        let mut first = None;
        for (k, c) in cs.iter_mut().enumerate() {
            if step(c) > 0 && first.is_none() {
                first = Some(k);
            }
        }
        (cs.len(), first)
    };
    let exec = crate::math::Execution::current();
    let groups = chunks.par_splat_map_mut(crate::math::par::compute_pool(), None, |_, cs| {
        exec.scope(|| first_in(cs))
    });
    let mut offset = 0;
    for (len, first) in groups {
        if let Some(k) = first {
            return Some(offset + k);
        }
        offset += len;
    }
    None
}

const EDGE_DIE: u8 = 0;
const EDGE_BOUNCE: u8 = 1;
const EDGE_WRAP: u8 = 2;
const EDGE_KEEP: u8 = 3;
const EDGE_STOP: u8 = 4;

/// Life left at or below this is death by age: a thousandth of a tick absorbs the f32 rounding of
/// `life -= dt`, so that a 1 s particle dies on tick 60 at 60 Hz, not tick 61.
#[inline]
fn expiry(dt: f32) -> f32 {
    dt * 1e-3
}

#[inline(always)]
fn contains(b: Rect, p: Vec2) -> bool {
    (p.x >= b.min.x) & (p.x <= b.max.x) & (p.y >= b.min.y) & (p.y <= b.max.y)
}

#[inline(always)]
fn finite(v: Vec2) -> bool {
    (v.x.abs() < f32::INFINITY) & (v.y.abs() < f32::INFINITY)
}

/// Why a particle with this new state dies, if it does.
#[inline]
fn cause_of(p: Vec2, v: Vec2, life: f32, expired: f32, die: bool, b: Rect) -> Option<DeathCause> {
    if !(finite(p) & finite(v)) || life.is_nan() {
        Some(DeathCause::Invalid)
    } else if life <= expired {
        Some(DeathCause::Age)
    } else if die && !contains(b, p) {
        Some(DeathCause::Bounds)
    } else {
        None
    }
}

/// The constants of one tick's motion, per system.
#[derive(Clone, Copy)]
struct Step {
    dt: f32,
    half_a_dt2: Vec2,
    a_dt: Vec2,
    bounds: Rect,
    drag: Drag,
    air: Vec2,
    /// The largest drag coefficient the step applies, `1 / dt`: a stronger drag would reverse
    /// the velocity and grow it, so it stops the particle instead (stable for any drag).
    max_drag: Vec2,
    expired: f32,
}

/// Advances one particle; returns whether it is still alive. Branch-free except for wrapping.
#[inline(always)]
fn advance<const EDGE: u8, const DRAG: bool>(
    s: &Step,
    p: &mut Vec2,
    v: &mut Vec2,
    l: &mut f32,
    t: f32,
) -> bool {
    let b = s.bounds;
    let ll = *l - s.dt;
    let mut pp = *p + *v * s.dt + s.half_a_dt2;
    let mut vv = *v + s.a_dt;
    if DRAG {
        let f = (ll / t).clamp(0.0, 1.0);
        let k = s.drag.old.lerp(s.drag.young, f).min(s.max_drag);
        // With no wind `vv - air` is `vv` exactly: the same bits as a drag toward rest.
        vv -= (vv - s.air) * k * s.dt;
    }
    if EDGE == EDGE_BOUNCE {
        (pp.x, vv.x) = bounce_axis(pp.x, vv.x, b.min.x, b.max.x);
        (pp.y, vv.y) = bounce_axis(pp.y, vv.y, b.min.y, b.max.y);
    } else if EDGE == EDGE_STOP {
        (pp.x, vv.x) = stop_axis(pp.x, vv.x, b.min.x, b.max.x);
        (pp.y, vv.y) = stop_axis(pp.y, vv.y, b.min.y, b.max.y);
    } else if EDGE == EDGE_WRAP && !contains(b, pp) {
        let size = b.size();
        pp.x = b.min.x + (pp.x - b.min.x).rem_euclid(size.x);
        pp.y = b.min.y + (pp.y - b.min.y).rem_euclid(size.y);
    }
    *l = ll;
    *p = pp;
    *v = vv;
    let alive = finite(pp) & finite(vv) & (ll > s.expired);
    if EDGE == EDGE_DIE {
        alive & contains(b, pp)
    } else {
        alive
    }
}

crate::math::simd::dispatch! {
    /// One fused pass over a chunk, writing each particle's cell key too when `KEYS`; returns
    /// the number of particles that died. AVX2 where the CPU has it.
    fn step_chunk<const EDGE: u8, const DRAG: bool, const KEYS: bool>(
        c: &mut Chunk<'_>,
        m: &Motion,
        cells: &CellGeometry,
        moves: &[AnchorMove],
        fold: Fold,
        dt: f32,
    ) -> usize {
        let (position, velocity, life, lifetime, keys, links) = c;
        carry(position, velocity, links, moves, fold);
        let a = m.acceleration;
        let half_a_dt2 = 0.5 * a * dt * dt;
        let s = Step {
            dt,
            half_a_dt2: match fold {
                Fold::Shift(shift) => half_a_dt2 + shift,
                _ => half_a_dt2,
            },
            a_dt: a * dt,
            bounds: m.bounds,
            drag: m.drag.unwrap_or_default(),
            air: m.air,
            max_drag: Vec2::splat(1.0 / dt),
            expired: expiry(dt),
        };
        let particles = position
            .iter_mut()
            .zip(velocity.iter_mut())
            .zip(life.iter_mut())
            .zip(lifetime.iter());
        let mut deaths = 0u32;
        if KEYS {
            for ((((p, v), l), t), k) in particles.zip(keys.iter_mut()) {
                deaths += !advance::<EDGE, DRAG>(&s, p, v, l, *t) as u32;
                *k = cells.key(*p);
            }
        } else {
            for (((p, v), l), t) in particles {
                deaths += !advance::<EDGE, DRAG>(&s, p, v, l, *t) as u32;
            }
        }
        deaths as usize
    }
}

/// What integration reads and writes of a particle system.
type SystemMotion = (
    Entity,
    &'static mut ParticlePool,
    Option<&'static Acceleration>,
    Option<&'static Drag>,
    &'static EdgeBehavior,
    Has<CarriedByWind>,
);

/// `Integrate`: runs [`integrate_pool`] on every particle system.
pub(crate) fn integrate_particles(
    exec: Option<Res<crate::math::Execution>>,
    config: Res<IpsConfig>,
    keying: Res<CellKeying>,
    time: Res<Time>,
    fields: Option<Res<Fields>>,
    mut systems: Query<SystemMotion>,
    mut last_good: Local<LastGoodMotion>,
) {
    crate::math::Execution::of(exec.as_deref()).scope(|| {
        let dt = time.delta_secs();
        if dt <= 0.0 {
            return;
        }
        let wind = fields.as_ref().map_or(Vec2::ZERO, |f| f.wind());
        let updraft = fields.as_deref().and_then(Fields::updraft);
        for (entity, mut pool, acceleration, drag, edge, carried) in &mut systems {
            let (acceleration, drag) = motion_of(entity, acceleration, drag, &mut last_good);
            let motion = Motion {
                acceleration,
                drag,
                air: if carried { wind } else { Vec2::ZERO },
                edge: *edge,
                bounds: config.bounds,
                cells: keying.0,
            };
            integrate_pool(&mut pool, &motion, dt);
            if let (true, Some(drag), Some(up)) = (carried, drag, updraft) {
                air::lift_by_updraft(&mut pool, &drag, up, dt);
            }
        }
    })
}

mod air;
mod carry;
use carry::{Fold, carry};
mod edges;
use edges::{bounce_axis, stop_axis};
mod motion;
use motion::{LastGoodMotion, motion_of};

#[cfg(test)]
mod tests;
