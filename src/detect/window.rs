//! The search window shared by the grid-based exact methods.

use bevy::prelude::*;

use super::contact::{ContactSink, touching};
use crate::math::CellGeometry;

/// One side of a cell-sorted layout: `start[c]..start[c + 1]` is cell `c`'s run in `pos`/`ext`.
pub(crate) struct Runs<'a> {
    /// Cell starts (`cells + 1` entries).
    pub start: &'a [u32],
    /// Positions in cell order.
    pub pos: &'a [Vec2],
    /// Sizes or radii in cell order (multiplied by `ext_scale` to give radii).
    pub ext: &'a [f32],
    /// 0.5 for sizes, 1 for radii.
    pub ext_scale: f32,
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
    buf: [(u32, u32); 64],
    len: usize,
}

impl Pending {
    pub(crate) fn new() -> Self {
        Self {
            buf: [(0, 0); 64],
            len: 0,
        }
    }

    #[inline(always)]
    fn push(&mut self, hit: bool, pair: (u32, u32), out: &mut impl ContactSink) {
        self.buf[self.len] = pair;
        self.len += hit as usize;
        if self.len == self.buf.len() {
            self.flush(out);
        }
    }

    pub(crate) fn flush(&mut self, out: &mut impl ContactSink) {
        for &(i, j) in &self.buf[..self.len] {
            out.push(i, j);
        }
        self.len = 0;
    }
}

/// The contacts of the particles `range` of side `a` (positions, extents times `a_scale` = radii)
/// against the cell runs `b` on `geometry`, where `half_b` bounds `b`'s radii; `id_a(i)` and
/// `id_b(j)` give the pool index of an entry. The one scan loop of the grid-based exact methods:
/// the grid scans the pools themselves, adaptive its cell-sorted copies.
#[allow(clippy::too_many_arguments)]
pub(crate) fn scan_range<const SAME: bool>(
    geometry: &CellGeometry,
    a_pos: &[Vec2],
    a_ext: &[f32],
    a_scale: f32,
    id_a: impl Fn(usize) -> u32,
    b: &Runs,
    half_b: f32,
    id_b: impl Fn(usize) -> u32 + Copy,
    range: core::ops::Range<usize>,
    out: &mut impl ContactSink,
) {
    let cols = geometry.cols as usize;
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
            scan_window::<SAME>(i, a_pos[i], r, w, cols, b, id_a(i), id_b, &mut pending, out);
        }
    }
    pending.flush(out);
}

/// Tests particle `i` of `a` against every particle of `b` in its window. `SAME`: `a` and `b`
/// are one layout, and only pairs `(i, j > i)` are tested (own cell after `i`, cells to the right,
/// rows above), so each unordered pair is found once. `id_a` and `id_b` map layout positions to
/// the reported indices.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn scan_window<const SAME: bool>(
    i: usize,
    p: Vec2,
    r: f32,
    w: &Window,
    cols: usize,
    b: &Runs,
    id_a: u32,
    id_b: impl Fn(usize) -> u32,
    pending: &mut Pending,
    out: &mut impl ContactSink,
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
        for (t, (q, e)) in b.pos[from..b1].iter().zip(&b.ext[from..b1]).enumerate() {
            let hit = touching(p, r, *q, b.ext_scale * e);
            pending.push(hit, (id_a, id_b(from + t)), out);
        }
    }
}
