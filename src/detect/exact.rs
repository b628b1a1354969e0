//! The exact method on the uniform grid.

use super::contact::{ContactSink, touching};
use super::grid::ParticleGrid;
use crate::sim::ParticlePool;

/// Every contacting pair between systems `a` and `b` (registry indices) on a sorted grid. With
/// `a == b` each unordered pair is reported once.
///
/// For every non-empty cell of `a`, the `2k + 1` rows of the search window are each one contiguous
/// run of `b`'s pool (the grid sorted it by cell, row-major), so the inner loop is a plain slice
/// scan. `k` is [`ParticleGrid::reach`]: large particles widen the window.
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
    assert!(grid.is_sorted(), "grid_contacts needs a sorted grid");
    if pa.is_empty() || pb.is_empty() {
        return;
    }
    let same = a == b;
    let k = grid.reach(a, b) as i32;
    let (cols, rows) = (grid.cols() as i32, grid.rows() as i32);
    let (apos, asz) = (pa.positions(), pa.sizes());
    let (bpos, bsz) = (pb.positions(), pb.sizes());
    for cy in 0..rows {
        for cx in 0..cols {
            let c = (cy * cols + cx) as usize;
            let ra = grid.run(a, c, c);
            if ra.is_empty() {
                continue;
            }
            let x0 = (cx - k).max(0);
            let x1 = (cx + k).min(cols - 1);
            let y0 = if same { cy } else { (cy - k).max(0) };
            let y1 = (cy + k).min(rows - 1);
            for ny in y0..=y1 {
                // Same system, same row: only this cell and those to its right, j > i.
                let first = if same && ny == cy { cx } else { x0 };
                let run = grid.run(b, (ny * cols + first) as usize, (ny * cols + x1) as usize);
                if run.is_empty() {
                    continue;
                }
                for i in ra.clone() {
                    let (p, r) = (apos[i], 0.5 * asz[i]);
                    let lo = if same && ny == cy { i + 1 } else { run.start };
                    if lo >= run.end {
                        continue;
                    }
                    for (j, (q, s)) in bpos[lo..run.end].iter().zip(&bsz[lo..run.end]).enumerate() {
                        if touching(p, r, *q, 0.5 * s) {
                            out.push(i as u32, (lo + j) as u32);
                        }
                    }
                }
            }
        }
    }
}
