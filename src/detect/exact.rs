//! The exact method on the uniform grid.

use super::contact::ContactSink;
use super::grid::ParticleGrid;
use super::window::{Pending, Runs, WINDOW_BLOCK, Window, scan_window, windows};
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
#[cfg(test)]
pub(crate) fn grid_contacts(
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
pub(crate) fn grid_contacts_range(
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
    if a == b {
        scan::<true>(grid, b, pa, pb, range, out);
    } else {
        scan::<false>(grid, b, pa, pb, range, out);
    }
}

fn scan<const SAME: bool>(
    grid: &ParticleGrid,
    b: usize,
    pa: &ParticlePool,
    pb: &ParticlePool,
    range: core::ops::Range<usize>,
    out: &mut impl ContactSink,
) {
    let cols = grid.cols() as usize;
    let geometry = grid.geometry();
    let half_b = 0.5 * grid.max_size(b);
    let runs = Runs {
        start: grid.starts(b),
        pos: pb.positions(),
        ext: pb.sizes(),
        ext_scale: 0.5,
    };
    let (apos, asz) = (pa.positions(), pa.sizes());
    let mut pending = Pending::new();
    let mut win = [Window::default(); WINDOW_BLOCK];
    for first in range.clone().step_by(WINDOW_BLOCK) {
        let end = (first + WINDOW_BLOCK).min(range.end);
        let win = &mut win[..end - first];
        windows(
            &geometry,
            &apos[first..end],
            &asz[first..end],
            0.5,
            half_b,
            win,
        );
        for (k, w) in win.iter().enumerate() {
            let i = first + k;
            scan_window::<SAME>(
                i,
                apos[i],
                0.5 * asz[i],
                w,
                cols,
                &runs,
                i as u32,
                |j| j as u32,
                &mut pending,
                out,
            );
        }
    }
    pending.flush(out);
}
