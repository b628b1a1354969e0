//! Particles that push each other: [`ForceRule`]s between systems (a system with itself
//! included) — separation, a liquid's pressure (double density relaxation, Clavet et al. 2005)
//! with near-pressure, viscosity, cohesion and friction — solved once a tick in
//! [`IpsSystems::Forces`](crate::schedule::IpsSystems::Forces), after the particles move and
//! before the grid is built.
//!
//! The pass has a neighbour grid of its own, with cells as wide as the largest force radius:
//! the particles of the systems taking part are copied in and sorted by cell, then system, then
//! spawn rank, so every neighbour sum runs in the same order whatever order the pools are in
//! (the interaction grid re-sorts them, and differently under each detection method). Each
//! particle gathers its own change from its neighbours (at most
//! [`ForceSolver::max_neighbours`], the nearest cells first, counted when reached), so the
//! result is the same on any thread count and SIMD level. A system that stops at the world's
//! edges ([`EdgeBehavior::Stop`](crate::sim::EdgeBehavior::Stop)) meets them as walls: a
//! particle near one acts with its mirror image, so a liquid keeps its density at the floor and
//! sand rubs on it.
//!
//! A particle taking part steps semi-implicitly (by its new velocity over the tick: the pass
//! adds the `a·dt²/2` that the exact step left out), so a relaxation that holds a particle in
//! place also takes its velocity: sand and water at rest have no speed.

mod bodies;
mod measure;
mod pairs;
mod rule;
mod run;
mod solid;
mod solve;
mod steps;
#[cfg(test)]
mod tests;
mod write;

pub use measure::measure_compression;
pub use rule::{
    ForceRule, ForceSolver, MAX_FORCE_ITERATIONS, MAX_FORCE_NEIGHBOURS, MAX_FORCE_RADIUS,
    MAX_FORCE_STIFFNESS, MAX_FORCE_SUBSTEPS, Pressure, STABLE_STRESS, Viscosity,
};
pub(crate) use run::ForceScratch;
pub(crate) use run::apply_forces;

use bevy::prelude::*;

use crate::error::IpsError;
use crate::rules::owned::{CheckedRule, OwnedRules};

/// The force rules of the app, each with the effect it belongs to, if any.
pub type ForceRules = OwnedRules<ForceRule>;

impl CheckedRule for ForceRule {
    fn check(&self) -> Result<(), IpsError> {
        self.validate()
    }
}

/// What the force pass did in the last tick (owned by the pass, read by the stats and runners).
#[derive(Resource, Debug, Clone, Default, PartialEq)]
pub struct ForceStats {
    /// Particles that took part.
    pub particles: usize,
    /// Particles that had more neighbours than [`ForceSolver::max_neighbours`] (they summed the
    /// first ones, in a fixed order).
    pub capped: u64,
    /// Neighbours listed, summed over the particles (a pair counts once from each side; with
    /// substeps, the largest step's). Every pass's cost grows with it: the mean a particle
    /// ([`neighbours_each`](Self::neighbours_each)) rises as a liquid is pressed together (a
    /// deep one compresses under its own weight).
    pub neighbours: u64,
    /// The substeps the last tick took (between [`ForceSolver::substeps`] and
    /// [`ForceSolver::max_substeps`]).
    pub substeps: u32,
    /// [`capped`](Self::capped) summed over every tick.
    pub capped_total: u64,
    /// The fastest particle's speed after the pass (world units a second).
    pub max_speed: f32,
    /// Milliseconds in the pass's parts: the neighbours (copy, sort, lists), the viscosity, the
    /// relaxations (densities, pressure, separation, cohesion, friction), the write-back.
    pub ms: [f64; 4],
}

impl ForceStats {
    /// The names of [`ms`](Self::ms)'s parts.
    pub const PARTS: [&'static str; 4] = ["neighbours", "viscosity", "pressure", "write"];

    /// The neighbours a particle listed: [`neighbours`](Self::neighbours) over
    /// [`particles`](Self::particles) (0 without particles).
    pub fn neighbours_each(&self) -> f64 {
        self.neighbours as f64 / self.particles.max(1) as f64
    }
}

/// Registers the force rules, their solver settings, statistics and pass.
pub(crate) fn build(app: &mut App, schedule: bevy::ecs::schedule::InternedScheduleLabel) {
    app.init_resource::<ForceRules>()
        .init_resource::<ForceSolver>()
        .init_resource::<ForceStats>()
        .init_resource::<ForceScratch>()
        .register_type::<ForceSolver>()
        .add_systems(
            schedule,
            apply_forces.in_set(crate::schedule::IpsSystems::Forces),
        );
}
