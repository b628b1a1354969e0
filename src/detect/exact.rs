//! The exact method on the uniform grid.

use super::grid::ParticleGrid;
use super::list::Piece;
use super::window::{Runs, Side, scan_range, touch_range};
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
    out: &mut Vec<(u32, u32)>,
) {
    let mut piece = Piece::default();
    grid_contacts_range(grid, a, pa, b, pb, 0..pa.len(), &mut piece);
    out.extend(piece.pairs());
}

/// [`grid_contacts`] for the particles `range` of `a` only (the parallel path splits `a`).
pub(crate) fn grid_contacts_range(
    grid: &ParticleGrid,
    a: usize,
    pa: &ParticlePool,
    b: usize,
    pb: &ParticlePool,
    range: core::ops::Range<usize>,
    out: &mut Piece,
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

/// Which of the particles `range` of `a` touch any of `b` (another system) on a sorted grid:
/// bit `i - range.start` of `words`; returns the number of contacts.
pub(crate) fn grid_touch_range(
    grid: &ParticleGrid,
    (pa, b, pb): (&ParticlePool, usize, &ParticlePool),
    range: core::ops::Range<usize>,
    words: &mut [u64],
) -> u64 {
    assert!(grid.is_sorted(), "grid_touch_range needs a sorted grid");
    let (a, runs, half_b) = sides(grid, pa, b, pb);
    touch_range(&grid.geometry(), a, &runs, half_b, range, words)
}

/// The pools as the scan reads them: `a`'s side, `b`'s cell runs, the bound of `b`'s radii.
fn sides<'a>(
    grid: &'a ParticleGrid,
    pa: &'a ParticlePool,
    b: usize,
    pb: &'a ParticlePool,
) -> (Side<'a>, Runs<'a>, f32) {
    let runs = Runs {
        start: grid.starts(b),
        side: Side::of_pool(pb.positions(), pb.sizes()),
    };
    let a = Side::of_pool(pa.positions(), pa.sizes());
    (a, runs, 0.5 * grid.max_size(b))
}

fn scan<const SAME: bool>(
    grid: &ParticleGrid,
    b: usize,
    pa: &ParticlePool,
    pb: &ParticlePool,
    range: core::ops::Range<usize>,
    out: &mut Piece,
) {
    let (a, runs, half_b) = sides(grid, pa, b, pb);
    scan_range::<SAME>(&grid.geometry(), a, &runs, half_b, range, out);
}
