//! Interactions: exact methods agree with naive, probabilities match their formulas, reactions
//! apply once and balance, user rules, rule errors, every scene is deterministic, and results
//! depend only on the seed (not the method, the thread count, the SIMD paths or the tick rate).

#[path = "../common/mod.rs"]
mod common;

/// The contact budget reached by one dense spot.
mod budget;
mod cell_keys;
/// Game entities as partners.
mod colliders;
/// The draw order (spawn order per system), kept while no pool changes.
#[cfg(feature = "render")]
mod draw_order;
/// Effects as assets: spawned, reloaded, despawned, saved.
#[cfg(feature = "effects")]
mod effect_assets;
/// The scenes as effect files.
#[cfg(feature = "effects")]
mod effects;
mod exact;
/// Colliders that block fields, rates that follow a field, pushes down its gradient.
mod field_walls;
mod fields;
/// Particles that push each other.
#[cfg(feature = "effects")]
mod forces;
/// Mutated effect files: refused in one line, or run.
#[cfg(all(feature = "effects", feature = "render"))]
mod fuzz;
/// Reactions told to the game.
mod messages;
mod probabilistic;
mod properties;
mod reactions;
mod scenes;
mod semantics;
mod spawns;
/// The game's units.
mod units;

use std::collections::BTreeSet;

use bevy::prelude::*;
use bevy_ips::IpsError;
use bevy_ips::config::THESIS_BOUNDS;
use bevy_ips::detect::{AdaptiveCells, ContactRequests, ContactSet, ParticleGrid, find_contacts};
use bevy_ips::effects::EffectSpec;
use bevy_ips::prelude::*;
use bevy_ips::rules::{Kernel, Outcome, ReactionBuffer, ReactionRule, ReactionRules, RuleSystems};
use bevy_ips::scenes::{SceneParams, scene_names};
use bevy_ips::testing::headless_app;
use bevy_ips::testing::stream_rng;
use common::*;
use rand::RngExt;

/// The contacts between pools `a` and `b` under `method`, as pairs of spawn serials (which
/// survive the grid's reordering; coincident particles stay distinct). Asserts no pair twice.
pub fn contacts(
    method: DetectionMethod,
    pools: &[ParticlePool],
    a: usize,
    b: usize,
    cell: f32,
) -> BTreeSet<(u32, u32)> {
    let mut pools: Vec<ParticlePool> = pools.to_vec();
    let mut grid = ParticleGrid::default();
    let mut refs: Vec<Option<&mut ParticlePool>> = pools.iter_mut().map(Some).collect();
    grid.rebuild(
        THESIS_BOUNDS,
        cell,
        &mut refs,
        method == DetectionMethod::Grid,
    );
    let (mut out, mut table) = (Vec::new(), AdaptiveCells::default());
    let (pa, pb) = (&pools[a], &pools[b]);
    find_contacts(
        method,
        &grid,
        THESIS_BOUNDS,
        &mut table,
        (a, pa),
        (b, pb),
        &mut out,
    );
    let set: BTreeSet<(u32, u32)> = out
        .iter()
        .map(|&(i, j)| {
            let (x, y) = (pa.ids()[i as usize], pb.ids()[j as usize]);
            if a == b { (x.min(y), x.max(y)) } else { (x, y) }
        })
        .collect();
    assert_eq!(set.len(), out.len(), "{method:?} reported a pair twice");
    set
}
