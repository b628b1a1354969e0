//! The force passes over the canonical particles: each particle gathers its own change from its
//! neighbours (and from its mirror images in the walls), so the pieces a thread writes are
//! disjoint and the sums run in one fixed order: the result is the same on any thread count.
//! Every pair term is antisymmetric (the pair's pressure reads both densities, its viscosity and
//! friction the relative velocity), so a pair's two particles move by equal and opposite amounts
//! (but for grains under an acceleration, whose separation and friction the upper one takes
//! more of: `share`).

use bevy::prelude::*;

use super::bodies::Bodies;
use super::pairs::{Pair, Pairs, Walls};
use crate::math::par::for_rows_mut_by;

/// A particle's densities (the sums of `(1 − q)²` and `(1 − q)³`) and the sides it has
/// neighbours on (bits: −x, +x, −y, +y).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Density {
    pub rho: f32,
    pub near: f32,
    pub sides: u8,
}

/// A particle's change from one relaxation: its displacement, and the part of it that only
/// stops (the separation's and the walls': it cancels an approach, it never throws the particle
/// back, so sand and walls do not bounce).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Push {
    pub dx: Vec2,
    pub firm: Vec2,
}

/// What every pass reads.
pub(crate) struct Ctx<'a> {
    pub bodies: &'a Bodies,
    pub pos: &'a [Vec2],
    pub vel: &'a [Vec2],
    pub pairs: &'a Pairs,
    /// Per system taking part: whether it stops at the world's edges (and so meets its walls).
    pub stops: &'a [bool],
    /// Per system taking part: the unit vector against its acceleration (zero without one).
    pub up: &'a [Vec2],
    pub walls: Walls,
    pub dt: f32,
    /// The share of [`LIMIT`] a relaxation of this step may move a particle by: `1/n²` in `n`
    /// substeps, so that what the pressure can throw a particle at over the tick is the same
    /// whatever the substeps (a limit in distance alone lets a step `n` times shorter throw
    /// `n²` times faster: a jet out of a cup).
    pub throw: f32,
}

impl Ctx<'_> {
    /// The distance from `i` to `j` and the unit direction toward `j`; two particles in one place
    /// are parted along x, the one earlier in the canonical order to the left.
    #[inline(always)]
    fn toward(&self, i: usize, j: usize) -> (f32, Vec2) {
        let d = self.pos[j] - self.pos[i];
        let r2 = d.length_squared();
        if r2 > 1e-12 {
            let r = r2.sqrt();
            (r, d / r)
        } else if i < j {
            (0.0, Vec2::X)
        } else {
            (0.0, Vec2::NEG_X)
        }
    }

    /// Calls `f(pair, r, n, j)` for every neighbour of `i` within its pair's radius, then
    /// `f(pair, r, n, None)` for each wall mirror within the radius of the system's own rule.
    #[inline(always)]
    fn each(&self, i: usize, mut f: impl FnMut(&Pair, f32, Vec2, Option<usize>)) {
        self.each_listed(i, |pair, r, n, j| {
            if r < pair.h {
                f(pair, r, n, j);
            }
        });
    }

    /// [`each`](Self::each), out to where the pair lists its neighbours (farther with friction).
    #[inline(always)]
    fn each_listed(&self, i: usize, mut f: impl FnMut(&Pair, f32, Vec2, Option<usize>)) {
        let si = self.bodies.sys[i];
        for &j in self.bodies.neighbours(i) {
            let j = j as usize;
            let pair = self.pairs.get(si, self.bodies.sys[j]).expect("listed pair");
            let (r, n) = self.toward(i, j);
            if r < pair.list {
                f(pair, r, n, Some(j));
            }
        }
        if self.stops[si as usize]
            && let Some(pair) = self.pairs.get(si, si)
        {
            self.walls
                .near(self.pos[i], pair.list, |r, n| f(pair, r, n, None));
        }
    }
}

/// From this many particles the force passes split over the compute pool (a neighbour sum is
/// hundreds of nanoseconds, so far fewer particles than the light passes' [`CHUNK`]s pay for a
/// task); below it, they run on the calling thread and allocate nothing.
///
/// [`CHUNK`]: crate::math::par::CHUNK
pub(crate) const PARALLEL_FROM: usize = 16 * 1024;

/// The particles of one piece of a force pass over `n`: two pieces a thread of the compute pool
/// from [`PARALLEL_FROM`] on, else all of them. Each item is its particle's own sum, so the
/// result does not depend on the pieces.
pub(crate) fn piece(n: usize) -> usize {
    let threads = crate::math::par::threads();
    if n < PARALLEL_FROM || threads < 2 || crate::math::Execution::current().serial {
        n.max(1)
    } else {
        n.div_ceil(2 * threads)
    }
}

/// Runs `work(first, piece)` over the [`piece`]s of `out`, in parallel on the compute pool.
pub(crate) fn for_pieces<T: Send>(out: &mut [T], work: impl Fn(usize, &mut [T]) + Sync) {
    for_rows_mut_by(out, 1, piece(out.len()), work);
}

/// Viscosity: `out[i]`, the change of particle `i`'s velocity.
pub(crate) fn viscosity(c: &Ctx, out: &mut Vec<Vec2>) {
    out.resize(c.pos.len(), Vec2::ZERO);
    for_pieces(out, |first, piece| {
        for (k, dv) in piece.iter_mut().enumerate() {
            let i = first + k;
            let vi = c.vel[i];
            let (mut sum, mut share) = (Vec2::ZERO, 0.0);
            c.each(i, |pair, r, n, j| {
                if !pair.viscous {
                    return;
                }
                // A wall's mirror image moves with the particle's velocity mirrored.
                let rel = match j {
                    Some(j) => vi - c.vel[j],
                    None => 2.0 * vi,
                };
                let u = rel.dot(n);
                // The linear part damps the whole relative velocity (shear too); the quadratic
                // part only stops approaches (Clavet et al.'s radial impulse).
                let q = r * pair.inv_h;
                let a = c.dt * (1.0 - q);
                let f = (a * pair.linear).min(1.0);
                let g = (a * pair.quadratic * u.max(0.0)).min(1.0 - f);
                sum -= 0.5 * (f * rel + g * u * n);
                share += 0.5 * (f + g);
            });
            // Summed over many neighbours the pulls could pass the neighbours' mean velocity and
            // reverse the motion (unstable): at most half the way there a tick.
            *dv = if share > 0.5 {
                sum * (0.5 / share)
            } else {
                sum
            };
        }
    });
}

/// Densities: `out[i]` for particle `i` (a wall's mirror counts as a neighbour).
pub(crate) fn densities(c: &Ctx, out: &mut Vec<Density>) {
    out.resize(c.pos.len(), Density::default());
    for_pieces(out, |first, piece| {
        for (k, d) in piece.iter_mut().enumerate() {
            let mut s = Density::default();
            c.each(first + k, |pair, r, n, _| {
                if pair.pressure {
                    let a = 1.0 - r * pair.inv_h;
                    s.rho += a * a;
                    s.near += a * a * a;
                    s.sides |= side_bits(n);
                }
            });
            *d = s;
        }
    });
}

/// The sides of a particle a direction `n` toward a neighbour lies on.
#[inline(always)]
fn side_bits(n: Vec2) -> u8 {
    (n.x < 0.0) as u8
        | ((n.x > 0.0) as u8) << 1
        | ((n.y < 0.0) as u8) << 2
        | ((n.y > 0.0) as u8) << 3
}

/// One relaxation: `out[i].dx`, particle `i`'s displacement (pressure, near-pressure,
/// separation, cohesion), and `out[i].firm`, the separation's and the walls' part of it (at most
/// [`LIMIT`] and [`FIRM_LIMIT`] of its system's largest radius). Returns the largest
/// [`stress`](super::run::ForceScratch::stress) of a particle in this step.
pub(crate) fn relax(c: &Ctx, dens: &[Density], out: &mut Vec<Push>) -> f32 {
    use core::sync::atomic::{AtomicU32, Ordering::Relaxed};
    out.resize(c.pos.len(), Push::default());
    let dt2 = c.dt * c.dt;
    // The bits of a non-negative float order as its value: the largest whatever the pieces.
    let most = AtomicU32::new(0);
    for_pieces(out, |first, piece| {
        let mut top = 0.0f32;
        for (k, push) in piece.iter_mut().enumerate() {
            let i = first + k;
            let di = dens[i];
            let (mut dx, mut firm, mut stress) = (Vec2::ZERO, Vec2::ZERO, 0.0f32);
            c.each(i, |pair, r, n, j| {
                let dj = j.map_or(di, |j| dens[j]);
                let q = r * pair.inv_h;
                let a = 1.0 - q;
                let mut away = 0.0;
                if pair.pressure {
                    let excess = di.rho + dj.rho - pair.rest2;
                    let p = pair.k * excess * a;
                    away += 0.5 * dt2 * (p + pair.k_near * (di.near + dj.near) * a * a);
                    stress += pair.k * excess.max(0.0) * pair.inv_h;
                }
                away -= 2.0 * dt2 * pair.cohesion * q * a;
                match j {
                    Some(j) => {
                        let apart = share(c, pair, i, j) * pair.separation * (pair.h - r);
                        dx -= away * n;
                        firm -= apart * n;
                    }
                    None => firm -= (away + 0.5 * pair.separation * (pair.h - r)) * n,
                }
            });
            let reach = c.pairs.reach[c.bodies.sys[i] as usize];
            dx = dx.clamp_length_max(LIMIT * c.throw * reach);
            firm = firm.clamp_length_max(FIRM_LIMIT * reach);
            *push = Push {
                dx: dx + firm,
                firm,
            };
            top = top.max(stress);
        }
        most.fetch_max(top.to_bits(), Relaxed);
    });
    0.5 * dt2 * f32::from_bits(most.into_inner())
}

/// Particle `i`'s share of its separation from `j`: half, but for grains (a pair with friction)
/// under an acceleration the lower one takes less and the upper one more (their two shares still
/// add up to one), so a pile carries its weight down in a few relaxations instead of being
/// squeezed (a squeezed pile flows like a liquid, whatever its friction). Macklin et al.'s
/// mass scaling (2014), with a rational sigmoid of the height difference in radii.
#[inline(always)]
fn share(c: &Ctx, pair: &Pair, i: usize, j: usize) -> f32 {
    if pair.friction <= 0.0 {
        return 0.5;
    }
    let up = c.up[c.bodies.sys[i] as usize];
    let x = STACKING * (c.pos[i] - c.pos[j]).dot(up) * pair.inv_h;
    0.5 + 0.5 * x / (1.0 + x.abs())
}

/// How steeply the share of a grain's separation falls with its depth below the other: a grain
/// one rule radius (for sand, a diameter) above another takes 7/8 of their push.
const STACKING: f32 = 3.0;

/// The most the pressure and the cohesion move a particle in one relaxation, as a share of its
/// system's largest radius: a blob pressed together cannot throw its particles out in one tick.
const LIMIT: f32 = 0.1;

/// The most the separation and the walls move a particle in one relaxation, as a share of its
/// system's largest radius (they only stop: a deep overlap is undone over a few ticks).
const FIRM_LIMIT: f32 = 0.5;

/// Coulomb friction between touching particles, on their motion over the tick (the
/// integration's step and the relaxations' pushes, from `start`): the sliding of a contact (the
/// tangential part of the two particles' relative displacement) is undone while it is at most
/// `friction` times what the contact pressed (their approach, and their overlap at `pre`, before
/// the relaxations), and cut by
/// that much when it is more; split between the two particles as their separation is (a wall,
/// which does not move, takes none).
/// `out[i]` is particle `i`'s correction: the mean of its contacts with particles (a sum would
/// overshoot where several undo the same sliding, and each overshoot shakes a pile: it creeps
/// flat), plus its walls' (a wall holds in full), no longer than the larger of the two; with
/// `walls_only`, only the walls'.
pub(crate) fn friction(
    c: &Ctx,
    start: &[Vec2],
    pre: &[Vec2],
    walls_only: bool,
    out: &mut Vec<Vec2>,
) {
    out.resize(c.pos.len(), Vec2::ZERO);
    for_pieces(out, |first, piece| {
        for (k, fix) in piece.iter_mut().enumerate() {
            let i = first + k;
            let moved = c.pos[i] - start[i];
            let (mut grains, mut count, mut walls) = (Vec2::ZERO, 0u32, Vec2::ZERO);
            c.each_listed(i, |pair, r, n, j| {
                if pair.friction <= 0.0 || (walls_only && j.is_some()) {
                    return;
                }
                let rel = moved - j.map_or(Vec2::ZERO, |j| c.pos[j] - start[j]);
                let along = rel.dot(n);
                let slide = rel - along * n;
                let t = slide.length();
                if t <= 1e-9 {
                    return;
                }
                // The overlap before the relaxations pushed the pair apart: what carries the
                // weight of the particles above.
                let before = match j {
                    Some(j) => pre[j].distance(pre[i]),
                    None => r + 2.0 * (c.pos[i] - pre[i]).dot(n),
                };
                let pressed = along.max(0.0) + (pair.h - before).max(0.0);
                let f = (pair.friction * pressed / t).min(1.0);
                if let Some(j) = j {
                    grains -= share(c, pair, i, j) * f * slide;
                    count += 1;
                } else {
                    walls -= f * slide;
                }
            });
            let grains = grains / count.max(1) as f32;
            // A wall and the grains undoing one sliding must not add up past either.
            *fix = (walls + grains).clamp_length_max(walls.length().max(grains.length()));
        }
    });
}
