//! A field's step where colliders block it (see
//! [`FieldSpec::blocked_by`](super::FieldSpec::blocked_by)): a wall cell keeps its value, and
//! nothing crosses into or out of it. The open cells diffuse as they do without walls; the air
//! carries them forward (the conservative step, so what the air brings to a wall piles up
//! before it).

use bevy::prelude::*;

use super::field::ScalarField;

/// One five-point diffusion sub-step from `v` into `out` (as without walls): a neighbour that
/// is a wall counts as the cell itself (no flux, as at a closed edge), and a wall keeps its
/// value, so with closed edges the total is kept.
pub(super) fn diffuse_once(
    v: &[f32],
    out: &mut [f32],
    (cols, rows): (usize, usize),
    (r, edge): (f32, Option<f32>),
    walls: &[bool],
) {
    for (i, o) in out.iter_mut().enumerate() {
        let c = v[i];
        if walls[i] {
            *o = c;
            continue;
        }
        let (x, y) = (i % cols, i / cols);
        let beyond = edge.unwrap_or(c);
        let at = |inside: bool, j: usize| match inside {
            false => beyond,
            true if walls[j] => c,
            true => v[j],
        };
        let left = at(x > 0, i.wrapping_sub(1));
        let right = at(x + 1 < cols, i + 1);
        let down = at(y > 0, i.wrapping_sub(cols));
        let up = at(y + 1 < rows, i + cols);
        *o = c + r * ((left - c) + (right - c) + (down - c) + (up - c));
    }
}

/// How far (in cells) what leaves cell `from` travels along `shift` before a wall: the whole
/// way when no wall cell lies on the path, else up to the last point before the first wall, so
/// nothing jumps a wall thinner than a tick's travel. The path is walked in steps of at most a
/// cell; a shift longer than the grid is walked only as far as the grid reaches (past that it
/// has left the grid, or lies against a closed edge), never more steps than the grid is long and
/// wide.
pub(super) fn open_reach(
    from: Vec2,
    shift: Vec2,
    walls: &[bool],
    (cols, rows): (usize, usize),
) -> Vec2 {
    let longest = shift.abs().max_element();
    if longest.is_nan() || longest <= 1.0 {
        return shift;
    }
    let reach = (cols + rows + 2) as f32;
    let walked = if longest > reach {
        shift * (reach / longest)
    } else {
        shift
    };
    let n = walked.abs().max_element().ceil() as u32;
    let step = walked / n as f32;
    let mut reached = Vec2::ZERO;
    for k in 1..=n {
        let at = from + step * k as f32;
        let (x, y) = ((at.x + 0.5).floor(), (at.y + 0.5).floor());
        let inside = x >= 0.0 && y >= 0.0 && x < cols as f32 && y < rows as f32;
        if inside && walls[y as usize * cols + x as usize] {
            return reached;
        }
        reached = step * k as f32;
    }
    shift
}

impl ScalarField {
    /// No walls (nothing blocks the field).
    pub(crate) fn clear_walls(&mut self) {
        self.walls.clear();
    }

    /// Every cell open, ready for this tick's walls (no allocation once warm).
    pub(crate) fn open_walls(&mut self) {
        self.walls.clear();
        self.walls.resize(self.values.len(), false);
    }

    /// Marks as walls the cells within `area` whose centre `covers(centre, reach)` says a shape
    /// covers, `reach` being half a cell: a shape thinner than a cell still blocks a row.
    pub(crate) fn wall_in(&mut self, area: Rect, covers: impl Fn(Vec2, f32) -> bool) {
        let g = self.geometry;
        let cell = Vec2::new(g.cell_size, g.cell_height);
        let reach = 0.5 * cell.min_element();
        let lo = ((area.min - g.origin) * g.inv_cell - 0.5).floor();
        let hi = ((area.max - g.origin) * g.inv_cell + 0.5).ceil();
        let x = lo.x.max(0.0) as usize..(hi.x.min(g.cols as f32).max(0.0) as usize);
        let y = lo.y.max(0.0) as usize..(hi.y.min(g.rows as f32).max(0.0) as usize);
        let cols = g.cols as usize;
        for row in y {
            for col in x.clone() {
                let centre = g.origin + (Vec2::new(col as f32, row as f32) + 0.5) * cell;
                if covers(centre, reach) {
                    self.walls[row * cols + col] = true;
                }
            }
        }
    }
}
