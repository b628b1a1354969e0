//! The adaptive method: exact, on grids whose cells are sized by the particles, not by the
//! configured cell.

use bevy::prelude::*;

use super::contact::ContactSink;
use super::window::{Pending, Runs, Window, scan_window};

/// One system counting-sorted into a fine grid: sorted copies of the positions and radii (so the
/// contact loop reads memory in order and the pool is left untouched) and each particle's pool
/// index.
#[derive(Debug, Default, Clone)]
pub struct FineCells {
    start: Vec<u32>,
    key: Vec<u32>,
    pos: Vec<Vec2>,
    radius: Vec<f32>,
    index: Vec<u32>,
}

impl FineCells {
    /// Bytes held (for the memory report).
    pub fn bytes(&self) -> usize {
        4 * (self.start.capacity()
            + self.key.capacity()
            + self.radius.capacity()
            + self.index.capacity())
            + 8 * self.pos.capacity()
    }

    fn build(&mut self, pos: &[Vec2], size: &[f32], g: &FineLayout) {
        let n = pos.len();
        let cells = g.cols as usize * g.rows as usize;
        self.start.clear();
        self.start.resize(cells + 1, 0);
        self.key.clear();
        self.key.extend(pos.iter().map(|p| g.cell(*p)));
        for &k in &self.key {
            self.start[k as usize + 1] += 1;
        }
        let mut acc = 0;
        for v in self.start.iter_mut() {
            acc += *v;
            *v = acc;
        }
        self.pos.clear();
        self.pos.resize(n, Vec2::ZERO);
        self.radius.clear();
        self.radius.resize(n, 0.0);
        self.index.clear();
        self.index.resize(n, 0);
        // Scatter with start[k] as the cursor, then shift it back.
        for (i, &k) in self.key.iter().enumerate() {
            let d = self.start[k as usize] as usize;
            self.pos[d] = pos[i];
            self.radius[d] = 0.5 * size[i];
            self.index[d] = i as u32;
            self.start[k as usize] += 1;
        }
        for k in (1..=cells).rev() {
            self.start[k] = self.start[k - 1];
        }
        self.start[0] = 0;
    }
}

/// The layout of a fine grid.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FineLayout {
    origin: Vec2,
    inv: f32,
    cols: u32,
    rows: u32,
}

impl FineLayout {
    /// Cells of side `d` over `bounds`, coarsened if there would be more than `max_cells`.
    fn new(bounds: Rect, d: f32, max_cells: usize) -> Self {
        let size = bounds.size();
        let mut d = d.max(1e-6);
        let min_d = (size.x * size.y / max_cells as f32).sqrt();
        d = d.max(min_d);
        let cols = ((size.x / d).ceil() as u32).clamp(1, 1 << 15);
        let rows = ((size.y / d).ceil() as u32).clamp(1, 1 << 15);
        // The cell side actually used (>= d on both axes).
        let side = (size.x / cols as f32).max(size.y / rows as f32).max(d);
        Self {
            origin: bounds.min,
            inv: 1.0 / side,
            cols: ((size.x / side).ceil() as u32).max(1),
            rows: ((size.y / side).ceil() as u32).max(1),
        }
    }

    /// Cell coordinates, clamped to the grid (clamping is monotone, so windows stay exact).
    #[inline(always)]
    fn xy(&self, p: Vec2) -> UVec2 {
        let q = (p - self.origin) * self.inv;
        let x = q.x.clamp(0.0, (self.cols - 1) as f32) as i32 as u32;
        let y = q.y.clamp(0.0, (self.rows - 1) as f32) as i32 as u32;
        UVec2::new(x, y)
    }

    #[inline(always)]
    fn cell(&self, p: Vec2) -> u32 {
        let c = self.xy(p);
        c.y * self.cols + c.x
    }
}

/// Fine grids and search buffers kept between ticks (no allocation once warm).
#[derive(Debug, Default)]
pub struct AdaptiveCells {
    a: FineCells,
    b: FineCells,
    /// Per-chunk contact buffers of the parallel searches (kept between ticks).
    pub(crate) parts: Vec<Vec<(u32, u32)>>,
}

impl AdaptiveCells {
    /// Bytes held (for the memory report).
    pub fn bytes(&self) -> usize {
        self.a.bytes() + self.b.bytes() + self.parts.iter().map(|p| 8 * p.capacity()).sum::<usize>()
    }
}

/// Every contacting pair between particles `a` and `b` (positions, sizes) within `bounds`
/// (particles outside go to the border cells), `same` for a system against itself (each
/// unordered pair once).
///
/// Both sides are counting-sorted into a grid whose cell side is the largest contact distance of
/// the pair (`max r_a + max r_b`, widened only where the grid would have more cells than half the
/// particles), so a particle's search window spans at most 3 × 3 cells and the candidates track
/// the true neighbour density however concentrated a system is and whatever cell size the game
/// configured. Particles of `a` are visited in cell order (empty cells cost nothing); each row of
/// a particle's window is one contiguous run of `b`'s sorted copy.
#[allow(clippy::too_many_arguments)]
pub fn adaptive_contacts(
    cells: &mut AdaptiveCells,
    bounds: Rect,
    a_pos: &[Vec2],
    a_size: &[f32],
    b_pos: &[Vec2],
    b_size: &[f32],
    same: bool,
    out: &mut impl ContactSink,
) {
    if let Some(g) = cells.build(bounds, a_pos, a_size, b_pos, b_size, same) {
        cells.scan(&g, same, 0..a_pos.len(), out);
    }
}

fn max_of(s: &[f32]) -> f32 {
    s.iter().fold(0.0f32, |m, &v| if v > m { v } else { m })
}

impl AdaptiveCells {
    /// Sorts both sides into a fine grid for the pair; `None` if a side is empty.
    pub(crate) fn build(
        &mut self,
        bounds: Rect,
        a_pos: &[Vec2],
        a_size: &[f32],
        b_pos: &[Vec2],
        b_size: &[f32],
        same: bool,
    ) -> Option<FineGrid> {
        if a_pos.is_empty() || b_pos.is_empty() {
            return None;
        }
        let half_b = 0.5 * max_of(b_size);
        let d = 0.5 * max_of(a_size) + half_b;
        let n = a_pos.len() + if same { 0 } else { b_pos.len() };
        // About two particles a cell at most: finer grids cost more in per-cell work than they
        // save.
        let layout = FineLayout::new(bounds, d, n / 2 + 64);
        if same {
            self.a.build(a_pos, a_size, &layout);
        } else if n >= 50_000 {
            // The two sides are independent: sort them on two threads.
            let (fa, fb) = (&mut self.a, &mut self.b);
            bevy::tasks::ComputeTaskPool::get().scope(|scope| {
                scope.spawn(async move { fa.build(a_pos, a_size, &layout) });
                scope.spawn(async move { fb.build(b_pos, b_size, &layout) });
            });
        } else {
            self.a.build(a_pos, a_size, &layout);
            self.b.build(b_pos, b_size, &layout);
        }
        Some(FineGrid { layout, half_b })
    }

    /// The contacts of the sorted particles `range` of `a` (see [`adaptive_contacts`]).
    pub(crate) fn scan(
        &self,
        g: &FineGrid,
        same: bool,
        range: core::ops::Range<usize>,
        out: &mut impl ContactSink,
    ) {
        let (fa, fb) = if same {
            (&self.a, &self.a)
        } else {
            (&self.a, &self.b)
        };
        let layout = &g.layout;
        let cols = layout.cols as usize;
        let runs = Runs {
            start: &fb.start,
            pos: &fb.pos,
            ext: &fb.radius,
            ext_scale: 1.0,
        };
        let mut pending = Pending::new();
        let first = range.start;
        for (k, (&p, &r)) in fa.pos[range.clone()]
            .iter()
            .zip(&fa.radius[range])
            .enumerate()
        {
            let i = first + k;
            // The same per-particle window as the grid method (see `grid_contacts`).
            let reach = Vec2::splat((r + g.half_b) * (1.0 + 1e-5) + 1e-7);
            let w = Window {
                lo: layout.xy(p - reach),
                hi: layout.xy(p + reach),
                own: layout.xy(p),
            };
            let index = &fb.index;
            scan_window(
                i,
                p,
                r,
                &w,
                cols,
                &runs,
                same,
                fa.index[i],
                |j| index[j],
                &mut pending,
                out,
            );
        }
        pending.flush(out);
    }
}

/// A fine grid built for one pair of systems.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FineGrid {
    layout: FineLayout,
    half_b: f32,
}
