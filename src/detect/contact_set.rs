//! [`ContactSet`]: the contacting pairs of this tick, found once per pair of systems by the
//! current exact method and shared by every rule that needs them.

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;

use super::adaptive::AdaptiveCells;
use super::exact::{grid_contacts_range, grid_touch_range};
use super::grid::ParticleGrid;
use super::list::ContactList;
use super::naive::naive_contacts;
use super::requests::{ContactRequests, merge_requests};
use super::touching::ContactSink;
use crate::config::DetectionMethod;
use crate::math::par::chunked_bits;
use crate::sim::{ParticlePool, ParticleSystemRegistry};

/// The contacts between two systems (registry indices `a <= b`): `(i, j)` with `i` in `a`, `j`
/// in `b`. Each contacting pair appears exactly once (for `a == b`, in one of its two orders).
/// A pair that only rules marking their subjects need is not listed: only which particles of `a`
/// touch `b` is kept (and how many contacts there were).
#[derive(Debug, Clone, Default)]
pub struct PairContacts {
    a: usize,
    b: usize,
    listed: bool,
    list: ContactList,
    touched: Vec<u64>,
    found: u64,
    overflow: u64,
}

impl PairContacts {
    /// The first system's registry index.
    pub fn a(&self) -> usize {
        self.a
    }

    /// The second system's registry index.
    pub fn b(&self) -> usize {
        self.b
    }

    /// Whether the pairs are listed (see [`pairs`](Self::pairs)).
    pub fn is_listed(&self) -> bool {
        self.listed
    }

    /// The pairs `(index in a, index in b)`, in the order the method found them; none when the
    /// pair is not [listed](Self::is_listed).
    pub fn pairs(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        self.list.iter()
    }

    /// How many contacts were found, listed or not (those past the budget too).
    pub fn found(&self) -> u64 {
        self.found
    }

    /// How many contacts were found but not listed, past the tick's budget
    /// ([`IpsConfig::max_listed_contacts`](crate::config::IpsConfig::max_listed_contacts)).
    pub fn overflow(&self) -> u64 {
        self.overflow
    }
}

/// The contacts found this tick, for every requested pair, by the current exact method (empty
/// under the probabilistic and independent methods).
#[derive(Resource, Debug, Default)]
pub struct ContactSet {
    pairs: Vec<PairContacts>,
    adaptive: AdaptiveCells,
    since_start: u64,
    overflow_since_start: u64,
}

impl ContactSet {
    /// The contacts between systems `a` and `b` as `(index in a, index in b)`, or `None` if the
    /// pair was not requested with its pairs listed (see [`ContactRequests::add`]), or the
    /// method is not exact.
    pub fn between(&self, a: usize, b: usize) -> Option<impl Iterator<Item = (u32, u32)> + '_> {
        let (lo, hi) = (a.min(b), a.max(b));
        let found = self
            .pairs
            .iter()
            .find(|p| p.a == lo && p.b == hi && p.listed)?;
        let swap = a > b;
        Some(
            found
                .pairs()
                .map(move |(i, j)| if swap { (j, i) } else { (i, j) }),
        )
    }

    /// For a pair of systems kept unlisted, which particles of `subject` (the pair's first
    /// system) touch `partner`: one bit a particle.
    pub(crate) fn touched(&self, subject: usize, partner: usize) -> Option<&[u64]> {
        let found = self
            .pairs
            .iter()
            .find(|p| p.a == subject && p.b == partner && !p.listed)?;
        Some(&found.touched)
    }

    /// Contacts found since start (or since [`reset_count`](Self::reset_count)), over all pairs.
    pub fn found_since_start(&self) -> u64 {
        self.since_start
    }

    /// Starts the count of [`found_since_start`](Self::found_since_start) again (a scene reset).
    pub fn reset_count(&mut self) {
        self.since_start = 0;
        self.overflow_since_start = 0;
    }

    /// Every pair of systems with its contacts.
    pub fn pairs(&self) -> &[PairContacts] {
        &self.pairs
    }

    /// Contacts this tick over all pairs.
    pub fn total(&self) -> u64 {
        self.pairs.iter().map(PairContacts::found).sum()
    }

    /// Contacts found this tick but not listed, over the budget
    /// ([`IpsConfig::max_listed_contacts`](crate::config::IpsConfig::max_listed_contacts)): the
    /// rules did not see them.
    pub fn overflow(&self) -> u64 {
        self.pairs.iter().map(PairContacts::overflow).sum()
    }

    /// Contacts over the budget since start (or since [`reset_count`](Self::reset_count)).
    pub fn overflow_since_start(&self) -> u64 {
        self.overflow_since_start
    }

    /// Bytes held by the fine grids and contact lists (for the memory report).
    pub(crate) fn bytes(&self) -> usize {
        let pair = |p: &PairContacts| p.list.bytes() + 8 * p.touched.capacity();
        self.adaptive.bytes() + self.pairs.iter().map(pair).sum::<usize>()
    }
}

/// Finds the contacts between two pools with an exact `method` and appends them to `out`. `grid`
/// must be sorted for [`DetectionMethod::Grid`]; `bounds` is the world (for
/// [`DetectionMethod::Adaptive`]). The pairs are those [`ContactSet::between`] gives.
pub fn find_contacts(
    method: DetectionMethod,
    grid: &ParticleGrid,
    bounds: Rect,
    table: &mut AdaptiveCells,
    a: Side,
    b: Side,
    out: &mut Vec<(u32, u32)>,
) {
    let mut list = ContactList::default();
    let search = Search {
        method,
        grid,
        bounds,
    };
    find_into(search, table, (a, b), &mut list, usize::MAX);
    out.extend(list.iter());
}

/// A system and its pool.
pub(crate) type Side<'a> = (usize, &'a ParticlePool);

/// What a search reads besides the pools: the exact method, the grid (sorted for
/// [`DetectionMethod::Grid`]) and the world's bounds (for [`DetectionMethod::Adaptive`]).
#[derive(Clone, Copy)]
struct Search<'a> {
    method: DetectionMethod,
    grid: &'a ParticleGrid,
    bounds: Rect,
}

/// [`find_contacts`] into a [`ContactList`] of at most `cap` pairs (the rest counted in its
/// overflow). Large searches are split into chunks of `a` run on Bevy's compute task pool, each
/// chunk's contacts in its own piece, in chunk order, so the result is the same on any number
/// of threads.
fn find_into(
    Search {
        method,
        grid,
        bounds,
    }: Search,
    table: &mut AdaptiveCells,
    ((a, pa), (b, pb)): (Side, Side),
    list: &mut ContactList,
    cap: usize,
) {
    let same = a == b;
    let n = pa.len();
    list.clear();
    match method {
        DetectionMethod::Naive => list.fill_one(cap, |piece| {
            naive_contacts(
                pa.positions(),
                pa.sizes(),
                pb.positions(),
                pb.sizes(),
                same,
                piece,
            )
        }),
        DetectionMethod::Grid => {
            if grid.is_sorted() && !pa.is_empty() && !pb.is_empty() {
                list.fill_chunks(n, cap, |r, piece| {
                    grid_contacts_range(grid, a, pa, b, pb, r, piece)
                });
            }
        }
        DetectionMethod::Adaptive => {
            let Some(g) = table.build_pools(bounds, pa, (b, pb), same) else {
                return;
            };
            let cells = &*table;
            let (pos, size) = (pa.positions(), pa.sizes());
            list.fill_chunks(n, cap, |r, piece| cells.scan(&g, pos, size, r, piece));
        }
        DetectionMethod::Probabilistic | DetectionMethod::Independent => {}
    }
}

/// Which particles of `pa` touch `pb` (different systems), into the bitset `touched`, with an
/// exact `method`; returns the number of contacts. Every method marks them as it scans (naive
/// with a sink that sets the bits), so no list is made and no budget applies: every method
/// gives the same bits.
fn touch_into(
    search: Search,
    table: &mut AdaptiveCells,
    (_, pa): Side,
    (b, pb): Side,
    touched: &mut Vec<u64>,
) -> u64 {
    let Search {
        method,
        grid,
        bounds,
    } = search;
    let n = pa.len();
    touched.clear();
    touched.resize(n.div_ceil(64), 0);
    match method {
        DetectionMethod::Adaptive => {
            let Some(g) = table.build_pools(bounds, pa, (b, pb), false) else {
                return 0;
            };
            let cells = &*table;
            let (pos, size) = (pa.positions(), pa.sizes());
            chunked_bits(n, touched, |r, words| cells.touch(&g, pos, size, r, words))
        }
        DetectionMethod::Grid if grid.is_sorted() && !pb.is_empty() => {
            chunked_bits(n, touched, |r, words| {
                grid_touch_range(grid, (pa, b, pb), r, words)
            })
        }
        DetectionMethod::Naive => {
            let mut sink = TouchBits {
                words: touched,
                found: 0,
            };
            let (ap, asz) = (pa.positions(), pa.sizes());
            naive_contacts(ap, asz, pb.positions(), pb.sizes(), false, &mut sink);
            sink.found
        }
        _ => 0,
    }
}

/// Naive's marking scan: sets the bit of each contact's first particle and counts the contacts.
struct TouchBits<'a> {
    words: &'a mut [u64],
    found: u64,
}

impl ContactSink for TouchBits<'_> {
    #[inline]
    fn push(&mut self, i: u32, _j: u32) {
        self.words[i as usize / 64] |= 1 << (i % 64);
        self.found += 1;
    }
}

/// What contact detection reads.
#[derive(SystemParam)]
pub(crate) struct DetectInputs<'w, 's> {
    exec: Option<Res<'w, crate::math::Execution>>,
    config: Res<'w, crate::config::IpsConfig>,
    method: Res<'w, DetectionMethod>,
    registry: Res<'w, ParticleSystemRegistry>,
    requests: Res<'w, ContactRequests>,
    grid: Res<'w, ParticleGrid>,
    pools: Query<'w, 's, &'static ParticlePool>,
}

/// The pairs detection lists or marks this tick: the rules' and the game's (always listed),
/// merged; none under a method that is not exact.
fn wanted_pairs(
    wanted: &mut Vec<(usize, usize, bool)>,
    requests: &ContactRequests,
    registry: &ParticleSystemRegistry,
    exact: bool,
) {
    wanted.clear();
    if !exact {
        return;
    }
    wanted.extend_from_slice(&requests.from_rules);
    for (a, b) in &requests.names {
        if let (Some(a), Some(b)) = (registry.index_of(a), registry.index_of(b)) {
            wanted.push((a.min(b), a.max(b), true));
        }
    }
    merge_requests(wanted);
}

/// `Interact` (first): finds the contacts of every requested pair.
pub(crate) fn detect_contacts(
    inputs: DetectInputs,
    mut set: ResMut<ContactSet>,
    mut wanted: Local<Vec<(usize, usize, bool)>>,
) {
    let DetectInputs {
        exec,
        config,
        method,
        registry,
        requests,
        grid,
        pools,
    } = inputs;
    crate::math::Execution::of(exec.as_deref()).scope(|| {
        let set = &mut *set;
        // The pairs, in a buffer kept between ticks; the game's are always listed.
        let wanted = &mut *wanted;
        wanted_pairs(wanted, &requests, &registry, method.is_exact());
        set.pairs.resize_with(wanted.len(), PairContacts::default);
        // The tick's budget of listed contacts, spent pair by pair in order; a pair with more
        // contacts than are left lists none (the same under every exact method).
        let mut budget = config.max_listed_contacts;
        for (slot, &(a, b, listed)) in set.pairs.iter_mut().zip(wanted.iter()) {
            slot.a = a;
            slot.b = b;
            // A system against itself is always listed (its rules mark both sides of a pair).
            slot.listed = listed || a == b;
            slot.list.clear();
            slot.touched.clear();
            slot.found = 0;
            slot.overflow = 0;
            let (Ok(pa), Ok(pb)) = (pools.get(registry.entity(a)), pools.get(registry.entity(b)))
            else {
                continue;
            };
            let search = Search {
                method: *method,
                grid: &grid,
                bounds: config.bounds,
            };
            if slot.listed {
                let (table, list) = (&mut set.adaptive, &mut slot.list);
                let sides = ((a, pa), (b, pb));
                find_into(search, table, sides, list, budget);
                slot.overflow = slot.list.overflow();
                slot.found = slot.list.len() as u64 + slot.overflow;
                budget -= slot.list.len().min(budget);
            } else {
                let (table, touched) = (&mut set.adaptive, &mut slot.touched);
                slot.found = touch_into(search, table, (a, pa), (b, pb), touched);
            }
        }
        set.since_start += set.total();
        let overflow = set.overflow();
        if overflow > 0 && set.overflow_since_start == 0 {
            warn!(
                "bevy_ips: {overflow} contacts this tick were past IpsConfig::max_listed_contacts \
                 ({}) and were not listed (ContactSet::overflow counts them; warned once)",
                config.max_listed_contacts
            );
        }
        set.overflow_since_start += overflow;
    })
}
