//! The updraft's pull on the systems the air carries: their drag pulls toward the wind in the
//! fused motion pass, and toward the updraft where heat lifts the air in this one.

use bevy::prelude::*;

use super::super::pool::ParticlePool;
use super::super::system::Drag;
use crate::fields::ScalarField;

/// Adds the updraft's share of the drag to each particle's velocity: the drag pulls toward
/// `wind + (0, u)`, and `−(v − wind − u)·k·dt` is the motion pass's `−(v − wind)·k·dt` plus
/// `u·k·dt`, with `k` the particle's drag at its age (at most `1 / dt`, as in the motion pass).
/// Sampled where the particle is after this tick's move; a particle feels it from the next.
pub(super) fn lift_by_updraft(
    pool: &mut ParticlePool,
    drag: &Drag,
    updraft: &ScalarField,
    dt: f32,
) {
    let max = 1.0 / dt;
    let n = pool.len();
    let (positions, velocities, lives, lifetimes) = (
        &pool.position[..n],
        &mut pool.velocity[..n],
        &pool.life[..n],
        &pool.lifetime[..n],
    );
    for (((p, v), l), t) in positions.iter().zip(velocities).zip(lives).zip(lifetimes) {
        let f = (l / t).clamp(0.0, 1.0);
        let k = drag.old.lerp(drag.young, f).min(Vec2::splat(max));
        v.y += updraft.sample(*p) * k.y * dt;
    }
}
