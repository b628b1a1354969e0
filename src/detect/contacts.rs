//! [`ContactSet`]: the contacting pairs of this tick, found once per pair of systems by the
//! current exact method and shared by every rule that needs them.

use bevy::prelude::*;

use super::adaptive::AdaptiveCells;
use super::exact::grid_contacts_range;
use super::grid::ParticleGrid;
use super::naive::naive_contacts;
use crate::config::DetectionMethod;
use crate::math::par::ordered_chunks;
use crate::sim::{ParticlePool, SystemRegistry};

/// The contacts between two systems (registry indices `a <= b`): `(i, j)` with `i` in `a`, `j`
/// in `b`; for `a == b`, `i < j`. Each contacting pair appears exactly once.
#[derive(Debug, Clone, Default)]
pub struct PairContacts {
    /// First system.
    pub a: usize,
    /// Second system.
    pub b: usize,
    /// The pairs.
    pub pairs: Vec<(u32, u32)>,
}

/// Which pairs of systems need contacts: the rules' and any a game adds by name.
#[derive(Resource, Debug, Default, Clone)]
pub struct ContactRequests {
    /// Pairs of system names requested by game code (e.g. for a user rule system).
    pub names: Vec<(String, String)>,
    pub(crate) from_rules: Vec<(usize, usize)>,
}

impl ContactRequests {
    /// Asks for contacts between the systems called `a` and `b` every tick.
    pub fn add(&mut self, a: impl Into<String>, b: impl Into<String>) {
        let pair = (a.into(), b.into());
        if !self.names.contains(&pair) {
            self.names.push(pair);
        }
    }
}

/// The contacts found this tick, for every requested pair, by the current exact method (empty
/// under the probabilistic and independent methods).
#[derive(Resource, Debug, Default)]
pub struct ContactSet {
    pairs: Vec<PairContacts>,
    adaptive: AdaptiveCells,
    since_start: u64,
}

impl ContactSet {
    /// The contacts between systems `a` and `b` as `(index in a, index in b)`, or `None` if the
    /// pair was not requested (or the method is not exact).
    pub fn between(&self, a: usize, b: usize) -> Option<impl Iterator<Item = (u32, u32)> + '_> {
        let (lo, hi) = (a.min(b), a.max(b));
        let found = self.pairs.iter().find(|p| p.a == lo && p.b == hi)?;
        let swap = a > b;
        Some(
            found
                .pairs
                .iter()
                .map(move |&(i, j)| if swap { (j, i) } else { (i, j) }),
        )
    }

    /// Contacts found since start (or since [`reset_count`](Self::reset_count)), over all pairs.
    pub fn found_since_start(&self) -> u64 {
        self.since_start
    }

    /// Starts the count of [`found_since_start`](Self::found_since_start) again (a scene reset).
    pub fn reset_count(&mut self) {
        self.since_start = 0;
    }

    /// Every pair of systems with its contacts.
    pub fn pairs(&self) -> &[PairContacts] {
        &self.pairs
    }

    /// Contacts this tick over all pairs.
    pub fn total(&self) -> u64 {
        self.pairs.iter().map(|p| p.pairs.len() as u64).sum()
    }

    /// Bytes held by the fine grids and contact lists (for the memory report).
    pub fn bytes(&self) -> usize {
        self.adaptive.bytes()
            + self
                .pairs
                .iter()
                .map(|p| 8 * p.pairs.capacity())
                .sum::<usize>()
    }
}

/// Finds the contacts between two pools with an exact `method`. `grid` must be sorted for
/// [`DetectionMethod::Grid`]; `bounds` is the world (for [`DetectionMethod::Adaptive`]).
///
/// Large searches are split into chunks of `a` run on Bevy's compute task pool; the chunks'
/// contacts are joined in order, so the result is the same on any number of threads.
#[allow(clippy::too_many_arguments)]
pub fn find_contacts(
    method: DetectionMethod,
    grid: &ParticleGrid,
    bounds: Rect,
    table: &mut AdaptiveCells,
    a: usize,
    pa: &ParticlePool,
    b: usize,
    pb: &ParticlePool,
    out: &mut Vec<(u32, u32)>,
) {
    let same = a == b;
    let n = pa.len();
    match method {
        DetectionMethod::Naive => naive_contacts(
            pa.positions(),
            pa.sizes(),
            pb.positions(),
            pb.sizes(),
            same,
            out,
        ),
        DetectionMethod::Grid => {
            if grid.is_sorted() && !pa.is_empty() && !pb.is_empty() {
                let mut parts = core::mem::take(&mut table.parts);
                ordered_chunks(n, out, &mut parts, |r, o| {
                    grid_contacts_range(grid, a, pa, b, pb, r, o)
                });
                table.parts = parts;
            }
        }
        DetectionMethod::Adaptive => {
            // The pools keep a bound of their sizes: no scan of the sizes every tick.
            let Some(g) = table.build(
                bounds,
                pa.positions(),
                pa.sizes(),
                pa.size_bound(),
                pb.positions(),
                pb.sizes(),
                pb.size_bound(),
                same,
            ) else {
                return;
            };
            let mut parts = core::mem::take(&mut table.parts);
            let cells = &*table;
            let (pos, size) = (pa.positions(), pa.sizes());
            ordered_chunks(n, out, &mut parts, |r, o| {
                cells.scan(&g, same, pos, size, r, o)
            });
            table.parts = parts;
        }
        DetectionMethod::Probabilistic | DetectionMethod::Independent => {}
    }
}

/// `Interact` (first): finds the contacts of every requested pair.
#[allow(clippy::too_many_arguments)]
pub(crate) fn detect_contacts(
    config: Res<crate::config::IpsConfig>,
    method: Res<DetectionMethod>,
    registry: Res<SystemRegistry>,
    requests: Res<ContactRequests>,
    grid: Res<ParticleGrid>,
    pools: Query<&ParticlePool>,
    mut set: ResMut<ContactSet>,
    mut wanted: Local<Vec<(usize, usize)>>,
) {
    let set = &mut *set;
    // The pairs, in a buffer kept between ticks.
    let wanted = &mut *wanted;
    wanted.clear();
    wanted.extend_from_slice(&requests.from_rules);
    for (a, b) in &requests.names {
        if let (Some(a), Some(b)) = (registry.index_of(a), registry.index_of(b)) {
            wanted.push((a.min(b), a.max(b)));
        }
    }
    wanted.sort_unstable();
    wanted.dedup();
    if !method.is_exact() {
        wanted.clear();
    }
    set.pairs.resize_with(wanted.len(), PairContacts::default);
    for (slot, &(a, b)) in set.pairs.iter_mut().zip(wanted.iter()) {
        slot.a = a;
        slot.b = b;
        slot.pairs.clear();
        let (Ok(pa), Ok(pb)) = (pools.get(registry.entity(a)), pools.get(registry.entity(b)))
        else {
            continue;
        };
        find_contacts(
            *method,
            &grid,
            config.bounds,
            &mut set.adaptive,
            a,
            pa,
            b,
            pb,
            &mut slot.pairs,
        );
    }
    set.since_start += set.total();
}
