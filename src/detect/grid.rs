//! [`ParticleGrid`]: the uniform grid, rebuilt every tick by counting sort.

use core::ops::Range;

use bevy::prelude::*;

use crate::sim::{ParticlePool, PoolScratch};

/// The cells of one particle system.
#[derive(Debug, Default)]
pub(crate) struct SystemCells {
    /// `start[c]..start[c + 1]` is the range of cell `c` (after sorting) and its length the count.
    pub start: Vec<u32>,
    /// The cell of every particle, in pool order.
    pub key: Vec<u32>,
    /// Largest particle size in the system this tick.
    pub max_size: f32,
    /// Cursor scratch for the scatter.
    cursor: Vec<u32>,
    /// Destination order scratch.
    order: Vec<u32>,
    /// Spare buffers for reordering the pool.
    scratch: PoolScratch,
}

/// The uniform grid over the world, rebuilt in `BuildGrid` by counting sort (count per cell,
/// prefix sum, scatter): O(N + cells), flat arrays, no allocation once warm.
///
/// For every system and every cell it gives the particle **count** ([`count`](Self::count)) and,
/// when the grid is **sorted** (exact detection methods), the **index range**
/// ([`range`](Self::range)): sorting reorders each [`ParticlePool`] into cell order (row-major,
/// stable), so a cell's particles are one contiguous slice of the pool, a row of cells is one
/// contiguous slice too, and next tick's sort is nearly sequential.
///
/// Edge cases, handled without missing a contact:
/// - particles **outside the bounds** go to the nearest border cell (clamping is 1-Lipschitz, so
///   two particles within `k` cells of each other stay within `k` cells);
/// - particles **larger than a cell**: each particle's contact search covers the cells its own
///   radius plus the largest radius of the other system can reach, however many that is.
#[derive(Resource, Debug, Default)]
pub struct ParticleGrid {
    origin: Vec2,
    cell_size: f32,
    inv_cell: f32,
    cols: u32,
    rows: u32,
    sorted: bool,
    pub(crate) systems: Vec<SystemCells>,
}

impl ParticleGrid {
    /// Columns.
    pub fn cols(&self) -> u32 {
        self.cols
    }

    /// Rows.
    pub fn rows(&self) -> u32 {
        self.rows
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.cols as usize * self.rows as usize
    }

    /// Side of a cell in world units.
    pub fn cell_size(&self) -> f32 {
        self.cell_size
    }

    /// Number of systems in the grid (the registry's order).
    pub fn systems(&self) -> usize {
        self.systems.len()
    }

    /// Whether the pools are in cell order, so that [`range`](Self::range) is valid.
    pub fn is_sorted(&self) -> bool {
        self.sorted
    }

    /// Bytes the grid holds per particle for `particles` particles in `systems` systems, counting
    /// every array it keeps (for the memory report).
    pub fn bytes(&self) -> usize {
        let per_system: usize = self
            .systems
            .iter()
            .map(|s| {
                4 * (s.start.capacity()
                    + s.key.capacity()
                    + s.cursor.capacity()
                    + s.order.capacity())
                    + s.scratch.bytes()
            })
            .sum();
        per_system
    }

    /// The cell coordinates of a world position (clamped to the grid; NaN goes to 0). Clamping
    /// is monotone, so a search window computed from it never misses a cell.
    #[inline]
    pub fn cell_xy(&self, p: Vec2) -> UVec2 {
        let q = (p - self.origin) * self.inv_cell;
        let x = q.x.clamp(0.0, (self.cols - 1) as f32) as i32 as u32;
        let y = q.y.clamp(0.0, (self.rows - 1) as f32) as i32 as u32;
        UVec2::new(x, y)
    }

    /// The linear cell index (row-major) of a world position (clamped to the grid).
    #[inline]
    pub fn cell_of(&self, p: Vec2) -> usize {
        let c = self.cell_xy(p);
        (c.y * self.cols + c.x) as usize
    }

    /// The linear index of cell `(x, y)`, or `None` outside the grid.
    #[inline]
    pub fn cell_at(&self, x: i32, y: i32) -> Option<usize> {
        (x >= 0 && y >= 0 && (x as u32) < self.cols && (y as u32) < self.rows)
            .then(|| (y as u32 * self.cols + x as u32) as usize)
    }

    /// The particles of `system` in `cell`.
    pub fn count(&self, system: usize, cell: usize) -> u32 {
        let s = &self.systems[system].start;
        s[cell + 1] - s[cell]
    }

    /// The index range of `system`'s particles in `cell`, valid when the grid
    /// [`is_sorted`](Self::is_sorted) (`None` otherwise).
    pub fn range(&self, system: usize, cell: usize) -> Option<Range<usize>> {
        let s = &self.systems[system].start;
        self.sorted.then(|| s[cell] as usize..s[cell + 1] as usize)
    }

    /// The cell starts of `system`: `starts()[c]..starts()[c + 1]` is cell `c`'s range when
    /// sorted, and the difference its count.
    pub fn starts(&self, system: usize) -> &[u32] {
        &self.systems[system].start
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

    /// The largest particle size of `system` this tick.
    pub fn max_size(&self, system: usize) -> f32 {
        self.systems[system].max_size
    }

    /// Rebuilds the grid over `bounds` with `cell_size` from `pools` (registry order). When
    /// `sort` is set the pools are reordered into cell order.
    pub fn rebuild(
        &mut self,
        bounds: Rect,
        cell_size: f32,
        pools: &mut [&mut ParticlePool],
        sort: bool,
    ) {
        let size = bounds.size();
        self.origin = bounds.min;
        self.cell_size = cell_size;
        self.inv_cell = 1.0 / cell_size;
        self.cols = ((size.x / cell_size).ceil() as u32).max(1);
        self.rows = ((size.y / cell_size).ceil() as u32).max(1);
        self.sorted = sort;
        let cells = self.cells();
        self.systems.resize_with(pools.len(), SystemCells::default);
        let (origin, inv, cols, rows) = (self.origin, self.inv_cell, self.cols, self.rows);
        let build = move |cells_of: &mut SystemCells, pool: &mut ParticlePool| {
            build_system(cells_of, pool, cells, origin, inv, cols, rows, sort);
        };
        let total: usize = pools.iter().map(|p| p.len()).sum();
        if total >= PARALLEL_MIN && pools.len() > 1 {
            // One task per system on Bevy's compute pool.
            bevy::tasks::ComputeTaskPool::get().scope(|scope| {
                for (cells_of, pool) in self.systems.iter_mut().zip(pools.iter_mut()) {
                    let pool: &mut ParticlePool = pool;
                    scope.spawn(async move { build(cells_of, pool) });
                }
            });
        } else {
            for (cells_of, pool) in self.systems.iter_mut().zip(pools.iter_mut()) {
                build(cells_of, pool);
            }
        }
    }
}

/// Below this many particles in all the grid is built on one thread.
const PARALLEL_MIN: usize = 50_000;

#[allow(clippy::too_many_arguments)]
fn build_system(
    s: &mut SystemCells,
    pool: &mut ParticlePool,
    cells: usize,
    origin: Vec2,
    inv: f32,
    cols: u32,
    rows: u32,
    sort: bool,
) {
    let n = pool.len();
    s.start.clear();
    s.start.resize(cells + 1, 0);
    s.key.clear();
    // One pass: the key of every particle (clamped to the grid; NaN goes to 0), how many fall in
    // each cell (in start[c + 1]), and the largest size.
    let (xmax, ymax) = ((cols - 1) as f32, (rows - 1) as f32);
    s.key.resize(n, 0);
    let mut max_size = 0.0f32;
    for ((k, p), &sz) in s.key.iter_mut().zip(pool.positions()).zip(pool.sizes()) {
        let q = (*p - origin) * inv;
        let x = q.x.clamp(0.0, xmax) as i32 as u32;
        let y = q.y.clamp(0.0, ymax) as i32 as u32;
        *k = y * cols + x;
        s.start[*k as usize + 1] += 1;
        max_size = if sz > max_size { sz } else { max_size };
    }
    s.max_size = max_size;
    // Prefix sum.
    let mut acc = 0u32;
    for v in s.start.iter_mut() {
        acc += *v;
        *v = acc;
    }
    if !sort || n == 0 {
        return;
    }
    // Scatter: order[destination] = source, stable within a cell.
    s.cursor.clear();
    s.cursor.extend_from_slice(&s.start[..cells]);
    s.order.clear();
    s.order.resize(n, 0);
    let mut identity = true;
    for (i, &k) in s.key.iter().enumerate() {
        let d = &mut s.cursor[k as usize];
        s.order[*d as usize] = i as u32;
        identity &= *d as usize == i;
        *d += 1;
    }
    if !identity {
        pool.permute(&s.order, &mut s.scratch);
        // The keys in the new order are each cell's index repeated over its range.
        for c in 0..cells {
            let (a, b) = (s.start[c] as usize, s.start[c + 1] as usize);
            s.key[a..b].fill(c as u32);
        }
    }
}
