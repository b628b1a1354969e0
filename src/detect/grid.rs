//! [`ParticleGrid`]: the uniform grid, rebuilt every tick by counting sort.

use core::ops::Range;
use std::sync::{Mutex, OnceLock, PoisonError};

use bevy::prelude::*;

use crate::math::counting::{count_cells, scatter_order};
use crate::math::{CellGeometry, keys_into};
use crate::sim::{ParticlePool, PoolScratch};

/// The cells of one particle system.
#[derive(Debug, Default)]
pub(crate) struct SystemCells {
    /// `start[c]..start[c + 1]` is the range of cell `c` (after sorting) and its length the count:
    /// counted from the keys when first asked for after a rebuild (see [`starts`](Self::starts)).
    start: OnceLock<Vec<u32>>,
    /// The buffer of the last counts, for the next (no allocation once warm).
    spare: Mutex<Vec<u32>>,
    /// The grid's cells at the last rebuild.
    cells: usize,
    /// The cell of every particle, in pool order.
    pub key: Vec<u32>,
    /// At least the largest particle size in the system this tick
    /// ([`ParticlePool::size_bound`]).
    pub max_size: f32,
    /// Spare buffers for reordering the pool.
    scratch: PoolScratch,
    /// The tick of the last re-sort under [`Order::SortIfScattered`].
    sorted_at: Option<u64>,
}

/// Whether a rebuild puts the pools in cell order.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) enum Order {
    /// Every pool, every tick (what the grid method's cell ranges need).
    Sort,
    /// No pool: only the counts.
    #[default]
    Keep,
    /// A pool whose memory order has drifted far from its cells' order ([`scattered`]), at most
    /// once every [`RESORT_EVERY`](super::RESORT_EVERY) ticks: the other methods only profit
    /// from cell order (coherent scatters and gathers), and a re-sort of a large pool costs
    /// tens of integration passes.
    SortIfScattered {
        /// This tick.
        tick: u64,
    },
}

/// Adjacent pairs [`scattered`] looks at, at most.
const SAMPLES: usize = 4096;

/// Whether more than a quarter of (a sample of) the adjacent particles in memory are more than
/// four rows of cells apart: a pool in cell order has none, and particles that drifted a few
/// cells stay close (their counters and cells' values are still in the same few kilobytes), but
/// a pool in emission order over a wide area has almost only such pairs.
fn scattered(keys: &[u32], cols: u32) -> bool {
    let n = keys.len();
    if n < 2 {
        return false;
    }
    let (step, far) = ((n / SAMPLES).max(1), 4 * cols);
    let (mut seen, mut apart) = (0usize, 0usize);
    for i in (1..n).step_by(step) {
        seen += 1;
        apart += (keys[i].abs_diff(keys[i - 1]) > far) as usize;
    }
    4 * apart > seen
}

/// The uniform grid over the world, rebuilt in `BuildGrid` by counting sort (count per cell,
/// prefix sum, scatter): O(N + cells), flat arrays, no allocation once warm.
///
/// For every system and every cell it gives the particle **count** ([`count`](Self::count)) and,
/// when the grid is **sorted** (every tick under [`Grid`](super::DetectionMethod::Grid)), the
/// **index range** ([`range`](Self::range)): sorting reorders each [`ParticlePool`] into cell
/// order (row-major, stable), so a cell's particles are one contiguous slice of the pool, a row
/// of cells is one contiguous slice too, and next tick's sort is nearly sequential.
///
/// Edge cases, handled without missing a contact:
/// - particles **outside the bounds** go to the nearest border cell (clamping is 1-Lipschitz, so
///   two particles within `k` cells of each other stay within `k` cells);
/// - particles **larger than a cell**: each particle's contact search covers the cells its own
///   radius plus the largest radius of the other system can reach, however many that is.
#[derive(Resource, Debug, Default)]
pub struct ParticleGrid {
    geometry: CellGeometry,
    /// How the last rebuild ordered the pools.
    order: Order,
    /// Whether a rebuild counts the cells at once, in the rebuild's parallel tasks, rather than
    /// on the first [`starts`](Self::starts) (for a method whose rules read every cell's counts).
    count_at_once: bool,
    pub(crate) systems: Vec<SystemCells>,
}

impl ParticleGrid {
    /// Columns.
    pub fn cols(&self) -> u32 {
        self.geometry.cols
    }

    /// Rows.
    pub fn rows(&self) -> u32 {
        self.geometry.rows
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.geometry.cells()
    }

    /// The cells' geometry.
    pub fn geometry(&self) -> CellGeometry {
        self.geometry
    }

    /// Side of a cell in world units (the configured size, unless that asked for more than
    /// [`MAX_CELLS`](crate::math::MAX_CELLS) cells and was coarsened).
    pub fn cell_size(&self) -> f32 {
        self.geometry.cell_size
    }

    /// Number of systems in the grid: system `k` is registry index `k`.
    pub fn systems(&self) -> usize {
        self.systems.len()
    }

    /// Whether the pools are in cell order, so that [`range`](Self::range) is valid.
    pub fn is_sorted(&self) -> bool {
        self.order == Order::Sort
    }

    /// Bytes the grid holds, counting every array it keeps (for the memory report).
    pub fn bytes(&self) -> usize {
        let per_system: usize = self
            .systems
            .iter()
            .map(|s| 4 * (s.starts_capacity() + s.key.capacity()) + s.scratch.bytes())
            .sum();
        per_system
    }

    /// The cell coordinates of a world position (clamped to the grid; NaN goes to 0). Clamping
    /// is monotone, so a search window computed from it never misses a cell.
    #[inline]
    pub fn cell_xy(&self, p: Vec2) -> UVec2 {
        self.geometry.xy(p)
    }

    /// The linear cell index (row-major) of a world position (clamped to the grid).
    #[inline]
    pub fn cell_of(&self, p: Vec2) -> usize {
        self.geometry.key(p) as usize
    }

    /// The linear index of cell `(x, y)`, or `None` outside the grid.
    #[inline]
    pub fn cell_at(&self, x: i32, y: i32) -> Option<usize> {
        let g = &self.geometry;
        (x >= 0 && y >= 0 && (x as u32) < g.cols && (y as u32) < g.rows)
            .then(|| (y as u32 * g.cols + x as u32) as usize)
    }

    /// The particles of `system` in `cell`.
    pub fn count(&self, system: usize, cell: usize) -> u32 {
        let s = self.starts(system);
        s[cell + 1] - s[cell]
    }

    /// The index range of `system`'s particles in `cell`, valid when the grid
    /// [`is_sorted`](Self::is_sorted) (`None` otherwise).
    pub fn range(&self, system: usize, cell: usize) -> Option<Range<usize>> {
        let s = self.starts(system);
        self.is_sorted()
            .then(|| s[cell] as usize..s[cell + 1] as usize)
    }

    /// The cell starts of `system`: `starts()[c]..starts()[c + 1]` is cell `c`'s range when
    /// sorted, and the difference its count. Counted from the tick's keys on the first call after
    /// a rebuild (an O(N + cells) pass), so a tick whose rules and game ask for no counts (the
    /// adaptive method's) does not pay for them.
    pub fn starts(&self, system: usize) -> &[u32] {
        self.systems[system].starts()
    }

    /// The cell of particle `index` of `system` this tick.
    #[inline]
    pub fn key(&self, system: usize, index: usize) -> usize {
        self.systems[system].key[index] as usize
    }

    /// The cells of every particle of `system`, in pool order.
    pub fn keys(&self, system: usize) -> &[u32] {
        &self.systems[system].key
    }

    /// At least the largest particle size of `system` this tick (exact after a re-sort): the
    /// reach of its contacts.
    pub fn max_size(&self, system: usize) -> f32 {
        self.systems[system].max_size
    }

    /// Rebuilds the grid over `bounds` with `cell_size` from `pools` (registry order; `None`
    /// for a system without a pool, which gets empty cells). When `sort` is set the pools are
    /// reordered into cell order. A pool's cell keys from the integrator are taken when they are
    /// valid for this grid, instead of computed again.
    pub fn rebuild(
        &mut self,
        bounds: Rect,
        cell_size: f32,
        pools: &mut [Option<&mut ParticlePool>],
        sort: bool,
    ) {
        let order = if sort { Order::Sort } else { Order::Keep };
        self.rebuild_with(bounds, cell_size, pools, order);
    }

    /// [`rebuild`](Self::rebuild) with a choice of [`Order`].
    pub(crate) fn rebuild_with(
        &mut self,
        bounds: Rect,
        cell_size: f32,
        pools: &mut [Option<&mut ParticlePool>],
        order: Order,
    ) {
        self.begin(bounds, cell_size, pools.len(), order);
        let (geometry, count) = (self.geometry, self.count_at_once);
        let build = move |cells_of: &mut SystemCells, pool: &mut Option<&mut ParticlePool>| {
            cells_of.build(pool.as_deref_mut(), &geometry, order, count);
        };
        let total: usize = pools.iter().flatten().map(|p| p.len()).sum();
        if crate::math::par::parallel(total) && pools.len() > 1 {
            // One task per system on Bevy's compute pool.
            let exec = crate::math::Execution::current();
            crate::math::par::compute_pool().scope(|scope| {
                for (cells_of, pool) in self.systems.iter_mut().zip(pools.iter_mut()) {
                    scope.spawn(async move { exec.scope(|| build(cells_of, pool)) });
                }
            });
        } else {
            for (cells_of, pool) in self.systems.iter_mut().zip(pools.iter_mut()) {
                build(cells_of, pool);
            }
        }
    }
}

impl ParticleGrid {
    /// Makes the next rebuilds count the cells at once (`true`) or on first use (`false`, the
    /// default).
    pub(crate) fn count_at_once(&mut self, on: bool) {
        self.count_at_once = on;
    }

    /// Starts a rebuild over `bounds` with `cell_size` for `systems` systems.
    pub(crate) fn begin(&mut self, bounds: Rect, cell_size: f32, systems: usize, order: Order) {
        self.geometry = CellGeometry::new(bounds, cell_size);
        self.order = order;
        self.systems.resize_with(systems, SystemCells::default);
    }

    /// Builds system `index` from `pool` (`None`: empty cells), after [`begin`](Self::begin).
    pub(crate) fn build_one(&mut self, index: usize, pool: Option<&mut ParticlePool>) {
        let (geometry, order, count) = (self.geometry, self.order, self.count_at_once);
        self.systems[index].build(pool, &geometry, order, count);
    }
}

impl SystemCells {
    /// Builds the cells of one system (`None`: a system without a pool, empty cells), counting
    /// them at once with `count`.
    fn build(
        &mut self,
        pool: Option<&mut ParticlePool>,
        g: &CellGeometry,
        order: Order,
        count: bool,
    ) {
        if let Some(last) = self.start.take() {
            *self.spare.get_mut().unwrap_or_else(PoisonError::into_inner) = last;
        }
        self.cells = g.cells();
        match pool {
            Some(pool) => build_system(self, pool, g, order),
            None => {
                self.key.clear();
                self.max_size = 0.0;
            }
        }
        if count {
            self.starts();
        }
    }

    /// The cell starts, counted from the keys on the first call after a rebuild.
    fn starts(&self) -> &[u32] {
        self.start.get_or_init(|| {
            let mut start =
                core::mem::take(&mut *self.spare.lock().unwrap_or_else(PoisonError::into_inner));
            count_cells(&self.key, self.cells, &mut start);
            start
        })
    }

    /// The keys, and the cell starts to change in place (counted first if they were not yet).
    fn keys_and_starts_mut(&mut self) -> (&[u32], &mut [u32]) {
        self.starts();
        (&self.key, self.start.get_mut().expect("counted just above"))
    }

    /// The capacity of the starts' buffers.
    fn starts_capacity(&self) -> usize {
        let spare = self.spare.lock().unwrap_or_else(PoisonError::into_inner);
        self.start.get().map_or(0, Vec::capacity) + spare.capacity()
    }
}

fn build_system(s: &mut SystemCells, pool: &mut ParticlePool, g: &CellGeometry, order: Order) {
    let n = pool.len();
    // The key of every particle: the integrator's if they are valid for this grid (the two
    // buffers swap), otherwise computed here, branch-free.
    // Either way the pool's key buffer is then free until the next tick's integration: it is the
    // scatter's order array, so that sorting needs no buffer of its own.
    if pool.cell_keys.geometry == Some(*g) && pool.cell_keys.keys.len() == n {
        core::mem::swap(&mut s.key, &mut pool.cell_keys.keys);
        pool.cell_keys.geometry = None;
    } else {
        s.key.clear();
        s.key.resize(n, 0);
        keys_into(g, pool.positions(), &mut s.key);
    }
    let key = &s.key[..];
    let sort = match order {
        Order::Sort => true,
        Order::Keep => false,
        Order::SortIfScattered { tick } => {
            let due = s
                .sorted_at
                .is_none_or(|at| tick.saturating_sub(at) >= super::RESORT_EVERY);
            let now = due && scattered(key, g.cols);
            if now {
                s.sorted_at = Some(tick);
            }
            now
        }
    };
    if sort && n > 0 {
        // `order[destination] = source`, into the pool's key buffer.
        let mut order = core::mem::take(&mut pool.cell_keys.keys);
        let (key, start) = s.keys_and_starts_mut();
        if !scatter_order(key, start, &mut order) {
            pool.permute(&order, &mut s.scratch);
            let key = &s.key[..];
            // The keys in the new order, gathered in place over the order (each entry is read
            // before it is overwritten); the old keys' buffer goes back to the pool.
            for o in order.iter_mut() {
                *o = key[*o as usize];
            }
            core::mem::swap(&mut order, &mut s.key);
        }
        pool.cell_keys.keys = order;
    }
    s.max_size = pool.size_bound();
}

#[cfg(test)]
mod tests {
    use bevy::prelude::*;
    use rand::{RngExt, SeedableRng};

    use super::ParticleGrid;
    use crate::detect::exact::grid_contacts;
    use crate::detect::naive::naive_contacts;
    use crate::sim::{Particle, ParticlePool};

    const BOUNDS: Rect = Rect {
        min: Vec2::new(-1.0, -0.5),
        max: Vec2::new(1.0, 0.5),
    };

    /// `n` particles uniformly over `BOUNDS` and a little beyond it (clamped into edge cells),
    /// sizes up to `max_size`.
    fn pool(n: usize, max_size: f32, seed: u64) -> ParticlePool {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut pool = ParticlePool::new(n);
        for _ in 0..n {
            let position = Vec2::new(rng.random_range(-1.1..1.1), rng.random_range(-0.6..0.6));
            pool.spawn(Particle {
                position,
                velocity: Vec2::ZERO,
                size: rng.random_range(0.0..max_size),
                life: 1.0,
                lifetime: 1.0,
                color: [255; 4],
            });
        }
        pool
    }

    #[test]
    fn counts_and_sorted_ranges_match_the_keys() {
        let (mut a, mut b) = (pool(3000, 0.02, 1), pool(500, 0.05, 2));
        let mut grid = ParticleGrid::default();
        grid.rebuild(BOUNDS, 0.05, &mut [Some(&mut a), Some(&mut b)], true);
        assert!(grid.is_sorted());
        for (s, p) in [&a, &b].into_iter().enumerate() {
            let mut counts = vec![0u32; grid.cells()];
            for (i, pos) in p.positions().iter().enumerate() {
                let key = grid.cell_of(*pos);
                assert_eq!(grid.key(s, i), key, "the stored key is the position's");
                counts[key] += 1;
            }
            for (c, &n) in counts.iter().enumerate() {
                assert_eq!(grid.count(s, c), n);
                let range = grid.range(s, c).unwrap();
                assert_eq!(range.len(), n as usize);
                assert!(
                    range.clone().all(|i| grid.key(s, i) == c),
                    "cell {c} is contiguous"
                );
            }
        }
    }

    #[test]
    fn only_a_scattered_pool_counts_as_scattered() {
        let cols = 100;
        let sorted: Vec<u32> = (0..10_000u32).map(|i| i / 3).collect();
        assert!(!super::scattered(&sorted, cols), "cell order");
        // Every particle a row or three off its place: still close.
        let drifted: Vec<u32> = sorted
            .iter()
            .enumerate()
            .map(|(i, &k)| k + (i as u32 % 4) * cols)
            .collect();
        assert!(!super::scattered(&drifted, cols), "drifted a few rows");
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(8);
        let random: Vec<u32> = (0..10_000).map(|_| rng.random_range(0..10_000)).collect();
        assert!(
            super::scattered(&random, cols),
            "emission order over the world"
        );
        assert!(!super::scattered(&[5], cols) && !super::scattered(&[], cols));
    }

    #[test]
    fn a_scattered_pool_is_sorted_at_most_every_resort_interval() {
        use super::Order;
        let mut a = pool(5000, 0.02, 11);
        let mut grid = ParticleGrid::default();
        let keys_sorted = |grid: &ParticleGrid| grid.keys(0).is_sorted();
        grid.rebuild_with(
            BOUNDS,
            0.05,
            &mut [Some(&mut a)],
            Order::SortIfScattered { tick: 3 },
        );
        assert!(keys_sorted(&grid), "emission order is scattered: sorted");
        assert!(
            !grid.is_sorted(),
            "the cell ranges are only promised under Order::Sort"
        );
        // Another scattered pool: too soon after the last re-sort, then due again.
        for (tick, sorted) in [(4, false), (3 + crate::detect::RESORT_EVERY, true)] {
            let mut b = pool(5000, 0.02, 12);
            grid.rebuild_with(
                BOUNDS,
                0.05,
                &mut [Some(&mut b)],
                Order::SortIfScattered { tick },
            );
            assert_eq!(keys_sorted(&grid), sorted, "tick {tick}");
        }
    }

    #[test]
    fn an_unsorted_build_counts_without_moving_particles() {
        let mut a = pool(2000, 0.02, 3);
        let before = a.positions().to_vec();
        let mut grid = ParticleGrid::default();
        grid.rebuild(BOUNDS, 0.05, &mut [Some(&mut a)], false);
        assert_eq!(a.positions(), &before[..]);
        assert!(grid.range(0, 0).is_none());
        let total: u32 = (0..grid.cells()).map(|c| grid.count(0, c)).sum();
        assert_eq!(total as usize, a.len());
    }

    #[test]
    fn counts_follow_each_rebuild_whether_counted_at_once_or_on_first_use() {
        for at_once in [false, true] {
            let mut grid = ParticleGrid::default();
            grid.count_at_once(at_once);
            // Read after the first rebuild, then a different pool and a different cell size.
            for (seed, cell, n) in [(21, 0.05, 2000), (22, 0.05, 700), (23, 0.1, 900)] {
                let mut a = pool(n, 0.02, seed);
                grid.rebuild(BOUNDS, cell, &mut [Some(&mut a), None], false);
                let mut counts = vec![0u32; grid.cells()];
                a.positions()
                    .iter()
                    .for_each(|p| counts[grid.cell_of(*p)] += 1);
                let counted: Vec<u32> = (0..grid.cells()).map(|c| grid.count(0, c)).collect();
                assert_eq!(counted, counts, "seed {seed}, at once {at_once}");
                assert_eq!(grid.starts(1).len(), grid.cells() + 1);
                assert!(
                    grid.starts(1).iter().all(|&s| s == 0),
                    "no pool: empty cells"
                );
            }
        }
    }

    #[test]
    fn grid_contacts_are_the_naive_pairs() {
        for (cell, seed) in [(0.01, 4), (0.05, 5), (0.3, 6)] {
            let (mut a, mut b) = (pool(1500, 0.03, seed), pool(1500, 0.06, seed + 10));
            let mut grid = ParticleGrid::default();
            grid.rebuild(BOUNDS, cell, &mut [Some(&mut a), Some(&mut b)], true);
            let mut found: Vec<(u32, u32)> = Vec::new();
            grid_contacts(&grid, 0, &a, 1, &b, &mut found);
            let mut naive: Vec<(u32, u32)> = Vec::new();
            naive_contacts(
                a.positions(),
                a.sizes(),
                b.positions(),
                b.sizes(),
                false,
                &mut naive,
            );
            found.sort_unstable();
            naive.sort_unstable();
            assert!(!naive.is_empty());
            assert_eq!(found, naive, "cell {cell}");
        }
    }
}
