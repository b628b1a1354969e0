//! The force passes over the canonical particles: each particle gathers its own change from its
//! neighbours (and from its mirror images in the walls), so the pieces a thread writes are
//! disjoint and the sums run in one fixed order: the result is the same on any thread count.
//! Every pair term is antisymmetric (the pair's pressure reads both densities, its viscosity and
//! friction the relative velocity), so a pair's two particles move by equal and opposite amounts.

use bevy::prelude::*;

use super::bodies::Bodies;
use super::pairs::{Pair, Pairs, Walls};
use crate::math::par::for_chunks_mut;

/// A particle's densities (the sums of `(1 − q)²` and `(1 − q)³`) and the sides it has
/// neighbours on (bits: −x, +x, −y, +y).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Density {
    pub rho: f32,
    pub near: f32,
    pub sides: u8,
}

/// A particle's change from one relaxation: its displacement and (on the first) the friction's
/// change of velocity.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Push {
    pub dx: Vec2,
    pub dv: Vec2,
}

/// What every pass reads.
pub(crate) struct Ctx<'a> {
    pub bodies: &'a Bodies,
    pub pos: &'a [Vec2],
    pub vel: &'a [Vec2],
    pub pairs: &'a Pairs,
    /// Per system taking part: whether it stops at the world's edges (and so meets its walls).
    pub stops: &'a [bool],
    pub walls: Walls,
    pub dt: f32,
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
        let si = self.bodies.sys[i];
        for &j in self.bodies.neighbours(i) {
            let j = j as usize;
            let pair = self.pairs.get(si, self.bodies.sys[j]).expect("listed pair");
            let (r, n) = self.toward(i, j);
            if r < pair.h {
                f(pair, r, n, Some(j));
            }
        }
        if self.stops[si as usize]
            && let Some(pair) = self.pairs.get(si, si)
        {
            self.walls
                .near(self.pos[i], pair.h, |r, n| f(pair, r, n, None));
        }
    }
}

/// Viscosity: `out[i]`, the change of particle `i`'s velocity.
pub(crate) fn viscosity(c: &Ctx, out: &mut Vec<Vec2>) {
    out.resize(c.pos.len(), Vec2::ZERO);
    for_chunks_mut(out, |first, piece| {
        for (k, dv) in piece.iter_mut().enumerate() {
            let i = first + k;
            let vi = c.vel[i];
            let mut sum = Vec2::ZERO;
            c.each(i, |pair, r, n, j| {
                if !pair.viscous {
                    return;
                }
                // A wall's mirror image moves with the particle's velocity mirrored.
                let u = match j {
                    Some(j) => (vi - c.vel[j]).dot(n),
                    None => 2.0 * vi.dot(n),
                };
                if u > 0.0 {
                    let q = r * pair.inv_h;
                    let f = (c.dt * (1.0 - q) * (pair.linear + pair.quadratic * u)).min(1.0);
                    sum -= 0.5 * f * u * n;
                }
            });
            *dv = sum;
        }
    });
}

/// Densities: `out[i]` for particle `i` (a wall's mirror counts as a neighbour).
pub(crate) fn densities(c: &Ctx, out: &mut Vec<Density>) {
    out.resize(c.pos.len(), Density::default());
    for_chunks_mut(out, |first, piece| {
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
/// separation, cohesion), at most a quarter of its system's largest radius; with `friction`,
/// `out[i].dv`, the friction's change of its velocity.
pub(crate) fn relax(c: &Ctx, dens: &[Density], friction: bool, out: &mut Vec<Push>) {
    out.resize(c.pos.len(), Push::default());
    let dt2 = c.dt * c.dt;
    for_chunks_mut(out, |first, piece| {
        for (k, push) in piece.iter_mut().enumerate() {
            let i = first + k;
            let di = dens[i];
            let vi = c.vel[i];
            let (mut dx, mut dv) = (Vec2::ZERO, Vec2::ZERO);
            c.each(i, |pair, r, n, j| {
                let dj = j.map_or(di, |j| dens[j]);
                let q = r * pair.inv_h;
                let a = 1.0 - q;
                let mut away = 0.0;
                if pair.pressure {
                    let p = pair.k * (di.rho + dj.rho - pair.rest2) * a;
                    away += 0.5 * dt2 * (p + pair.k_near * (di.near + dj.near) * a * a);
                }
                away += 0.5 * pair.separation * (pair.h - r);
                away -= 2.0 * dt2 * pair.cohesion * q * a;
                dx -= away * n;
                if friction && pair.friction > 0.0 {
                    dv += rub(pair, r, n, vi, j.map(|j| c.vel[j]), c.dt);
                }
            });
            let limit = 0.25 * c.pairs.reach[c.bodies.sys[i] as usize];
            let len2 = dx.length_squared();
            if len2 > limit * limit {
                dx *= limit / len2.sqrt();
            }
            *push = Push { dx, dv };
        }
    });
}

/// Coulomb friction between touching particles: the tangential part of their relative velocity
/// falls by at most `friction` times the overlap a tick (what the push apart removes), never
/// past zero; half on each (a wall, which does not move, takes none: the particle all).
#[inline(always)]
fn rub(pair: &Pair, r: f32, n: Vec2, vi: Vec2, vj: Option<Vec2>, dt: f32) -> Vec2 {
    let rel = vi - vj.unwrap_or(Vec2::ZERO);
    let vt = rel - rel.dot(n) * n;
    let t = vt.length();
    if t <= 1e-9 {
        return Vec2::ZERO;
    }
    let f = (pair.friction * (pair.h - r) / (dt * t)).min(1.0);
    let share = if vj.is_some() { 0.5 } else { 1.0 };
    -share * f * vt
}
