//! The adaptive method: exact, on grids whose cells are sized by the particles, not by the
//! configured cell.

use bevy::prelude::*;

use super::lanes::{LaneRuns, Lanes, pad, scan_lanes, touch_lanes};
use super::list::Piece;
use super::window::Side;
use crate::math::counting::sort_by_cell;
use crate::math::par::{for_chunks_mut, for_chunks_zip};
use crate::math::{CellGeometry, keys_into};
use crate::sim::ParticlePool;

/// One system counting-sorted into a fine grid: sorted copies of the coordinates and radii as
/// separate arrays (so the contact loop reads memory in order, a block of candidates in one
/// vector load, and the pool is left untouched), each particle's pool index, and the positions
/// as pairs too where the copy is also the searching side (a system against itself).
#[derive(Debug, Default, Clone)]
pub struct FineCells {
    keys: Vec<u32>,
    start: Vec<u32>,
    x: Vec<f32>,
    y: Vec<f32>,
    radius: Vec<f32>,
    index: Vec<u32>,
    pos: Vec<Vec2>,
    /// The grid the copies were sorted on; `None` until the first build.
    layout: Option<CellGeometry>,
    /// How far any particle may have moved, on either axis, from the cell it was sorted into.
    drift: f32,
    /// The largest move of a particle at the last refresh (to foresee the next one), cut to
    /// the limit and halved at each sort it foresaw.
    step: f32,
}

impl FineCells {
    /// The sorted copy as the scan reads it: radii, reported as pool indices.
    fn runs(&self) -> LaneRuns<'_> {
        LaneRuns {
            start: &self.start,
            lanes: Lanes {
                x: &self.x,
                y: &self.y,
                r: &self.radius,
                index: &self.index,
            },
        }
    }

    /// The sorted copy as the searching side (built with `with_pos`).
    fn side(&self) -> Side<'_> {
        let n = self.pos.len();
        Side {
            pos: &self.pos,
            ext: &self.radius[..n],
            ext_scale: 1.0,
            index: &self.index[..n],
        }
    }

    /// Bytes held (for the memory report).
    pub(crate) fn bytes(&self) -> usize {
        4 * (self.keys.capacity()
            + self.start.capacity()
            + self.x.capacity()
            + self.y.capacity()
            + self.radius.capacity()
            + self.index.capacity())
            + 8 * self.pos.capacity()
    }

    /// Sorts copies of `pos` and the radii `size / 2` into the cells of `g` (stable), with each
    /// copy's pool index, padded for [`Lanes`]; the positions as pairs too `with_pos`. Every step
    /// runs in parts on the compute pool when there are many particles.
    fn build(&mut self, pos: &[Vec2], size: &[f32], g: &CellGeometry, with_pos: bool) {
        let n = pos.len();
        (self.layout, self.drift) = (Some(*g), 0.0);
        self.keys.resize(n, 0);
        for_chunks_mut(&mut self.keys, |first, out| {
            keys_into(g, &pos[first..first + out.len()], out)
        });
        sort_by_cell(&self.keys, g.cells(), &mut self.start, &mut self.index);
        // The copies in one pass, in chunks on the compute pool; the padding after them.
        for v in [&mut self.x, &mut self.y, &mut self.radius] {
            v.resize(n, 0.0);
        }
        self.gather(pos, size);
        self.pos.clear();
        if with_pos {
            self.pos.extend(self.index.iter().map(|&i| pos[i as usize]));
        }
        pad(&mut self.x, &mut self.y, &mut self.radius, &mut self.index);
    }

    /// Copies the particles `pos` and radii `size / 2` into the sorted order, in chunks on the
    /// compute pool; returns the largest move of a copy on either axis since the last copy
    /// (infinite where a move is not a number: the copy then cannot be trusted).
    fn gather(&mut self, pos: &[Vec2], size: &[f32]) -> f32 {
        let (n, index) = (pos.len(), &self.index);
        let copies = (&mut self.x[..n], &mut self.y[..n], &mut self.radius[..n]);
        for_chunks_zip(copies, |first, x, y, r| {
            let step = copy_moved(&index[first..first + x.len()], pos, size, x, y, r);
            // Bits at or past infinity's are infinity or not a number.
            match step < f32::INFINITY.to_bits() {
                true => f32::from_bits(step),
                false => f32::INFINITY,
            }
        })
    }

    /// Brings a copy sorted on `g` up to date with the particles' new positions, keeping its
    /// order and cells, when it holds as many particles and none can have drifted more than
    /// `limit` from its cell: returns that drift. `None` when the copy must be sorted again
    /// (nothing kept, another grid or count, or too far).
    ///
    /// Why this is exact: a particle sorted into cell `c` from `q₀` and now at `q` lies within
    /// `drift` of `q₀` on each axis (the sum of its moves, each at most the largest). If `q` is
    /// within a search window's reach of the searching particle, `q₀` is within that reach plus
    /// `drift`, so the window widened by `drift` holds `c` (cells are monotone in position);
    /// the tests read the new positions.
    fn refresh(&mut self, pos: &[Vec2], size: &[f32], g: &CellGeometry, limit: f32) -> Option<f32> {
        let kept = self.layout == Some(*g) && self.keys.len() == pos.len() && self.pos.is_empty();
        if !kept {
            return None;
        }
        // A copy expected to go past the limit with this move (a little longer than the last)
        // is sorted at once, rather than copied first and then sorted. The expected move, at
        // most the limit, halves each time, so that the copy is tried again two ticks after a
        // jump (or a move that was not a number) and every few ticks where particles are fast.
        if self.drift + 1.05 * self.step > limit {
            self.step = 0.5 * self.step.min(limit);
            return None;
        }
        let step = self.gather(pos, size);
        // The sum rounded up: each move is rounded in its subtraction at most half an ulp.
        self.drift = (self.drift + step) * (1.0 + 1e-6);
        // No move at all is a second search in the same tick (another system against this
        // one), which says nothing of the next tick's move.
        if step > 0.0 {
            self.step = step;
        }
        (self.drift <= limit).then_some(self.drift)
    }
}

crate::math::simd::dispatch! {
    /// Copies `pos[index[k]]` into `x[k]`, `y[k]` and half of `size[index[k]]` into `r[k]`;
    /// returns the largest move of a copy on either axis, as the bits of the float. A move is
    /// not negative, and the bits of floats that are not negative are in their order, so the
    /// largest is an integer maximum (which vectorises, where a float maximum that must not skip
    /// NaN does not), and a move that is infinite or not a number gives bits at or past
    /// infinity's.
    fn copy_moved(
        index: &[u32],
        pos: &[Vec2],
        size: &[f32],
        x: &mut [f32],
        y: &mut [f32],
        r: &mut [f32],
    ) -> u32 {
        // One length, so that one check covers both reads of a particle.
        let n = pos.len().min(size.len());
        let (pos, size) = (&pos[..n], &size[..n]);
        let mut step = 0u32;
        for (((x, y), r), &i) in x.iter_mut().zip(y).zip(r).zip(index) {
            let (p, s) = (pos[i as usize], size[i as usize]);
            let moved = (p.x - *x).abs().to_bits().max((p.y - *y).abs().to_bits());
            step = step.max(moved);
            (*x, *y, *r) = (p.x, p.y, 0.5 * s);
        }
        step
    }
}

/// A fine grid's cell width, in contact distances: a window row's run (its `2d`, rounded out to
/// whole cells) takes in at most half a contact distance beyond the window.
const CELL_WIDTH: f32 = 0.25;

/// A fine grid's row height, in contact distances: a window (`2d` tall, more by twice the drift
/// of a kept grid) spans two rows, three only when it is taller than a row and straddles one, and
/// at the dense soup's density (1.4 particles a `d²`) a row's run holds about seven particles,
/// which the marking scan tests as two whole blocks of [`LANES`](super::window::LANES). A little
/// taller than `2d`, so that windows widened by a drift of up to `d / 8` still span two rows: at
/// the dense 2 × 100k soup (one thread) 2.25 measured 11–17% faster than 2 (three rows where
/// the drift widened the windows, a branch the predictor could not learn), 2.5 and 2.75 about
/// the same as 2.25, 3 a little slower. Rows sized by the mean density instead (shorter where
/// denser) measured the same on uniform soups and 25% slower on fire and rain, whose
/// concentrated fire the mean density says nothing of.
const ROW_HEIGHT: f32 = 2.25;

/// The cells of a fine grid for contacts within `d`, against `n` particles over `bounds`: rows
/// of narrow cells ([`CELL_WIDTH`], [`ROW_HEIGHT`]), against square cells of side `d` fewer rows
/// a window and fewer blocks of tests. Where the particles are sparse, that is many empty cells,
/// whose counts cost more than the tighter windows save: the cells are then widened to at most
/// `2ρd²` (within ½ and 2) a particle, `ρ` the mean density. Measured on the 2 × 100k soup,
/// against the best fixed cap, from `ρd²` = 0.014 to 1.4: within 5%.
fn fine_layout(bounds: Rect, d: f32, n: usize) -> CellGeometry {
    let size = bounds.size();
    let d = d.max(1e-6);
    let density = n.max(1) as f32 / (size.x * size.y);
    let mut cell = Vec2::new(CELL_WIDTH, ROW_HEIGHT) * d;
    let cells = size.x * size.y / (cell.x * cell.y);
    let max_cells = n as f32 * (2.0 * density * d * d).clamp(0.5, 2.0) + 64.0;
    if cells > max_cells {
        cell *= (cells / max_cells).sqrt();
    }
    let cols = ((size.x / cell.x).ceil() as u32).clamp(1, 1 << 15);
    let rows = ((size.y / cell.y).ceil() as u32).clamp(1, 1 << 15);
    let cell = size / Vec2::new(cols as f32, rows as f32);
    CellGeometry::try_rect(bounds, cell).unwrap_or_else(|| CellGeometry::new(bounds, d))
}

/// How far, in contact distances, a searched system's particles may drift from the cells they
/// were sorted into before its fine grid is sorted again. Until then each tick only copies the
/// new positions into the kept order (one pass instead of keys, a counting sort and the copy),
/// and the search windows are widened by the drift. At the dense soup's speeds two ticks in
/// three go without a sort.
const DRIFT_LIMIT: f32 = 0.25;

/// The fine grids of the adaptive method, kept between ticks (no allocation once warm): one for
/// a system against itself, sorted every tick, and one for each system searched by another,
/// kept sorted while its particles stay near their cells.
#[derive(Debug, Default)]
pub struct AdaptiveCells {
    same: FineCells,
    searched: Vec<FineCells>,
}

impl AdaptiveCells {
    /// Bytes held (for the memory report).
    pub(crate) fn bytes(&self) -> usize {
        self.same.bytes() + self.searched.iter().map(FineCells::bytes).sum::<usize>()
    }
}

impl AdaptiveCells {
    /// Sorts the searched side into a fine grid for the pair, or brings the grid kept for it
    /// up to date ([`DRIFT_LIMIT`]); `None` if a side is empty. Each side is its positions,
    /// sizes and a bound of its sizes (a pool's [`size_bound`](crate::sim::ParticlePool::size_bound)
    /// will do: a looser bound only widens the cells); `b` comes with the index of its grid,
    /// one per system it may be. Particles outside `bounds` go to the border cells.
    ///
    /// The searched side is counting-sorted into a grid of its own ([`fine_layout`]): rows about
    /// two contact distances (`max r_a + max r_b`) tall of cells a quarter of one wide, coarser
    /// only where the particles are sparse, so a particle's search window spans two or three
    /// rows and the candidates track the true neighbour density however concentrated a system
    /// is and whatever cell size the game configured. Each row of a particle's window is one
    /// contiguous run of `b`'s sorted copy.
    pub(crate) fn build(
        &mut self,
        bounds: Rect,
        (a_pos, a_size, a_max): (&[Vec2], &[f32], f32),
        (slot, (b_pos, b_size, b_max)): (usize, (&[Vec2], &[f32], f32)),
        same: bool,
    ) -> Option<FineGrid> {
        if a_pos.is_empty() || b_pos.is_empty() {
            return None;
        }
        let half_b = 0.5 * b_max;
        let d = 0.5 * a_max + half_b;
        let searched = if same { a_pos.len() } else { b_pos.len() };
        let layout = fine_layout(bounds, d, searched);
        // Only the searched side is sorted: `a` is read from its pool, whose order is already
        // close to spatial (the pools are put in coarse-cell order every few ticks), which saves
        // a sorted copy of 16 bytes a particle. A system against itself needs its sorted copy
        // (each pair is found once by looking forward in cell order), sorted every tick: that
        // walk reads each particle's own cell, which a kept order would no longer match.
        if same {
            self.same.build(a_pos, a_size, &layout, true);
            return Some(FineGrid {
                layout,
                half_b,
                slot: None,
            });
        }
        if self.searched.len() <= slot {
            self.searched.resize_with(slot + 1, FineCells::default);
        }
        let fine = &mut self.searched[slot];
        let drift = match fine.refresh(b_pos, b_size, &layout, DRIFT_LIMIT * d) {
            Some(drift) => drift,
            None => {
                fine.build(b_pos, b_size, &layout, false);
                0.0
            }
        };
        Some(FineGrid {
            layout,
            half_b: half_b + drift,
            slot: Some(slot),
        })
    }

    /// [`build`](Self::build) for two pools, with the pools' bounds of their sizes (no scan of
    /// the sizes every tick).
    pub(crate) fn build_pools(
        &mut self,
        bounds: Rect,
        pa: &ParticlePool,
        (slot, pb): (usize, &ParticlePool),
        same: bool,
    ) -> Option<FineGrid> {
        let a = (pa.positions(), pa.sizes(), pa.size_bound());
        let b = (pb.positions(), pb.sizes(), pb.size_bound());
        self.build(bounds, a, (slot, b), same)
    }

    /// The contacts of the particles `range` of `a` on the grid `g` of [`build`](Self::build),
    /// each pair once (for a system against itself, each unordered pair once): of its sorted
    /// copy for a system against itself, of its pool (`a_pos`, `a_size`) otherwise.
    pub(crate) fn scan(
        &self,
        g: &FineGrid,
        a_pos: &[Vec2],
        a_size: &[f32],
        range: core::ops::Range<usize>,
        out: &mut Piece,
    ) {
        // A grid without a kept slot is the one sorted for a system against itself.
        let Some(slot) = g.slot else {
            scan_fine::<true>(g, &self.same, &self.same, range, out);
            return;
        };
        let a = Side::of_pool(a_pos, a_size);
        let b = self.searched[slot].runs();
        scan_lanes::<false, false>(&g.layout, a, &b, g.half_b, range, out);
    }
}

impl AdaptiveCells {
    /// Which of the particles `range` of `a` (another system than the one in the fine grid) touch
    /// any of it: bit `i - range.start` of `words` (zeroed, covering the range); returns the
    /// number of contacts.
    pub(crate) fn touch(
        &self,
        g: &FineGrid,
        a_pos: &[Vec2],
        a_size: &[f32],
        range: core::ops::Range<usize>,
        words: &mut [u64],
    ) -> u64 {
        let a = Side::of_pool(a_pos, a_size);
        let slot = g.slot.expect("touch is for a pair of systems");
        let b = self.searched[slot].runs();
        touch_lanes(&g.layout, a, &b, g.half_b, range, words)
    }
}

/// The contacts of the sorted particles `range` of `fa` against `fb`.
fn scan_fine<const SAME: bool>(
    g: &FineGrid,
    fa: &FineCells,
    fb: &FineCells,
    range: core::ops::Range<usize>,
    out: &mut Piece,
) {
    scan_lanes::<SAME, true>(&g.layout, fa.side(), &fb.runs(), g.half_b, range, out);
}

/// A fine grid built for one pair of systems.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FineGrid {
    layout: CellGeometry,
    /// A bound of the searched side's radii, plus how far its particles may have drifted from
    /// their cells: what the search windows reach beyond the searching particle's radius.
    half_b: f32,
    /// The kept grid searched (`None`: the one sorted for a system against itself).
    slot: Option<usize>,
}

#[cfg(test)]
mod tests;
