//! A field that moves with the world's bounds: by whole cells in place when the bounds only
//! moved (a camera panning; nothing allocated, no value blurred), resampled onto new cells when
//! their size changed.

use bevy::prelude::*;

use super::field::{ScalarField, field_geometry};
use crate::error::IpsError;
use crate::math::CellGeometry;

impl ScalarField {
    /// The cells this field would have over `bounds` (cells of `default_cell` unless its own):
    /// when that is these cells moved, these cells moved by the nearest whole number of cells
    /// (so a field following a camera never blurs); refused when too fine.
    pub(crate) fn cells_over(
        &self,
        bounds: Rect,
        default_cell: f32,
    ) -> Result<CellGeometry, IpsError> {
        let cell = self.spec.cell_size.unwrap_or(default_cell);
        let target = field_geometry(&self.spec.name, bounds, cell)?;
        let g = self.geometry;
        if !same_shape(&g, &target) {
            return Ok(target);
        }
        let k = ((target.origin - g.origin) * g.inv_cell).round();
        Ok(CellGeometry {
            origin: g.origin + k * Vec2::new(g.cell_size, g.cell_height),
            ..g
        })
    }

    /// Puts the field on cells `g` from [`cells_over`](Self::cells_over): moved in place when
    /// `g` is its cells moved by whole cells, else remade on `g` and resampled.
    pub(crate) fn move_onto(&mut self, g: CellGeometry) {
        if g == self.geometry {
            return;
        }
        if self.shift_onto(g) {
            return;
        }
        let mut new = self.clone();
        new.geometry = g;
        new.values = vec![self.spec.ambient; g.cells()];
        new.pending = vec![0; g.cells()];
        new.scratch = Vec::with_capacity(g.cells());
        new.walls = Vec::new();
        new.resample_from(self);
        *self = new;
    }

    /// When `g` is these cells moved by whole cells: the values move with them (what the
    /// deposits held is taken first), the cells coming in at the ambient value; nothing is
    /// allocated. Whether it was such a move.
    fn shift_onto(&mut self, g: CellGeometry) -> bool {
        let old = self.geometry;
        if !same_shape(&old, &g) {
            return false;
        }
        let k = (g.origin - old.origin) * old.inv_cell;
        let (dx, dy) = (k.x.round(), k.y.round());
        if (k.x - dx).abs() > 1e-3 || (k.y - dy).abs() > 1e-3 {
            return false;
        }
        self.take_pending();
        let (cols, rows) = (old.cols as i64, old.rows as i64);
        let (dx, dy) = (dx as i64, dy as i64);
        let mut next = core::mem::take(&mut self.scratch);
        next.clear();
        next.resize(self.values.len(), self.spec.ambient);
        // New cell (x, y) is old cell (x + dx, y + dy).
        let xs = 0.max(-dx)..cols.min(cols - dx);
        for y in 0.max(-dy)..rows.min(rows - dy) {
            if xs.is_empty() {
                break;
            }
            let from = ((y + dy) * cols + xs.start + dx) as usize;
            let to = (y * cols + xs.start) as usize;
            let n = (xs.end - xs.start) as usize;
            next[to..to + n].copy_from_slice(&self.values[from..from + n]);
        }
        self.scratch = core::mem::replace(&mut self.values, next);
        self.geometry = g;
        true
    }

    /// Each cell takes `old`'s value at its centre (a field moved with the world's bounds).
    pub(crate) fn resample_from(&mut self, old: &ScalarField) {
        let g = self.geometry;
        let cols = g.cols as usize;
        for (i, v) in self.values.iter_mut().enumerate() {
            let (x, y) = ((i % cols) as f32, (i / cols) as f32);
            let centre = g.origin + Vec2::new((x + 0.5) * g.cell_size, (y + 0.5) * g.cell_height);
            *v = old.sample(centre);
        }
        self.limited_steps = old.limited_steps;
    }
}

/// Whether two grids have the same cells, wherever they lie.
fn same_shape(a: &CellGeometry, b: &CellGeometry) -> bool {
    (a.cols, a.rows, a.cell_size, a.cell_height) == (b.cols, b.rows, b.cell_size, b.cell_height)
}
