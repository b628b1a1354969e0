//! The search window shared by the grid-based exact methods.

use bevy::prelude::*;

use super::list::Piece;
use super::touching::touching;
use crate::math::CellGeometry;

/// Particles as the scan reads them: positions, extents (times `ext_scale` = radii) and the
/// index each entry is reported as (read only when the scan maps the side; else empty).
#[derive(Clone, Copy)]
pub(crate) struct Side<'a> {
    /// Positions.
    pub pos: &'a [Vec2],
    /// Sizes or radii (multiplied by `ext_scale` to give radii).
    pub ext: &'a [f32],
    /// 0.5 for sizes, 1 for radii.
    pub ext_scale: f32,
    /// The reported index of each entry.
    pub index: &'a [u32],
}

impl<'a> Side<'a> {
    /// A pool's particles (positions and sizes), each reported as its position in the pool.
    pub fn of_pool(pos: &'a [Vec2], sizes: &'a [f32]) -> Self {
        Side {
            pos,
            ext: sizes,
            ext_scale: 0.5,
            index: &[],
        }
    }
}

/// A cell-sorted side: `start[c]..start[c + 1]` is cell `c`'s run in `side`.
pub(crate) struct Runs<'a> {
    /// Cell starts (`cells + 1` entries).
    pub start: &'a [u32],
    /// The particles in cell order.
    pub side: Side<'a>,
}

/// Where particle `i` (at `p`, radius `r`) searches: cells `lo..=hi`, its own cell `own` (set
/// only for a system against itself, the one scan that reads it).
#[derive(Clone, Copy, Default)]
pub(crate) struct Window {
    pub lo: UVec2,
    pub hi: UVec2,
    pub own: UVec2,
}

/// Particles whose windows are computed together.
pub(crate) const WINDOW_BLOCK: usize = 128;

/// How far a window reaches from a particle of radius `r` against radii up to `half_b`: a hair
/// more than `r + half_b`, against rounding in the squares of the contact test (every window
/// uses this one margin).
#[inline(always)]
fn reach(r: f32, half_b: f32) -> f32 {
    (r + half_b) * (1.0 + 1e-5) + 1e-7
}

crate::math::simd::dispatch! {
    /// The search windows of particles at `pos` with radii `ext_scale * ext`, against a side
    /// whose largest radius is `half_b`, on the cells `g`: `[p − R, p + R]` with `R` a hair
    /// wider than `r + half_b` (against rounding in the squares), and each particle's own cell
    /// if `OWN` (only a system against itself needs it). Branch-free, in AVX2 where the CPU
    /// has it.
    pub(crate) fn windows<const OWN: bool>(
        g: &CellGeometry,
        pos: &[Vec2],
        ext: &[f32],
        ext_scale: f32,
        half_b: f32,
        out: &mut [Window],
    ) {
        for ((w, &p), &e) in out.iter_mut().zip(pos).zip(ext) {
            let reach = Vec2::splat(reach(ext_scale * e, half_b));
            w.lo = g.xy(p - reach);
            w.hi = g.xy(p + reach);
            if OWN {
                w.own = g.xy(p);
            }
        }
    }
}

crate::math::simd::dispatch! {
    /// The windows of [`windows`] (without the own cell) as the scan of another system walks
    /// them: each window's first cell (row-major on `g`), its width in cells and its number of
    /// rows, in three arrays (plain vector stores, no interleaving; the scan reads the cells it
    /// walks without computing them). Every window lies within `g`.
    pub(crate) fn row_windows(
        g: &CellGeometry,
        pos: &[Vec2],
        ext: &[f32],
        ext_scale: f32,
        half_b: f32,
        out: &mut RowWindows,
    ) {
        let cols = g.cols;
        let cells = out.first.iter_mut().zip(&mut out.width).zip(&mut out.rows);
        for (((first, width), rows), (&p, &e)) in cells.zip(pos.iter().zip(ext)) {
            let reach = Vec2::splat(reach(ext_scale * e, half_b));
            // `max`: a window at least a cell wide and tall even where the reach is negative
            // (the scan's reads of the cell starts rely on it).
            let (lo, hi) = (g.xy(p - reach), g.xy(p + reach));
            let hi = hi.max(lo);
            *first = lo.y * cols + lo.x;
            *width = hi.x - lo.x + 1;
            *rows = hi.y - lo.y + 1;
        }
    }
}

/// A block of [`row_windows`]: entry `k` is the window of the block's `k`-th particle.
pub(crate) struct RowWindows {
    /// The window's lower-left cell.
    pub first: [u32; WINDOW_BLOCK],
    /// Its width in cells (at least 1).
    pub width: [u32; WINDOW_BLOCK],
    /// Its rows (at least 1).
    pub rows: [u32; WINDOW_BLOCK],
}

/// Calls `visit(i, first, width, rows, p, r)` for each particle `i` of `a` in `range` (at `p`,
/// radius `r`) with its search window against another system whose radii `half_b` bounds, as
/// [`row_windows`] gives it. The windows are computed [`WINDOW_BLOCK`] particles at a time.
#[inline(always)]
pub(crate) fn each_row_window(
    geometry: &CellGeometry,
    a: Side,
    half_b: f32,
    range: core::ops::Range<usize>,
    mut visit: impl FnMut(usize, usize, usize, usize, Vec2, f32),
) {
    let mut win = RowWindows {
        first: [0; WINDOW_BLOCK],
        width: [0; WINDOW_BLOCK],
        rows: [0; WINDOW_BLOCK],
    };
    for first in range.clone().step_by(WINDOW_BLOCK) {
        let end = (first + WINDOW_BLOCK).min(range.end);
        let (pos, ext) = (&a.pos[first..end], &a.ext[first..end]);
        row_windows(geometry, pos, ext, a.ext_scale, half_b, &mut win);
        let cells = win.first.iter().zip(&win.width).zip(&win.rows);
        for (k, (((&c, &w), &h), (&p, &e))) in cells.zip(pos.iter().zip(ext)).enumerate() {
            visit(
                first + k,
                c as usize,
                w as usize,
                h as usize,
                p,
                a.ext_scale * e,
            );
        }
    }
}

crate::math::simd::dispatch! {
    /// The contacts of the particles `range` of side `a` against the cell runs `b` on
    /// `geometry`, where `half_b` bounds `b`'s radii, each reported by its positions in its side.
    /// The scan of the grid method, over the pools themselves (adaptive's structure-of-arrays
    /// copies have their own kernels, [`scan_lanes`](super::lanes::scan_lanes)), in AVX2 where
    /// the CPU has it: the tests are the same operations either way, so the contacts are too.
    pub(crate) fn scan_range<const SAME: bool>(
        geometry: &CellGeometry,
        a: Side,
        b: &Runs,
        half_b: f32,
        range: core::ops::Range<usize>,
        out: &mut Piece,
    ) {
        let mut out = out.append();
        visit_rows::<SAME, false>(geometry, a, b.start, half_b, range, |p, r, id_a, from, to| {
            run_masks(p, r, b, from, to, |base, mask| {
                out.put_masked(mask, id_a, |k| (base + k) as u32)
            })
        });
    }
}

crate::math::simd::dispatch! {
    /// Which of the particles `range` of side `a` touch any of the runs `b` (another system):
    /// bit `i - range.start` of `words` (zeroed, covering the range); returns the number of
    /// contacts, as [`scan_range`] would list them.
    pub(crate) fn touch_range(
        geometry: &CellGeometry,
        a: Side,
        b: &Runs,
        half_b: f32,
        range: core::ops::Range<usize>,
        words: &mut [u64],
    ) -> u64 {
        let (first, mut count) = (range.start, 0u64);
        visit_rows::<false, false>(geometry, a, b.start, half_b, range, |p, r, id_a, from, to| {
            let mut any = 0u32;
            run_masks(p, r, b, from, to, |_, mask| {
                count += mask.count_ones() as u64;
                any |= mask;
            });
            let i = id_a as usize - first;
            words[i / 64] |= ((any != 0) as u64) << (i % 64);
        });
        count
    }
}

/// Calls `row(p, r, id_a, from, to)` for every row of the search window of each particle of
/// `a` in `range` (at `p`, radius `r`, reported as `id_a`): `from..to` is the row's run of the
/// side whose cell runs start at `start`, whose radii `half_b` bounds.
#[inline(always)]
pub(crate) fn visit_rows<const SAME: bool, const MAP_A: bool>(
    geometry: &CellGeometry,
    a: Side,
    start: &[u32],
    half_b: f32,
    range: core::ops::Range<usize>,
    mut row: impl FnMut(Vec2, f32, u32, usize, usize),
) {
    let cols = geometry.cols as usize;
    each_window::<SAME>(geometry, a, half_b, range, |i, w, p, r| {
        let id_a = if MAP_A { a.index[i] } else { i as u32 };
        scan_window::<SAME>(i, w, cols, start, |from, to| row(p, r, id_a, from, to));
    });
}

/// Calls `visit(i, w, p, r)` for each particle `i` of `a` in `range` (at `p`, radius `r`) with
/// its search window `w` against a side whose radii `half_b` bounds, its own cell in `w` only
/// if `OWN`. The windows are computed [`WINDOW_BLOCK`] particles at a time.
#[inline(always)]
pub(crate) fn each_window<const OWN: bool>(
    geometry: &CellGeometry,
    a: Side,
    half_b: f32,
    range: core::ops::Range<usize>,
    mut visit: impl FnMut(usize, &Window, Vec2, f32),
) {
    let mut win = [Window::default(); WINDOW_BLOCK];
    for first in range.clone().step_by(WINDOW_BLOCK) {
        let end = (first + WINDOW_BLOCK).min(range.end);
        let win = &mut win[..end - first];
        let (pos, ext) = (&a.pos[first..end], &a.ext[first..end]);
        windows::<OWN>(geometry, pos, ext, a.ext_scale, half_b, win);
        for (k, ((w, &p), &e)) in win.iter().zip(pos).zip(ext).enumerate() {
            visit(first + k, w, p, a.ext_scale * e);
        }
    }
}

/// Visits the rows of particle `i`'s window `w` on a grid of `cols` columns whose cell runs
/// start at `start`, calling `row(from, to)` with each row's run of `b`. `SAME`: `a` and `b` are
/// one layout, and only pairs `(i, j > i)` are visited (own cell after `i`, cells to the right,
/// rows above), so each unordered pair is found once.
#[inline(always)]
pub(crate) fn scan_window<const SAME: bool>(
    i: usize,
    w: &Window,
    cols: usize,
    start: &[u32],
    mut row: impl FnMut(usize, usize),
) {
    let y0 = if SAME { w.own.y } else { w.lo.y };
    for ny in y0..=w.hi.y {
        let first = ny as usize * cols;
        let forward = SAME && ny == w.own.y;
        let x0 = if forward { w.own.x } else { w.lo.x } as usize;
        let b0 = start[first + x0] as usize;
        let b1 = start[first + w.hi.x as usize + 1] as usize;
        let from = if forward { b0.max(i + 1) } else { b0 };
        if from < b1 {
            row(from, b1);
        }
    }
}

/// Lanes of the run scan: a window row of a dense soup (three cells of a few particles) is
/// usually one block, so the loop's exit is predictable and the tests of a block are independent.
pub(crate) const LANES: usize = 8;

/// Tests `p` (radius `r`) against `b`'s entries `from..to`, in blocks of [`LANES`] with the
/// lanes past `to` masked off, calling `hits(base, mask)` with each block's touching lanes: no
/// branch on a test's outcome. The blocks read whole arrays of `LANES` entries (past `to` within
/// the slice); the last few entries of the slice go one by one (`hits(j, hit)`).
#[inline(always)]
fn run_masks(p: Vec2, r: f32, b: &Runs, from: usize, to: usize, mut hits: impl FnMut(usize, u32)) {
    let mut base = from;
    let whole = b
        .side
        .pos
        .len()
        .min(b.side.ext.len())
        .saturating_sub(LANES - 1);
    while base < to && base < whole {
        let q: &[Vec2; LANES] = b.side.pos[base..base + LANES].try_into().unwrap();
        let e: &[f32; LANES] = b.side.ext[base..base + LANES].try_into().unwrap();
        let mut mask = 0u32;
        for k in 0..LANES {
            let hit = touching(p, r, q[k], b.side.ext_scale * e[k]) & (base + k < to);
            mask |= (hit as u32) << k;
        }
        hits(base, mask);
        base += LANES;
    }
    for j in base..to {
        let hit = touching(p, r, b.side.pos[j], b.side.ext_scale * b.side.ext[j]);
        hits(j, hit as u32);
    }
}

#[cfg(test)]
mod tests {
    use super::{RowWindows, WINDOW_BLOCK, Window, row_windows, windows};
    use crate::math::CellGeometry;
    use bevy::prelude::*;

    /// The row windows are the windows of [`windows`] (first cell, width, rows), and stay
    /// within the grid, at least a cell each way, whatever the positions and sizes: inside, on
    /// and past the edges, infinite, not a number, and negative sizes (which the scan's
    /// unchecked reads of the cell starts rely on).
    #[test]
    fn row_windows_are_the_windows_and_stay_in_the_grid() {
        let g = CellGeometry::new(Rect::new(-1.0, -0.5, 1.0, 0.5), 0.1);
        let (inf, nan) = (f32::INFINITY, f32::NAN);
        let xs = [-3.0, -1.0, -0.95, 0.0, 0.42, 1.0, 7.0, inf, nan];
        let sizes = [0.0, 0.05, 0.3, 5.0, -0.4, nan, inf];
        let mut pos = Vec::new();
        let mut ext = Vec::new();
        for (k, &x) in xs.iter().enumerate() {
            for (j, &y) in xs.iter().rev().enumerate() {
                pos.push(Vec2::new(x, 0.5 * y));
                ext.push(sizes[(k + j) % sizes.len()]);
            }
        }
        for half_b in [0.0, 0.02, -1.0] {
            for (pos, ext) in pos.chunks(WINDOW_BLOCK).zip(ext.chunks(WINDOW_BLOCK)) {
                let mut win = RowWindows {
                    first: [0; WINDOW_BLOCK],
                    width: [0; WINDOW_BLOCK],
                    rows: [0; WINDOW_BLOCK],
                };
                row_windows(&g, pos, ext, 0.5, half_b, &mut win);
                let mut plain = vec![Window::default(); pos.len()];
                windows::<false>(&g, pos, ext, 0.5, half_b, &mut plain);
                for (k, w) in plain.iter().enumerate() {
                    let (first, width, rows) = (win.first[k], win.width[k], win.rows[k]);
                    let (x0, y0) = (first % g.cols, first / g.cols);
                    assert!(width >= 1 && rows >= 1, "{:?}: {width} × {rows}", pos[k]);
                    assert!(x0 + width <= g.cols && y0 + rows <= g.rows, "{:?}", pos[k]);
                    if w.hi.x >= w.lo.x && w.hi.y >= w.lo.y {
                        assert_eq!(UVec2::new(x0, y0), w.lo, "{:?} {}", pos[k], ext[k]);
                        assert_eq!(UVec2::new(x0 + width - 1, y0 + rows - 1), w.hi);
                    }
                }
            }
        }
    }
}
