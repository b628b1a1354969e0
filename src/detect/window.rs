//! The search window shared by the grid-based exact methods.

use bevy::prelude::*;

use super::contact::touching;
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

/// A cell-sorted side: `start[c]..start[c + 1]` is cell `c`'s run in `side`.
pub(crate) struct Runs<'a> {
    /// Cell starts (`cells + 1` entries).
    pub start: &'a [u32],
    /// The particles in cell order.
    pub side: Side<'a>,
}

/// Where particle `i` (at `p`, radius `r`) searches: cells `lo..=hi`, its own cell `own`.
#[derive(Clone, Copy, Default)]
pub(crate) struct Window {
    pub lo: UVec2,
    pub hi: UVec2,
    pub own: UVec2,
}

/// Particles whose windows are computed together.
pub(crate) const WINDOW_BLOCK: usize = 128;

crate::math::simd::dispatch! {
    /// The search windows of particles at `pos` with radii `ext_scale * ext`, against a side
    /// whose largest radius is `half_b`, on the cells `g`: `[p − R, p + R]` with `R` a hair
    /// wider than `r + half_b` (against rounding in the squares). Branch-free, in AVX2 where
    /// the CPU has it.
    pub(crate) fn windows(
        g: &CellGeometry,
        pos: &[Vec2],
        ext: &[f32],
        ext_scale: f32,
        half_b: f32,
        out: &mut [Window],
    ) {
        for ((w, &p), &e) in out.iter_mut().zip(pos).zip(ext) {
            let reach = Vec2::splat((ext_scale * e + half_b) * (1.0 + 1e-5) + 1e-7);
            *w = Window {
                lo: g.xy(p - reach),
                hi: g.xy(p + reach),
                own: g.xy(p),
            };
        }
    }
}

/// Contacts pending a flush: written unconditionally and kept when touching, so the narrow phase
/// has no data-dependent branch.
pub(crate) struct Pending {
    buf: [(u32, u32); 256],
    len: usize,
}

impl Pending {
    pub(crate) fn new() -> Self {
        Self {
            buf: [(0, 0); 256],
            len: 0,
        }
    }

    #[inline(always)]
    fn push(&mut self, hit: bool, pair: (u32, u32), out: &mut Vec<(u32, u32)>) {
        self.buf[self.len] = pair;
        self.len += hit as usize;
        if self.len == self.buf.len() {
            self.flush(out);
        }
    }

    /// Makes room for `n` more pairs (fewer than the buffer's size) written with
    /// [`put_masked`](Self::put_masked), leaving the buffer short of full after them, as
    /// [`push`](Self::push) needs.
    #[inline(always)]
    fn reserve(&mut self, n: usize, out: &mut Vec<(u32, u32)>) {
        if self.len + n >= self.buf.len() {
            self.flush(out);
        }
    }

    /// Writes the pairs `pair(k)` of lanes `0..LANES`, keeping those whose bit is set in `mask`,
    /// in room made by [`reserve`](Self::reserve).
    #[inline(always)]
    fn put_masked(&mut self, mask: u32, pair: impl Fn(usize) -> (u32, u32)) {
        let mut len = self.len;
        for k in 0..LANES {
            self.buf[len] = pair(k);
            len += ((mask >> k) & 1) as usize;
        }
        self.len = len;
    }

    pub(crate) fn flush(&mut self, out: &mut Vec<(u32, u32)>) {
        out.extend_from_slice(&self.buf[..self.len]);
        self.len = 0;
    }
}

crate::math::simd::dispatch! {
    /// The contacts of the particles `range` of side `a` against the cell runs `b` on
    /// `geometry`, where `half_b` bounds `b`'s radii. An entry is reported as its position in
    /// its side, or with `MAP_A` / `MAP_B` as its side's `index`. The one scan loop of the grid-based exact methods (the grid scans the pools
    /// themselves, adaptive its cell-sorted copies), in AVX2 where the CPU has it: the tests are
    /// the same operations either way, so the contacts are too.
    pub(crate) fn scan_range<const SAME: bool, const MAP_A: bool, const MAP_B: bool>(
        geometry: &CellGeometry,
        a: Side,
        b: &Runs,
        half_b: f32,
        range: core::ops::Range<usize>,
        out: &mut Vec<(u32, u32)>,
    ) {
        let cols = geometry.cols as usize;
        let id_b = |j: usize| if MAP_B { b.side.index[j] } else { j as u32 };
        let (a_pos, a_ext, a_scale) = (a.pos, a.ext, a.ext_scale);
        let mut pending = Pending::new();
        let mut win = [Window::default(); WINDOW_BLOCK];
        for first in range.clone().step_by(WINDOW_BLOCK) {
            let end = (first + WINDOW_BLOCK).min(range.end);
            let win = &mut win[..end - first];
            windows(
                geometry,
                &a_pos[first..end],
                &a_ext[first..end],
                a_scale,
                half_b,
                win,
            );
            for (k, w) in win.iter().enumerate() {
                let i = first + k;
                let r = a_scale * a_ext[i];
                let id_a = if MAP_A { a.index[i] } else { i as u32 };
                scan_window::<SAME>(i, a_pos[i], r, w, cols, b, id_a, id_b, &mut pending, out);
            }
        }
        pending.flush(out);
    }
}

/// Tests particle `i` of `a` against every particle of `b` in its window. `SAME`: `a` and `b`
/// are one layout, and only pairs `(i, j > i)` are tested (own cell after `i`, cells to the right,
/// rows above), so each unordered pair is found once. `id_a` is `i`'s reported index and `id_b`
/// maps `b`'s layout positions to theirs.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn scan_window<const SAME: bool>(
    i: usize,
    p: Vec2,
    r: f32,
    w: &Window,
    cols: usize,
    b: &Runs,
    id_a: u32,
    id_b: impl Fn(usize) -> u32,
    pending: &mut Pending,
    out: &mut Vec<(u32, u32)>,
) {
    let y0 = if SAME { w.own.y } else { w.lo.y };
    for ny in y0..=w.hi.y {
        let row = ny as usize * cols;
        let forward = SAME && ny == w.own.y;
        let x0 = if forward { w.own.x } else { w.lo.x } as usize;
        let b0 = b.start[row + x0] as usize;
        let b1 = b.start[row + w.hi.x as usize + 1] as usize;
        let from = if forward { b0.max(i + 1) } else { b0 };
        if from >= b1 {
            continue;
        }
        scan_run(p, r, b, from, b1, id_a, &id_b, pending, out);
    }
}

/// Lanes of the run scan: a window row of a dense soup (three cells of a few particles) is
/// usually one block, so the loop's exit is predictable and the tests of a block are independent.
const LANES: usize = 8;

/// Tests `p` (radius `r`) against `b`'s entries `from..to`, in blocks of [`LANES`] with the
/// lanes past `to` masked off: every lane is tested and written, and the hits kept, with no
/// branch on a test's outcome. The blocks read whole arrays of `LANES` entries (past `to` within
/// the slice); the last few entries of the slice go one by one.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn scan_run(
    p: Vec2,
    r: f32,
    b: &Runs,
    from: usize,
    to: usize,
    id_a: u32,
    id_b: &impl Fn(usize) -> u32,
    pending: &mut Pending,
    out: &mut Vec<(u32, u32)>,
) {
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
        pending.reserve(LANES, out);
        pending.put_masked(mask, |k| (id_a, id_b(base + k)));
        base += LANES;
    }
    for j in base..to {
        let hit = touching(p, r, b.side.pos[j], b.side.ext_scale * b.side.ext[j]);
        pending.push(hit, (id_a, id_b(j)), out);
    }
}
