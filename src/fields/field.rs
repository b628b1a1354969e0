//! [`ScalarField`]: one field's cells, how they are sampled and how deposits reach them.

use bevy::prelude::*;

use super::spec::{FieldSpec, MAX_FIELD_CELLS};
use crate::error::IpsError;
use crate::math::CellGeometry;

/// Deposits are summed in fixed point, `2^-FIXED_BITS` a unit, so that the sum of a tick's
/// deposits is the same whatever order the particles come in (integer addition is associative):
/// the field stays bit-identical under every detection method, pool order and thread count.
const FIXED_BITS: i32 = 20;

/// One scalar field: its parameters, its cells (row-major over the world's bounds, cell centres
/// at `origin + (i + 0.5) · cell`) and the deposits waiting for the next step.
#[derive(Debug, Clone)]
pub struct ScalarField {
    pub(crate) spec: FieldSpec,
    pub(crate) geometry: CellGeometry,
    pub(crate) values: Vec<f32>,
    /// The next step's deposits, in fixed point.
    pub(crate) pending: Vec<i64>,
    /// The diffusion's second buffer, kept between ticks.
    pub(crate) scratch: Vec<f32>,
    /// Steps whose diffusion was limited to stay stable (the timestep was too long for the
    /// conductivity and the cell).
    pub(crate) limited_steps: u64,
    /// The cells the blocking colliders cover this tick (row-major like `values`); empty when
    /// nothing blocks the field.
    pub(crate) walls: Vec<bool>,
}

impl ScalarField {
    /// The field of `spec` over `bounds`, its cells `spec.cell_size` or else `default_cell`, at
    /// the ambient value.
    pub fn new(spec: FieldSpec, bounds: Rect, default_cell: f32) -> Result<Self, IpsError> {
        spec.validate()?;
        let cell = spec.cell_size.unwrap_or(default_cell);
        let geometry = field_geometry(&spec.name, bounds, cell)?;
        Self::on_cells(spec, geometry)
    }

    /// The field of `spec` (already checked) on cells `geometry`, at the ambient value; refused
    /// when its memory cannot be reserved (never an abort).
    pub(crate) fn on_cells(spec: FieldSpec, geometry: CellGeometry) -> Result<Self, IpsError> {
        let cells = geometry.cells();
        let in_field = |error| IpsError::InField {
            name: spec.name.clone(),
            error: Box::new(error),
        };
        let values = filled(cells, spec.ambient).map_err(in_field)?;
        let pending = filled(cells, 0i64).map_err(in_field)?;
        let mut scratch = filled(cells, 0.0f32).map_err(in_field)?;
        scratch.clear();
        Ok(Self {
            values,
            pending,
            scratch,
            spec,
            geometry,
            limited_steps: 0,
            walls: Vec::new(),
        })
    }

    /// The field's parameters.
    pub fn spec(&self) -> &FieldSpec {
        &self.spec
    }

    /// Its name.
    pub fn name(&self) -> &str {
        &self.spec.name
    }

    /// Its cells: where they are and how many.
    pub fn geometry(&self) -> &CellGeometry {
        &self.geometry
    }

    /// The cells' values, row-major from the lower-left cell.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The cells' values, to write (a game's own sources and sinks).
    pub fn values_mut(&mut self) -> &mut [f32] {
        &mut self.values
    }

    /// The value at `p`, interpolated between the four nearest cell centres (the edge cells'
    /// values beyond the outer centres).
    pub fn sample(&self, p: Vec2) -> f32 {
        let Some(s) = self.stencil(p) else {
            return self.spec.ambient;
        };
        let v = |k: usize| self.values[s.cells[k]];
        let bottom = v(0) + (v(1) - v(0)) * s.t.x;
        let top = v(2) + (v(3) - v(2)) * s.t.x;
        bottom + (top - bottom) * s.t.y
    }

    /// The field's gradient at `p` (value per world unit on each axis): the central difference
    /// of [`sample`](Self::sample) a cell apart, so zero beyond the outer cell centres.
    pub fn gradient(&self, p: Vec2) -> Vec2 {
        let h = Vec2::new(self.geometry.cell_size, self.geometry.cell_height) * 0.5;
        let dx = self.sample(p + Vec2::new(h.x, 0.0)) - self.sample(p - Vec2::new(h.x, 0.0));
        let dy = self.sample(p + Vec2::new(0.0, h.y)) - self.sample(p - Vec2::new(0.0, h.y));
        Vec2::new(dx / (2.0 * h.x), dy / (2.0 * h.y))
    }

    /// The sum of the cells' values times a cell's area (the field's amount, in value ×
    /// world units²).
    pub fn total(&self) -> f64 {
        let area = self.geometry.cell_size as f64 * self.geometry.cell_height as f64;
        self.values.iter().map(|&v| v as f64).sum::<f64>() * area
    }

    /// The largest value (the ambient value for an empty grid).
    pub fn max(&self) -> f32 {
        self.values
            .iter()
            .copied()
            .fold(self.spec.ambient, f32::max)
    }

    /// Adds `amount` (value × world units²) at `p`, spread bilinearly to the four nearest
    /// cells, at the next step. A place beyond the grid deposits into the edge cells nearest to
    /// it (the field covers the world's bounds; what lands outside is not lost). Deposits are
    /// summed in fixed point, `2^-20` of the field's value a cell, so that their sum does not
    /// depend on their order: a part smaller than that rounds to nothing. Places and amounts
    /// that are not finite are ignored.
    pub fn deposit(&mut self, p: Vec2, amount: f32) {
        let per_area = amount * self.geometry.inv_cell.x * self.geometry.inv_cell.y;
        self.deposit_value(p, per_area);
    }

    /// Adds `value` to the cells around `p`, bilinearly weighted, at the next step.
    pub(crate) fn deposit_value(&mut self, p: Vec2, value: f32) {
        if !value.is_finite() {
            return;
        }
        let Some(s) = self.stencil(p) else {
            return;
        };
        let (tx, ty) = (s.t.x, s.t.y);
        let weights = [
            (1.0 - tx) * (1.0 - ty),
            tx * (1.0 - ty),
            (1.0 - tx) * ty,
            tx * ty,
        ];
        for (&c, w) in s.cells.iter().zip(weights) {
            self.pending[c] = self.pending[c].wrapping_add(to_fixed(value * w));
        }
    }

    /// The cells that blocking colliders ([`FieldSpec::blocked_by`]) cover this tick, row-major
    /// like [`values`](Self::values): nothing spreads or is carried into or out of them. Empty
    /// when nothing blocks the field.
    pub fn walls(&self) -> &[bool] {
        &self.walls
    }

    /// Steps whose diffusion was limited to stay stable since the field was made.
    pub fn limited_steps(&self) -> u64 {
        self.limited_steps
    }

    /// The four cells around `p` (lower-left, lower-right, upper-left, upper-right; the same
    /// cell twice at an edge) and the position between their centres; `None` for a position
    /// that is not finite.
    fn stencil(&self, p: Vec2) -> Option<Stencil> {
        if !p.is_finite() {
            return None;
        }
        let g = &self.geometry;
        let f = (p - g.origin) * g.inv_cell - 0.5;
        let axis = |f: f32, n: u32| {
            let last = (n - 1) as f32;
            // Clamped to be at least 0, so the cast is the floor (and no library call).
            let f = f.clamp(0.0, last);
            let i = (f as u32).min(n - 1);
            let j = (i + 1).min(n - 1);
            (i as usize, j as usize, f - i as f32)
        };
        let (x0, x1, tx) = axis(f.x, g.cols);
        let (y0, y1, ty) = axis(f.y, g.rows);
        let cols = g.cols as usize;
        Some(Stencil {
            cells: [
                y0 * cols + x0,
                y0 * cols + x1,
                y1 * cols + x0,
                y1 * cols + x1,
            ],
            t: Vec2::new(tx, ty),
        })
    }

    /// Moves the pending deposits into the values.
    pub(crate) fn take_pending(&mut self) {
        for (v, d) in self.values.iter_mut().zip(&mut self.pending) {
            if *d != 0 {
                *v += from_fixed(*d);
                *d = 0;
            }
        }
    }

    /// Hashes the name and every value's bits.
    pub(crate) fn hash_into(&self, hasher: &mut impl core::hash::Hasher) {
        hasher.write(self.spec.name.as_bytes());
        for v in &self.values {
            hasher.write_u32(v.to_bits());
        }
    }
}

/// Four cells and the position between their centres.
struct Stencil {
    cells: [usize; 4],
    t: Vec2,
}

/// The cells of a field over `bounds` with cells of side `cell`: refused when too fine.
pub(crate) fn field_geometry(
    name: &str,
    bounds: Rect,
    cell: f32,
) -> Result<CellGeometry, IpsError> {
    let in_field = |error| IpsError::InField {
        name: name.to_owned(),
        error: Box::new(error),
    };
    crate::error::positive("FieldSpec::cell_size", cell as f64).map_err(in_field)?;
    let too_fine = || {
        let size = bounds.size() / cell;
        in_field(IpsError::TooLarge {
            field: "FieldSpec::cell_size (cells of the field)",
            value: (size.x.ceil() as f64) * (size.y.ceil() as f64),
            max: MAX_FIELD_CELLS as f64,
        })
    };
    let g = CellGeometry::try_new(bounds, cell).ok_or_else(too_fine)?;
    if g.cells() > MAX_FIELD_CELLS {
        return Err(too_fine());
    }
    Ok(g)
}

/// `n` copies of `v`, the storage reserved with a refusal path: a field too large for the
/// memory left is an error naming it, not an abort.
fn filled<T: Clone>(n: usize, v: T) -> Result<Vec<T>, IpsError> {
    let mut out = Vec::new();
    out.try_reserve_exact(n)
        .map_err(|_| IpsError::OutOfMemory {
            field: "FieldSpec::cell_size (cells of the field)",
            value: n as f64,
            bytes: (n * core::mem::size_of::<T>()) as f64,
        })?;
    out.resize(n, v);
    Ok(out)
}

/// `v` in fixed point, rounded half away from zero (by arithmetic: `round` is a library call
/// on the baseline x86-64).
fn to_fixed(v: f32) -> i64 {
    let x = v as f64 * (1i64 << FIXED_BITS) as f64;
    (x + 0.5f64.copysign(x)) as i64
}

fn from_fixed(d: i64) -> f32 {
    (d as f64 / (1i64 << FIXED_BITS) as f64) as f32
}
