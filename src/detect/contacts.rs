//! [`ContactSet`]: the contacting pairs of this tick, found once per pair of systems by the
//! current exact method and shared by every rule that needs them.

use bevy::prelude::*;

use super::exact::grid_contacts;
use super::grid::ParticleGrid;
use super::hashed::{HashedCells, hashed_contacts};
use super::method::DetectionMethod;
use super::naive::naive_contacts;
use crate::sim::{ParticlePool, SystemRegistry};
use crate::stats::IpsStats;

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
    hashed: HashedCells,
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

    /// Every pair of systems with its contacts.
    pub fn pairs(&self) -> &[PairContacts] {
        &self.pairs
    }

    /// Contacts this tick over all pairs.
    pub fn total(&self) -> u64 {
        self.pairs.iter().map(|p| p.pairs.len() as u64).sum()
    }

    /// Bytes held by the spatial-hash tables (for the memory report).
    pub fn bytes(&self) -> usize {
        self.hashed.bytes()
            + self
                .pairs
                .iter()
                .map(|p| 8 * p.pairs.capacity())
                .sum::<usize>()
    }
}

/// Finds the contacts between two pools with an exact `method`. `grid` must be sorted for
/// [`DetectionMethod::Grid`].
#[allow(clippy::too_many_arguments)]
pub fn find_contacts(
    method: DetectionMethod,
    grid: &ParticleGrid,
    table: &mut HashedCells,
    a: usize,
    pa: &ParticlePool,
    b: usize,
    pb: &ParticlePool,
    out: &mut Vec<(u32, u32)>,
) {
    let same = a == b;
    match method {
        DetectionMethod::Naive => naive_contacts(
            pa.positions(),
            pa.sizes(),
            pb.positions(),
            pb.sizes(),
            same,
            out,
        ),
        DetectionMethod::Grid => grid_contacts(grid, a, pa, b, pb, out),
        DetectionMethod::Hashed => hashed_contacts(
            table,
            pa.positions(),
            pa.sizes(),
            pb.positions(),
            pb.sizes(),
            same,
            out,
        ),
        DetectionMethod::Probabilistic | DetectionMethod::Independent => {}
    }
}

/// `Interact` (first): finds the contacts of every requested pair.
pub(crate) fn detect_contacts(
    method: Res<DetectionMethod>,
    registry: Res<SystemRegistry>,
    requests: Res<ContactRequests>,
    grid: Res<ParticleGrid>,
    pools: Query<&ParticlePool>,
    mut set: ResMut<ContactSet>,
    mut stats: ResMut<IpsStats>,
) {
    let set = &mut *set;
    let mut wanted: Vec<(usize, usize)> = requests.from_rules.clone();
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
    for (slot, &(a, b)) in set.pairs.iter_mut().zip(&wanted) {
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
            &mut set.hashed,
            a,
            pa,
            b,
            pb,
            &mut slot.pairs,
        );
    }
    stats.contacts = set.total();
    stats.total_contacts += stats.contacts;
}
