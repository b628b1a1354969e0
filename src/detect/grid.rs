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
    /// [`MAX_CELLS`](crate::config::MAX_CELLS) cells and was coarsened).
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
    pub(crate) fn bytes(&self) -> usize {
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
mod tests;
