//! A field's step (its deposits already taken): carried by the air, then diffusion, then
//! relaxation to ambient.

use bevy::prelude::*;

use super::air::Air;
use super::field::ScalarField;
use super::spec::FieldEdges;
use super::walls;

/// The most diffusion sub-steps a field takes in one tick. A tick that would need more (a high
/// conductivity with fine cells and a long timestep) spreads at the rate that many allow, and
/// is counted in [`ScalarField::limited_steps`]: the field stays stable at any timestep.
pub const MAX_DIFFUSION_SUBSTEPS: u32 = 64;

/// The largest `D·dt/h²` of one explicit sub-step (the five-point scheme is stable below 1/4).
const MAX_RATIO: f64 = 0.2;

/// Advances `field` by `dt` seconds in `air`.
pub(crate) fn step_field(field: &mut ScalarField, dt: f32, air: &Air) {
    if !(dt > 0.0 && dt.is_finite()) {
        return;
    }
    if !field.walls.is_empty() && field.walls.len() != field.values.len() {
        field.walls.clear();
    }
    if field.spec.carried_by_air {
        let updraft = air.updraft.as_ref().map(|u| &u.0);
        if air.spec.wind != Vec2::ZERO || updraft.is_some() {
            advect(field, air.spec.wind * dt, updraft, dt);
        }
    }
    diffuse(field, dt as f64);
    relax(field, dt as f64);
}

/// Advection, the one rule for every carried field: the wind's displacement `d` plus an
/// updraft that varies from cell to cell (world units a second, for `dt` seconds), carrying
/// each cell's excess over the ambient forward to `centre + d + (0, updraft·dt)`, spread
/// bilinearly over the four cells around it (what would land in a wall stays where it was; a
/// wall's own excess stays).
///
/// A scatter, not a gather: a gather (semi-Lagrangian) step reads past a closed edge as the edge
/// cell itself, so the upwind edge never empties and what reaches the downwind edge is lost,
/// and it loses heat where the air moves only in the hot cells. This one keeps the amount: at a
/// closed edge what the air pushes against it piles up in the edge cells and nothing is lost
/// or made; at an ambient edge what leaves is gone (open air) and the air coming in brings the
/// ambient value. Under a uniform wind, away from the edges, it moves the values as the gather
/// does (to rounding). Stable for any displacement, in one fixed order (bit-identical on any
/// thread count).
fn advect(field: &mut ScalarField, d: Vec2, updraft: Option<&ScalarField>, dt: f32) {
    let g = field.geometry;
    let (cols, rows) = (g.cols as usize, g.rows as usize);
    let (ambient, closed) = (field.spec.ambient, field.spec.edges == FieldEdges::Closed);
    let mut next = core::mem::take(&mut field.scratch);
    next.clear();
    next.resize(field.values.len(), ambient);
    let walls = &field.walls;
    let wall = |i: usize| walls.get(i).copied().unwrap_or(false);
    // What would enter a wall stays in the cell it left (`from`).
    let mut add = |from: usize, x: i64, y: i64, e: f32| {
        if (0..cols as i64).contains(&x) && (0..rows as i64).contains(&y) {
            let to = y as usize * cols + x as usize;
            next[if wall(to) { from } else { to }] += e;
        }
    };
    let (last_x, last_y) = ((cols - 1) as f32, (rows - 1) as f32);
    // Row by row (no division a cell), in the cells' order.
    for y in 0..rows {
        for x in 0..cols {
            let i = y * cols + x;
            let excess = field.values[i] - ambient;
            if excess == 0.0 {
                continue;
            }
            if wall(i) {
                add(i, x as i64, y as i64, excess);
                continue;
            }
            let up = match updraft {
                None => 0.0,
                Some(u) if u.geometry == g => u.values[i],
                Some(u) => u.sample(g.origin + (Vec2::new(x as f32, y as f32) + 0.5) / g.inv_cell),
            };
            let mut shift = (d + Vec2::new(0.0, up * dt)) * g.inv_cell;
            if !walls.is_empty() {
                let from = Vec2::new(x as f32, y as f32);
                shift = walls::open_reach(from, shift, walls, (cols, rows));
            }
            let (mut fx, mut fy) = (x as f32 + shift.x, y as f32 + shift.y);
            if closed {
                (fx, fy) = (fx.clamp(0.0, last_x), fy.clamp(0.0, last_y));
            }
            let (x0, y0) = (floor(fx), floor(fy));
            let (tx, ty) = (fx - x0 as f32, fy - y0 as f32);
            add(i, x0, y0, excess * (1.0 - tx) * (1.0 - ty));
            add(i, x0 + 1, y0, excess * tx * (1.0 - ty));
            add(i, x0, y0 + 1, excess * (1.0 - tx) * ty);
            add(i, x0 + 1, y0 + 1, excess * tx * ty);
        }
    }
    field.scratch = core::mem::replace(&mut field.values, next);
}

/// `f.floor()` as an integer by a cast (`floor` is a library call on the baseline x86-64);
/// clamped far beyond any grid, so a huge shift reads the edge.
pub(super) fn floor(f: f32) -> i64 {
    let f = f.clamp(-1.0e9, 1.0e9);
    let i = f as i64;
    if (i as f32) > f { i - 1 } else { i }
}

/// Explicit diffusion in as many sub-steps as stability needs (at most
/// [`MAX_DIFFUSION_SUBSTEPS`]).
fn diffuse(field: &mut ScalarField, dt: f64) {
    let d = field.spec.conductivity as f64;
    if d <= 0.0 {
        return;
    }
    let h = field.geometry.cell_size.min(field.geometry.cell_height) as f64;
    let wanted = (d * dt / (h * h) / MAX_RATIO).ceil().max(1.0);
    let n = wanted.min(MAX_DIFFUSION_SUBSTEPS as f64) as u32;
    if wanted > MAX_DIFFUSION_SUBSTEPS as f64 {
        field.limited_steps += 1;
    }
    let r = (d * dt / n as f64 / (h * h)).min(MAX_RATIO) as f32;
    let (cols, rows) = (field.geometry.cols as usize, field.geometry.rows as usize);
    let edge = match field.spec.edges {
        FieldEdges::Ambient => Some(field.spec.ambient),
        FieldEdges::Closed => None,
    };
    let mut next = core::mem::take(&mut field.scratch);
    next.clear();
    next.resize(field.values.len(), 0.0);
    for _ in 0..n {
        if field.walls.is_empty() {
            diffuse_once(&field.values, &mut next, (cols, rows), r, edge);
        } else {
            walls::diffuse_once(
                &field.values,
                &mut next,
                (cols, rows),
                (r, edge),
                &field.walls,
            );
        }
        core::mem::swap(&mut field.values, &mut next);
    }
    field.scratch = next;
}

/// One five-point sub-step from `v` into `out`: `out = v + r·(Σ neighbours − 4·v)`, a
/// neighbour beyond the edge being `edge` (ambient) or, for closed edges, the cell itself (no
/// flux). The inner cells of the inner rows run as plain slices (they vectorise); the border
/// cells take the same expression one by one.
fn diffuse_once(
    v: &[f32],
    out: &mut [f32],
    (cols, rows): (usize, usize),
    r: f32,
    edge: Option<f32>,
) {
    let at = |x: usize, y: usize| {
        let i = y * cols + x;
        let c = v[i];
        let beyond = edge.unwrap_or(c);
        let left = if x > 0 { v[i - 1] } else { beyond };
        let right = if x + 1 < cols { v[i + 1] } else { beyond };
        let down = if y > 0 { v[i - cols] } else { beyond };
        let up = if y + 1 < rows { v[i + cols] } else { beyond };
        c + r * ((left - c) + (right - c) + (down - c) + (up - c))
    };
    for y in 0..rows {
        let inner_row = y > 0 && y + 1 < rows && cols > 2;
        if !inner_row {
            for x in 0..cols {
                out[y * cols + x] = at(x, y);
            }
            continue;
        }
        let row = y * cols;
        out[row] = at(0, y);
        out[row + cols - 1] = at(cols - 1, y);
        let n = cols - 2;
        let c = &v[row + 1..row + 1 + n];
        let left = &v[row..row + n];
        let right = &v[row + 2..row + 2 + n];
        let down = &v[row - cols + 1..row - cols + 1 + n];
        let up = &v[row + cols + 1..row + cols + 1 + n];
        let o = &mut out[row + 1..row + 1 + n];
        for k in 0..n {
            let c = c[k];
            o[k] = c + r * ((left[k] - c) + (right[k] - c) + (down[k] - c) + (up[k] - c));
        }
    }
}

/// Relaxation toward ambient: the difference falls by `exp(−relaxation·dt)`.
fn relax(field: &mut ScalarField, dt: f64) {
    let k = field.spec.relaxation as f64;
    if k <= 0.0 {
        return;
    }
    let keep = (-k * dt).exp() as f32;
    let a = field.spec.ambient;
    for v in &mut field.values {
        *v = a + (*v - a) * keep;
    }
}
