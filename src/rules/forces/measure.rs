//! How compressed the liquids are now: what a benchmark or a tool reports beside the time.

use bevy::prelude::*;

use super::bodies::Bodies;
use super::pairs::{Pairs, Walls};
use super::solve::{Ctx, Density, densities};
use super::{ForceRules, ForceSolver};
use crate::config::IpsConfig;
use crate::sim::{EdgeBehavior, ParticlePool, ParticleSystemRegistry};

/// The mean compression of the liquids in `world` as they are now: over the particles of the
/// systems with a pressure of their own that have neighbours (or a wall) on every side, the mean
/// of `max(ρ/ρ₀ − 1, 0)`, with the densities the force pass computes. `None` without such a
/// system or particle. It costs a neighbour search and a density pass (it allocates): for
/// benchmarks and tools, not for every tick of a game.
pub fn measure_compression(world: &mut World) -> Option<f32> {
    let rules = world.get_resource::<ForceRules>()?.clone();
    let max = world
        .get_resource::<ForceSolver>()
        .copied()
        .unwrap_or_default()
        .max_neighbours as usize;
    let bounds = world.resource::<IpsConfig>().bounds;
    let mut pairs = Pairs::default();
    {
        let registry = world.resource::<ParticleSystemRegistry>();
        let enabled = rules.rules().iter().filter(|r| r.enabled);
        pairs.resolve(enabled, |n| registry.index_of(n), &mut Vec::new());
    }
    if pairs.is_empty() || !pairs.any_pressure {
        return None;
    }
    let index: Vec<(Entity, usize)> = {
        let registry = world.resource::<ParticleSystemRegistry>();
        let systems = &pairs.systems;
        (0..registry.len())
            .filter_map(|i| Some((registry.entity(i), systems.binary_search(&i).ok()?)))
            .collect()
    };
    let mut bodies = Bodies::default();
    let mut stops = vec![false; pairs.systems.len()];
    bodies.begin();
    let mut q = world.query::<(Entity, &ParticlePool, &EdgeBehavior)>();
    for (e, pool, edge) in q.iter(world) {
        if let Some(&(_, local)) = index.iter().find(|(x, _)| *x == e) {
            stops[local] = *edge == EdgeBehavior::Stop;
            bodies.add(local as u16, pool, Vec2::ZERO);
        }
    }
    bodies.sort(bounds, pairs.h_max);
    bodies.find_neighbours(&pairs, max);
    let mut dens: Vec<Density> = Vec::new();
    let ctx = Ctx {
        bodies: &bodies,
        pos: &bodies.pos,
        vel: &bodies.vel,
        pairs: &pairs,
        stops: &stops,
        // Densities only: no separation is split.
        up: &[],
        walls: Walls { bounds },
        dt: 1.0,
        throw: 1.0,
    };
    densities(&ctx, &mut dens);
    let (mut sum, mut n) = (0.0f64, 0u64);
    for (d, &s) in dens.iter().zip(&bodies.sys) {
        let rest = pairs.rest[s as usize];
        if rest > 0.0 && d.sides == 0b1111 {
            sum += (d.rho / rest - 1.0).max(0.0) as f64;
            n += 1;
        }
    }
    (n > 0).then(|| (sum / n as f64) as f32)
}
