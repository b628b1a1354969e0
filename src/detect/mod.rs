//! Interaction detection: the [`ParticleGrid`] rebuilt every tick, and the detection methods
//! ([`DetectionMethod`]) that find contacts ([`ContactSet`]) or serve cell counts.

mod adaptive;
mod contact_set;
mod exact;
mod grid;
mod lanes;
mod list;
mod naive;
mod requests;
mod touching;
mod window;

// Reached by the crate's integration tests (the methods compared pair by pair), not an API.
#[doc(hidden)]
pub use adaptive::AdaptiveCells;
#[doc(hidden)]
pub use contact_set::find_contacts;
pub use contact_set::{ContactSet, PairContacts};
use grid::Order;
pub use grid::ParticleGrid;
pub use requests::ContactRequests;
pub(crate) use requests::merge_requests;

use bevy::ecs::schedule::InternedScheduleLabel;
use bevy::ecs::system::SystemParam;
use bevy::prelude::*;

use crate::config::{DetectionMethod, IpsConfig};
use crate::schedule::{IpsSystems, IpsTick, RuleSystems};
use crate::sim::{CellKeying, ParticlePool, ParticleSystemRegistry};

/// Registers detection: the grid, its rebuild in `BuildGrid`, and contact finding at the start of
/// `Interact`.
pub(crate) struct DetectPlugin {
    /// The schedule the simulation runs in.
    pub schedule: InternedScheduleLabel,
}

impl Plugin for DetectPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<ParticleGrid>()
            .init_resource::<ContactSet>()
            .init_resource::<ContactRequests>()
            .register_type::<DetectionMethod>()
            .add_systems(
                self.schedule,
                (
                    build_grid.in_set(IpsSystems::BuildGrid),
                    contact_set::detect_contacts
                        .in_set(IpsSystems::Interact)
                        .before(RuleSystems),
                ),
            );
    }
}

/// The fewest ticks between two re-sorts of a pool under methods that do not need cell order
/// every tick.
pub const RESORT_EVERY: u64 = 16;

/// What the grid's rebuild reads.
#[derive(SystemParam)]
struct GridInputs<'w> {
    exec: Option<Res<'w, crate::math::Execution>>,
    config: Res<'w, IpsConfig>,
    method: Res<'w, DetectionMethod>,
    registry: Res<'w, ParticleSystemRegistry>,
    tick: Res<'w, IpsTick>,
}

/// `BuildGrid`: rebuilds the grid from every pool (registry order). The pools are put in cell
/// order every tick under [`DetectionMethod::Grid`]; under the other methods a pool is re-sorted
/// when its memory order has drifted far from cell order, at most every [`RESORT_EVERY`] ticks;
/// under [`DetectionMethod::Independent`] nothing is built.
fn build_grid(
    inputs: GridInputs,
    mut pools: Query<(Entity, &mut ParticlePool)>,
    mut grid: ResMut<ParticleGrid>,
    mut keying: ResMut<CellKeying>,
    mut built: Local<Vec<bool>>,
) {
    let GridInputs {
        exec,
        config,
        method,
        registry,
        tick,
    } = inputs;
    crate::math::Execution::of(exec.as_deref()).scope(|| {
        if *method == DetectionMethod::Independent {
            keying.set_if_neq(CellKeying(None));
            return;
        }
        // The grid method needs the pools in cell order every tick; the other methods only profit
        // from it (memory order close to spatial order makes every scatter and gather coherent).
        let order = if *method == DetectionMethod::Grid {
            Order::Sort
        } else {
            Order::SortIfScattered { tick: tick.0 }
        };
        // The probabilistic rules read every cell's counts: count them in the rebuild's parallel
        // tasks. The other methods' rules do not, so their counts wait for a reader (a game's, or a
        // rule with a probabilistic kernel), and a tick without one does not pay for them.
        grid.count_at_once(*method == DetectionMethod::Probabilistic);
        let total: usize = pools.iter().map(|(_, p)| p.len()).sum();
        if !crate::math::par::parallel(total) {
            // One system after the other, straight from the query: nothing allocated.
            grid.begin(config.bounds, config.cell_size, registry.len(), order);
            built.clear();
            built.resize(registry.len(), false);
            for (e, mut p) in pools.iter_mut() {
                if let Some(i) = registry.index_of_entity(e) {
                    grid.build_one(i, Some(&mut p));
                    built[i] = true;
                }
            }
            for (i, _) in built.iter().enumerate().filter(|(_, b)| !**b) {
                grid.build_one(i, None);
            }
            keying.set_if_neq(CellKeying(Some(grid.geometry())));
            return;
        }
        // One slot per registered system, in registry order, so that grid system `k` is registry
        // index `k` even when a system has lost its pool (an empty slot).
        let mut slots: Vec<Option<Mut<ParticlePool>>> = (0..registry.len()).map(|_| None).collect();
        for (e, p) in pools.iter_mut() {
            if let Some(i) = registry.index_of_entity(e) {
                slots[i] = Some(p);
            }
        }
        let mut refs: Vec<Option<&mut ParticlePool>> =
            slots.iter_mut().map(|p| p.as_deref_mut()).collect();
        grid.rebuild_with(config.bounds, config.cell_size, &mut refs, order);
        // Next tick the integrator writes the keys for this grid as it moves the particles.
        keying.set_if_neq(CellKeying(Some(grid.geometry())));
    })
}
