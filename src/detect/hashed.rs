//! The spatial-hash method: exact, with cells sized by the particles, not by the user's grid.

use bevy::prelude::*;

use super::contact::{ContactSink, touching};

/// A hashed grid over one system whose cell side is the largest possible contact distance of the
/// pair being tested, so that every contact lies in the 3 × 3 cells around a particle and the
/// candidates per particle track the true neighbour density, however concentrated the system is
/// and whatever cell size the game configured. Buckets are a power of two ≥ 2N (memory O(N),
/// independent of the world's size); built by counting sort like the main grid.
#[derive(Debug, Default)]
pub struct HashedCells {
    start: Vec<u32>,
    items: Vec<u32>,
    pos: Vec<Vec2>,
    radius: Vec<f32>,
    bucket: Vec<u32>,
    mask: u32,
    inv_cell: f32,
}

#[inline(always)]
fn cell(p: Vec2, inv: f32) -> (i32, i32) {
    ((p.x * inv).floor() as i32, (p.y * inv).floor() as i32)
}

#[inline(always)]
fn hash(cx: i32, cy: i32, mask: u32) -> u32 {
    ((cx as u32).wrapping_mul(73_856_093) ^ (cy as u32).wrapping_mul(19_349_663)) & mask
}

impl HashedCells {
    /// Bytes held (for the memory report).
    pub fn bytes(&self) -> usize {
        4 * (self.start.capacity()
            + self.items.capacity()
            + self.radius.capacity()
            + self.bucket.capacity())
            + 8 * self.pos.capacity()
    }

    /// Builds the table over particles `pos`/`size` with cells of side `cell_size`.
    pub fn build(&mut self, pos: &[Vec2], size: &[f32], cell_size: f32) {
        let n = pos.len();
        let buckets = (2 * n.max(1)).next_power_of_two();
        self.mask = (buckets - 1) as u32;
        self.inv_cell = 1.0 / cell_size.max(1e-6);
        self.start.clear();
        self.start.resize(buckets + 1, 0);
        self.bucket.clear();
        let (inv, mask) = (self.inv_cell, self.mask);
        self.bucket.extend(pos.iter().map(|p| {
            let (x, y) = cell(*p, inv);
            hash(x, y, mask)
        }));
        for &h in &self.bucket {
            self.start[h as usize + 1] += 1;
        }
        let mut acc = 0;
        for v in self.start.iter_mut() {
            acc += *v;
            *v = acc;
        }
        self.items.clear();
        self.items.resize(n, 0);
        self.pos.clear();
        self.pos.resize(n, Vec2::ZERO);
        self.radius.clear();
        self.radius.resize(n, 0.0);
        // Scatter, using start[h] as the cursor and then restoring it by shifting.
        for (i, &h) in self.bucket.iter().enumerate() {
            let d = self.start[h as usize] as usize;
            self.items[d] = i as u32;
            self.pos[d] = pos[i];
            self.radius[d] = 0.5 * size[i];
            self.start[h as usize] += 1;
        }
        for h in (1..=buckets).rev() {
            self.start[h] = self.start[h - 1];
        }
        self.start[0] = 0;
    }

    /// Calls `f(j)` for every particle `j` of the table touching the circle at `p` with radius
    /// `r`; each `j` at most once.
    #[inline]
    pub fn query(&self, p: Vec2, r: f32, mut f: impl FnMut(u32)) {
        let (cx, cy) = cell(p, self.inv_cell);
        let mut seen = [u32::MAX; 9];
        let mut n = 0;
        for dy in -1..=1 {
            for dx in -1..=1 {
                let h = hash(cx.wrapping_add(dx), cy.wrapping_add(dy), self.mask);
                // Two neighbour cells can share a bucket: scan it once.
                if seen[..n].contains(&h) {
                    continue;
                }
                seen[n] = h;
                n += 1;
                let (a, b) = (
                    self.start[h as usize] as usize,
                    self.start[h as usize + 1] as usize,
                );
                for (t, (q, s)) in self.pos[a..b].iter().zip(&self.radius[a..b]).enumerate() {
                    if touching(p, r, *q, *s) {
                        f(self.items[a + t]);
                    }
                }
            }
        }
    }
}

/// Every contacting pair between particles `a` and `b` (positions, sizes), `same` for a system
/// against itself (each unordered pair once). The table is built over the larger side and the
/// smaller side queries it.
#[allow(clippy::too_many_arguments)]
pub fn hashed_contacts(
    table: &mut HashedCells,
    a_pos: &[Vec2],
    a_size: &[f32],
    b_pos: &[Vec2],
    b_size: &[f32],
    same: bool,
    out: &mut impl ContactSink,
) {
    if a_pos.is_empty() || b_pos.is_empty() {
        return;
    }
    let max = |s: &[f32]| s.iter().copied().fold(0.0f32, f32::max);
    // The largest contact distance, widened a little so that rounding in `p / cell` never puts
    // a touching pair two cells apart.
    let cell = 0.5 * (max(a_size) + max(b_size)) * (1.0 + 1e-4);
    if same {
        table.build(b_pos, b_size, cell);
        for (i, (p, s)) in a_pos.iter().zip(a_size).enumerate() {
            table.query(*p, 0.5 * s, |j| {
                if j as usize > i {
                    out.push(i as u32, j);
                }
            });
        }
        return;
    }
    if a_pos.len() <= b_pos.len() {
        table.build(b_pos, b_size, cell);
        for (i, (p, s)) in a_pos.iter().zip(a_size).enumerate() {
            table.query(*p, 0.5 * s, |j| out.push(i as u32, j));
        }
    } else {
        table.build(a_pos, a_size, cell);
        for (j, (p, s)) in b_pos.iter().zip(b_size).enumerate() {
            table.query(*p, 0.5 * s, |i| out.push(i, j as u32));
        }
    }
}
