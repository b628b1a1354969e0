//! The force pass's last step: the particles written back to their pools.

use bevy::prelude::*;

use super::run::{ForceScratch, Pools, local_of};
use crate::sim::{EdgeBehavior, ParticleSystemRegistry};

/// Writes the particles back to their pools, each kept inside the bounds if its system stops or
/// bounces at the edges.
pub(super) fn copy_out(
    s: &mut ForceScratch,
    registry: &ParticleSystemRegistry,
    pools: &mut Pools,
    bounds: Rect,
) {
    let b = &mut s.bodies;
    for (d, &(sys, _)) in b.back.iter().enumerate() {
        let (p, v) = (&mut b.pos[d], &mut b.vel[d]);
        match s.edge[sys as usize] {
            EdgeBehavior::Stop => keep_in(p, v, bounds, 0.0),
            EdgeBehavior::Bounce => keep_in(p, v, bounds, -1.0),
            _ => {}
        }
    }
    s.place.clear();
    s.place.resize(b.len(), 0);
    for (d, &(sys, i)) in b.back.iter().enumerate() {
        s.place[s.offset[sys as usize] + i as usize] = d as u32;
    }
    for (e, mut pool, ..) in pools.iter_mut() {
        let Some(local) = local_of(&s.pairs, registry, e) else {
            continue;
        };
        let first = s.offset[local];
        let places = &s.place[first..first + pool.len()];
        for (p, &d) in pool.positions_mut().iter_mut().zip(places) {
            *p = b.pos[d as usize];
        }
        for (v, &d) in pool.velocities_mut().iter_mut().zip(places) {
            *v = b.vel[d as usize];
        }
    }
}

/// Puts `p` back inside `bounds`, its outward velocity scaled by `keep` (0: stopped, −1:
/// reflected).
#[inline]
fn keep_in(p: &mut Vec2, v: &mut Vec2, bounds: Rect, keep: f32) {
    for axis in 0..2 {
        let (lo, hi) = (bounds.min[axis], bounds.max[axis]);
        if p[axis] < lo {
            p[axis] = lo;
            if v[axis] < 0.0 {
                v[axis] *= keep;
            }
        } else if p[axis] > hi {
            p[axis] = hi;
            if v[axis] > 0.0 {
                v[axis] *= keep;
            }
        }
    }
}
