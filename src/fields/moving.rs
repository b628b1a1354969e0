//! A field that moves with the world's bounds: by whole cells in place when the bounds only
//! moved (a camera panning; nothing allocated, no value blurred), resampled onto new cells when
//! their size changed. The deposits waiting for the next step are kept either way.

use bevy::prelude::*;

use super::field::{ScalarField, field_geometry};
use super::spec::FieldSpec;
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
        self.cells_of(&self.spec, bounds, default_cell)
    }

    /// [`cells_over`](Self::cells_over) for a field of `spec`'s cell size (the field's own
    /// name in an error).
    pub(crate) fn cells_of(
        &self,
        spec: &FieldSpec,
        bounds: Rect,
        default_cell: f32,
    ) -> Result<CellGeometry, IpsError> {
        let cell = spec.cell_size.unwrap_or(default_cell);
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
    /// `g` is its cells moved by whole cells, else remade on `g` and resampled (refused, the
    /// field unchanged, when its memory cannot be reserved). The pending deposits are kept:
    /// moved with the cells, or taken into the values before they are resampled.
    pub(crate) fn move_onto(&mut self, g: CellGeometry) -> Result<(), IpsError> {
        if self.moves_in_place(g) {
            self.shift_onto(g);
            return Ok(());
        }
        let new = ScalarField::on_cells(self.spec.clone(), g)?;
        self.remade_as(new);
        Ok(())
    }

    /// Whether cells `g` are these cells moved by whole cells (or these cells).
    pub(crate) fn moves_in_place(&self, g: CellGeometry) -> bool {
        let old = self.geometry;
        if !same_shape(&old, &g) {
            return false;
        }
        // `g` comes from `cells_over`, a whole number of cells away; far from the origin the
        // difference of two origins is exact only to their last bits.
        let k = (g.origin - old.origin) * old.inv_cell;
        (k.x - k.x.round()).abs() <= 0.01 && (k.y - k.y.round()).abs() <= 0.01
    }

    /// Becomes `new` (fresh cells from [`on_cells`](Self::on_cells)), each of its cells taking
    /// this field's value at its centre, the pending deposits taken into the values first.
    pub(crate) fn remade_as(&mut self, mut new: ScalarField) {
        self.take_pending();
        new.resample_from(self);
        *self = new;
    }

    /// Moves the field onto `g`, which [`moves_in_place`](Self::moves_in_place): the values
    /// move with their cells (what the deposits held is taken first), the cells coming in at the
    /// ambient value; nothing is allocated.
    pub(crate) fn shift_onto(&mut self, g: CellGeometry) {
        let old = self.geometry;
        if g == old {
            return;
        }
        let k = ((g.origin - old.origin) * old.inv_cell).round();
        let (cols, rows) = (old.cols as i64, old.rows as i64);
        let (dx, dy) = (k.x as i64, k.y as i64);
        // The deposits are taken first, so they move with their cells.
        self.take_pending();
        let mut next = core::mem::take(&mut self.scratch);
        shift_cells(
            &self.values,
            &mut next,
            (cols, rows),
            (dx, dy),
            self.spec.ambient,
        );
        self.scratch = core::mem::replace(&mut self.values, next);
        self.geometry = g;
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

/// `out` = `v` moved so that new cell `(x, y)` is old cell `(x + dx, y + dy)`, cells coming in
/// at `fill` (`out`'s storage reused).
fn shift_cells(
    v: &[f32],
    out: &mut Vec<f32>,
    (cols, rows): (i64, i64),
    (dx, dy): (i64, i64),
    fill: f32,
) {
    out.clear();
    out.resize(v.len(), fill);
    let xs = 0.max(-dx)..cols.min(cols - dx);
    if xs.is_empty() {
        return;
    }
    for y in 0.max(-dy)..rows.min(rows - dy) {
        let from = ((y + dy) * cols + xs.start + dx) as usize;
        let to = (y * cols + xs.start) as usize;
        let n = (xs.end - xs.start) as usize;
        out[to..to + n].copy_from_slice(&v[from..from + n]);
    }
}

/// Whether two grids have the same cells, wherever they lie.
fn same_shape(a: &CellGeometry, b: &CellGeometry) -> bool {
    (a.cols, a.rows, a.cell_size, a.cell_height) == (b.cols, b.rows, b.cell_size, b.cell_height)
}
