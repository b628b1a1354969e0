//! [`CellGeometry`]: the uniform grid's cells, and the cell key of a position.

use bevy::prelude::*;

/// The cells of a uniform grid over a rectangle: `cols × rows` cells of `cell_size × cell_height`
/// from `origin`, numbered row-major (square for [`new`](Self::new); the adaptive method's fine
/// grids are rows of narrow cells). At most [`MAX_AXIS_CELLS`] a side and [`MAX_CELLS`] in all
/// ([`IpsConfig::validate`](crate::config::IpsConfig::validate) refuses a finer grid).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CellGeometry {
    /// The lower-left corner of cell 0.
    pub origin: Vec2,
    /// The width of a cell (its side, for square cells).
    pub cell_size: f32,
    /// The height of a cell.
    pub cell_height: f32,
    /// One over the cell's width and height.
    pub inv_cell: Vec2,
    /// Columns (at least 1).
    pub cols: u32,
    /// Rows (at least 1).
    pub rows: u32,
}

/// The most columns (or rows) a grid has: `2^22`, so that a cell coordinate is exact in an `f32`
/// and [`CellGeometry::xy`] can truncate without a float-to-integer cast.
pub const MAX_AXIS_CELLS: u32 = 1 << 22;

/// The most cells a grid has: `2^26` (a 256 MiB count array per system).
pub const MAX_CELLS: usize = 1 << 26;

impl CellGeometry {
    /// The cells of side `cell_size` that cover `bounds`, or `None` when that is more than
    /// [`MAX_AXIS_CELLS`] a side or [`MAX_CELLS`] in all (or the inputs are not finite and
    /// positive).
    pub fn try_new(bounds: Rect, cell_size: f32) -> Option<Self> {
        Self::try_rect(bounds, Vec2::splat(cell_size))
    }

    /// The cells of `cell.x × cell.y` that cover `bounds`, with the limits of
    /// [`try_new`](Self::try_new).
    pub(crate) fn try_rect(bounds: Rect, cell: Vec2) -> Option<Self> {
        let size = bounds.size() / cell;
        let ok = |n: f32| n.is_finite() && n > 0.0 && n <= MAX_AXIS_CELLS as f32;
        if !(cell.x > 0.0 && cell.y > 0.0 && ok(size.x) && ok(size.y)) {
            return None;
        }
        let g = Self {
            origin: bounds.min,
            cell_size: cell.x,
            cell_height: cell.y,
            inv_cell: 1.0 / cell,
            cols: cells_across(bounds.min.x, bounds.max.x, cell.x),
            rows: cells_across(bounds.min.y, bounds.max.y, cell.y),
        };
        (g.cells() <= MAX_CELLS).then_some(g)
    }

    /// The cells of side `cell_size` that cover `bounds`, at most [`MAX_AXIS_CELLS`] a side (a
    /// finer request is coarsened to fit; [`try_new`](Self::try_new) refuses it instead).
    pub fn new(bounds: Rect, cell_size: f32) -> Self {
        Self::try_new(bounds, cell_size).unwrap_or_else(|| {
            let size = bounds.size();
            let side = (cell_size.max(0.0))
                .max(size.x / MAX_AXIS_CELLS as f32)
                .max(size.y / MAX_AXIS_CELLS as f32)
                .max((size.x * size.y / MAX_CELLS as f32).sqrt() * 1.001);
            Self::try_new(bounds, side).unwrap_or(Self {
                origin: bounds.min,
                cell_size: f32::INFINITY,
                cell_height: f32::INFINITY,
                inv_cell: Vec2::ZERO,
                cols: 1,
                rows: 1,
            })
        })
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.cols as usize * self.rows as usize
    }

    /// The cell coordinates of `p`, clamped to the grid; NaN goes to 0. Clamping is monotone and
    /// 1-Lipschitz, so a search window computed from it never misses a cell. Branch-free.
    #[inline(always)]
    pub fn xy(&self, p: Vec2) -> UVec2 {
        let q = (p - self.origin) * self.inv_cell;
        // `max` returns 0 for NaN; the value is then in `0..=2^22`.
        let x = floor_small(q.x.max(0.0).min((self.cols - 1) as f32));
        let y = floor_small(q.y.max(0.0).min((self.rows - 1) as f32));
        UVec2::new(x, y)
    }

    /// The row-major cell index of `p` (see [`xy`](Self::xy)).
    #[inline(always)]
    pub fn key(&self, p: Vec2) -> u32 {
        let c = self.xy(p);
        c.y * self.cols + c.x
    }
}

/// How many cells of side `cell` cover `lo..hi`: `(hi − lo) / cell` rounded up, where a count
/// that is whole but for the rounding of the ends (an ulp of each, and of the division) counts
/// as whole. So the shape of a grid over bounds that move (a camera panning: `centre ± half`,
/// whose width stops being exact in `f32` once the ends pass a power of two) never flips with
/// the last bit of the width. The bounds are then covered to within that rounding (half a cell
/// at most), which the clamped cell keys absorb. At least 1; the caller has checked that the
/// count is finite and in range.
pub(crate) fn cells_across(lo: f32, hi: f32, cell: f32) -> u32 {
    let n = (hi - lo) / cell;
    // Twice the rounding of the ends and of the division, and never more than half a cell (a
    // world so far out that its ends are not exact to a cell is left a cell short at worst).
    let slack = (4.0 * f32::EPSILON * (lo.abs().max(hi.abs()) / cell + n.abs())).min(0.5);
    ((n - slack).ceil() as u32).max(1)
}

crate::math::simd::dispatch! {
    /// `out[i] = g.key(pos[i])` (AVX2 where the CPU has it).
    pub(crate) fn keys_into(g: &CellGeometry, pos: &[Vec2], out: &mut [u32]) {
        for (k, p) in out.iter_mut().zip(pos) {
            *k = g.key(*p);
        }
    }
}

/// `floor(x)` for `0 <= x <= 2^22`, without a float-to-integer cast (Rust's saturating casts
/// do not vectorise): adding `2^23` rounds `x` to an integer held in the mantissa bits, and one is
/// taken off where that rounded up.
#[inline(always)]
fn floor_small(x: f32) -> u32 {
    const MAGIC: f32 = (1u32 << 23) as f32;
    let r = x + MAGIC;
    let i = r.to_bits() - MAGIC.to_bits();
    i - ((r - MAGIC) > x) as u32
}

#[cfg(test)]
mod tests {
    use super::CellGeometry;
    use bevy::prelude::*;

    #[test]
    fn a_panned_grid_keeps_its_shape_where_the_width_stops_being_exact() {
        let half = Vec2::new(640.0, 360.0);
        let mut inexact = 0;
        for k in 0..=12_800 {
            // Centres 1,408 → 2,048 and 7,552 → 8,192 in steps of 0.05 px, and a far one.
            let x = if k <= 6_400 {
                1408.0 + 0.1 * k as f32
            } else {
                7552.0 + 0.1 * (k - 6_400) as f32
            };
            for c in [
                Vec2::new(x, 0.5 * x),
                Vec2::new(-x, 3.0 * x),
                Vec2::splat(1.0e6 + x),
            ] {
                let b = Rect::from_center_half_size(c, half);
                inexact += (b.width() != 1280.0) as u32;
                let g = CellGeometry::try_new(b, 10.0).unwrap();
                assert_eq!(
                    (g.cols, g.rows),
                    (128, 72),
                    "centre {c}: width {}",
                    b.width()
                );
            }
        }
        assert!(inexact > 1000, "the pan crosses inexact widths ({inexact})");
        // A width really past a whole number of cells still gets its extra column.
        let g = CellGeometry::try_new(Rect::new(8000.0, 0.0, 9280.5, 720.0), 10.0).unwrap();
        assert_eq!(g.cols, 129);
        let g = CellGeometry::try_new(Rect::new(0.0, 0.0, 1280.01, 720.0), 10.0).unwrap();
        assert_eq!(g.cols, 129);
    }
}
