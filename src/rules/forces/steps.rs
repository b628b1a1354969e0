//! The tick in [`ForceSolver::substeps`] steps: each moves the particles taking part on by its
//! share of the tick, finds their neighbours where they are and solves from there.

use std::time::Instant;

use bevy::prelude::*;

use super::ForceStats;
use super::bodies::Bodies;
use super::rule::ForceSolver;
use super::run::{ForceScratch, ms, solve};

/// Finds the neighbours and solves the tick of `dt`: in one step from where the integration
/// left the particles, or, with substeps, from where the tick began, in equal steps.
pub(super) fn step(
    s: &mut ForceScratch,
    bounds: Rect,
    dt: f32,
    solver: &ForceSolver,
    stats: &mut ForceStats,
) {
    let max = solver.max_neighbours as usize;
    stats.capped = 0;
    let n = solver.substeps.max(1);
    if n == 1 {
        neighbours(s, max, stats);
        solve(s, bounds, dt, solver.iterations, stats);
        return;
    }
    rewind(&mut s.bodies, &s.accel, dt);
    let h = dt / n as f32;
    for _ in 0..n {
        predict(&mut s.bodies, &s.accel, h);
        let t = Instant::now();
        s.bodies.resort(bounds, s.pairs.h_max);
        stats.ms[0] += ms(t.elapsed());
        neighbours(s, max, stats);
        solve(s, bounds, h, solver.iterations, stats);
    }
}

/// Lists the neighbours; [`ForceStats::capped`] keeps the most particles a list capped.
fn neighbours(s: &mut ForceScratch, max: usize, stats: &mut ForceStats) {
    let t = Instant::now();
    stats.capped = stats.capped.max(s.bodies.find_neighbours(&s.pairs, max));
    stats.ms[0] += ms(t.elapsed());
}

/// Takes the particles back to where the tick began, with the velocity they had but for their
/// acceleration: the integration's semi-implicit step is `v += a·dt; x += v·dt`.
fn rewind(b: &mut Bodies, accel: &[Vec2], dt: f32) {
    for ((p, v), &s) in b.pos.iter_mut().zip(b.vel.iter_mut()).zip(&b.sys) {
        *p -= *v * dt;
        *v -= accel[s as usize] * dt;
    }
}

/// One semi-implicit step of `h` under each system's acceleration.
fn predict(b: &mut Bodies, accel: &[Vec2], h: f32) {
    for ((p, v), &s) in b.pos.iter_mut().zip(b.vel.iter_mut()).zip(&b.sys) {
        *v += accel[s as usize] * h;
        *p += *v * h;
    }
}
