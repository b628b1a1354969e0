//! The tick in [`ForceSolver::substeps`] steps: each moves the particles taking part on by its
//! share of the tick, finds their neighbours where they are and solves from there.

use std::time::Instant;

use bevy::prelude::*;

use super::ForceStats;
use super::rule::ForceSolver;
use super::run::{ForceScratch, ms, solve};

/// Sorts the copied particles, finds their neighbours and solves the tick of `dt`: in one step
/// from where the integration left them, or, with substeps, from where the tick began, in equal
/// steps, each sorted and searched again.
pub(super) fn step(
    s: &mut ForceScratch,
    bounds: Rect,
    dt: f32,
    solver: &ForceSolver,
    stats: &mut ForceStats,
) {
    let max = solver.max_neighbours as usize;
    let n = solver.substeps_for(s.stress);
    stats.substeps = n;
    s.stress = 0.0;
    s.throw = 1.0 / (n * n) as f32;
    if n == 1 {
        sort(s, bounds, stats);
        neighbours(s, max, stats);
        solve(s, bounds, dt, solver.iterations, stats);
        return;
    }
    let (pos, vel, back) = s.bodies.inputs_mut();
    rewind(pos, vel, back, &s.accel, dt);
    let h = dt / n as f32;
    for k in 0..n {
        if k > 0 {
            s.bodies.unsort();
        }
        let (pos, vel, back) = s.bodies.inputs_mut();
        predict(pos, vel, back, &s.accel, h);
        sort(s, bounds, stats);
        neighbours(s, max, stats);
        solve(s, bounds, h, solver.iterations, stats);
    }
    // A step's stress, in the tick's units.
    s.stress *= (n * n) as f32;
}

/// Sorts the particles into the canonical order (the time joins the neighbours').
fn sort(s: &mut ForceScratch, bounds: Rect, stats: &mut ForceStats) {
    let t = Instant::now();
    s.bodies.sort(bounds, s.pairs.h_max);
    stats.ms[0] += ms(t.elapsed());
}

/// Lists the neighbours; [`ForceStats::capped`] and [`ForceStats::neighbours`] keep the largest
/// of the substeps' searches.
fn neighbours(s: &mut ForceScratch, max: usize, stats: &mut ForceStats) {
    let t = Instant::now();
    let (capped, listed) = s.bodies.find_neighbours(&s.pairs, max);
    stats.capped = stats.capped.max(capped);
    stats.neighbours = stats.neighbours.max(listed);
    stats.ms[0] += ms(t.elapsed());
}

/// Takes the particles back to where the tick began, with the velocity they had but for their
/// acceleration: the integration's semi-implicit step is `v += a·dt; x += v·dt`.
fn rewind(pos: &mut [Vec2], vel: &mut [Vec2], back: &[(u16, u32)], accel: &[Vec2], dt: f32) {
    for ((p, v), &(s, _)) in pos.iter_mut().zip(vel.iter_mut()).zip(back) {
        *p -= *v * dt;
        *v -= accel[s as usize] * dt;
    }
}

/// One semi-implicit step of `h` under each system's acceleration.
fn predict(pos: &mut [Vec2], vel: &mut [Vec2], back: &[(u16, u32)], accel: &[Vec2], h: f32) {
    for ((p, v), &(s, _)) in pos.iter_mut().zip(vel.iter_mut()).zip(back) {
        *v += accel[s as usize] * h;
        *p += *v * h;
    }
}
