//! The exact method on the uniform grid.

use bevy::prelude::*;

use super::contact::ContactSink;
use super::grid::ParticleGrid;
use super::window::{Pending, Runs, Window, scan_window};
use crate::sim::ParticlePool;

/// Every contacting pair between systems `a` and `b` (registry indices) on a sorted grid. With
/// `a == b` each unordered pair is reported once.
///
/// Each particle of `a` searches only the cells its own reach can touch: the window
/// `[p − R, p + R]` with `R = r + max r_b`, clipped to the grid (a particle far from a cell edge
/// skips that neighbour entirely, and large particles widen their window). Each row of the window
/// is one contiguous run of `b`'s pool, because the grid sorted the pools by cell, row-major, so
/// the inner loop is a plain slice scan. For a system against itself a particle looks only
/// forward (its own cell after itself, cells to its right, rows above), so each pair is found
/// once.
///
/// # Panics
/// If the grid is not sorted.
pub fn grid_contacts(
    grid: &ParticleGrid,
    a: usize,
    pa: &ParticlePool,
    b: usize,
    pb: &ParticlePool,
    out: &mut impl ContactSink,
) {
    grid_contacts_range(grid, a, pa, b, pb, 0..pa.len(), out);
}

/// [`grid_contacts`] for the particles `range` of `a` only (the parallel path splits `a`).
pub fn grid_contacts_range(
    grid: &ParticleGrid,
    a: usize,
    pa: &ParticlePool,
    b: usize,
    pb: &ParticlePool,
    range: core::ops::Range<usize>,
    out: &mut impl ContactSink,
) {
    assert!(grid.is_sorted(), "grid_contacts needs a sorted grid");
    if pa.is_empty() || pb.is_empty() {
        return;
    }
    let same = a == b;
    let cols = grid.cols() as usize;
    let half_b = 0.5 * grid.max_size(b);
    let runs = Runs {
        start: grid.starts(b),
        pos: pb.positions(),
        ext: pb.sizes(),
        ext_scale: 0.5,
    };
    let (apos, asz) = (pa.positions(), pa.sizes());
    let mut pending = Pending::new();
    let first = range.start;
    for (k, (&p, &s)) in apos[range.clone()].iter().zip(&asz[range]).enumerate() {
        let i = first + k;
        let r = 0.5 * s;
        // A hair wider than the largest contact distance, against rounding in the squares.
        let reach = Vec2::splat((r + half_b) * (1.0 + 1e-5) + 1e-7);
        let w = Window {
            lo: grid.cell_xy(p - reach),
            hi: grid.cell_xy(p + reach),
            own: grid.cell_xy(p),
        };
        scan_window(
            i,
            p,
            r,
            &w,
            cols,
            &runs,
            same,
            i as u32,
            |j| j as u32,
            &mut pending,
            out,
        );
    }
    pending.flush(out);
}
