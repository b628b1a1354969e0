//! The force pass's particles in an order that does not move: copied from the pools, sorted into
//! a grid of the pass's own (a cell as wide as the largest force radius), by cell, then by
//! system, then by spawn rank. Whatever order the detection method left the pools in, the pass
//! sees the same particles in the same order, and so sums every neighbour in the same order.

use bevy::prelude::*;

use super::pairs::Pairs;
use crate::math::CellGeometry;
use crate::math::counting::sort_by_cell;
use crate::sim::ParticlePool;

/// The pass's particles and neighbours, kept between ticks (no allocation once warm).
#[derive(Debug, Default)]
pub(crate) struct Bodies {
    /// Positions, in canonical order.
    pub pos: Vec<Vec2>,
    /// Velocities, in canonical order.
    pub vel: Vec<Vec2>,
    /// Radii (half the sizes), in canonical order.
    pub radius: Vec<f32>,
    /// The system (its place among those taking part) of each.
    pub sys: Vec<u16>,
    /// Where each came from: its system (among those taking part) and its pool index.
    pub back: Vec<(u16, u32)>,
    /// `rows[i * stride]`: particle `i`'s neighbour count, then its neighbours' indices.
    pub rows: Vec<u32>,
    /// `1 +` the most neighbours a particle keeps.
    pub stride: usize,
    geometry: CellGeometry,
    start: Vec<u32>,
    order: Vec<u32>,
    cell: Vec<u32>,
    key: Vec<u64>,
    sorted_key: Vec<u64>,
    in_pos: Vec<Vec2>,
    in_vel: Vec<Vec2>,
    in_radius: Vec<f32>,
    in_back: Vec<(u16, u32)>,
}

/// The cells a particle searches, its own first, then the four sides, then the corners.
const AROUND: [(i32, i32); 9] = [
    (0, 0),
    (-1, 0),
    (1, 0),
    (0, -1),
    (0, 1),
    (-1, -1),
    (1, -1),
    (-1, 1),
    (1, 1),
];

impl Bodies {
    /// Empties the copy for a new tick.
    pub fn begin(&mut self) {
        self.in_pos.clear();
        self.in_vel.clear();
        self.in_radius.clear();
        self.in_back.clear();
        self.key.clear();
    }

    /// Copies `pool`'s particles in, as the `s`-th system taking part, each moved by `shift`.
    pub fn add(&mut self, s: u16, pool: &ParticlePool, shift: Vec2) {
        if shift == Vec2::ZERO {
            self.in_pos.extend_from_slice(pool.positions());
        } else {
            self.in_pos
                .extend(pool.positions().iter().map(|&p| p + shift));
        }
        self.in_vel.extend_from_slice(pool.velocities());
        self.in_radius.extend(pool.sizes().iter().map(|s| 0.5 * s));
        let n = pool.len() as u32;
        self.in_back.extend((0..n).map(|i| (s, i)));
        let high = (s as u64) << 32;
        self.key
            .extend((0..pool.len()).map(|i| high | pool.spawn_rank(i) as u64));
    }

    /// How many particles take part.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Sorts the copy into canonical order over `bounds` with cells at least `h` wide.
    pub fn sort(&mut self, bounds: Rect, h: f32) {
        let mut cell = h;
        self.geometry = loop {
            if let Some(g) = CellGeometry::try_new(bounds, cell) {
                break g;
            }
            cell *= 2.0;
        };
        let g = self.geometry;
        self.cell.clear();
        self.cell.extend(self.in_pos.iter().map(|&p| g.key(p)));
        sort_by_cell(&self.cell, g.cells(), &mut self.start, &mut self.order);
        for c in 0..g.cells() {
            let (a, b) = (self.start[c] as usize, self.start[c + 1] as usize);
            if b - a > 1 {
                let key = &self.key;
                self.order[a..b].sort_unstable_by_key(|&i| key[i as usize]);
            }
        }
        let order = &self.order;
        self.pos.clear();
        self.pos
            .extend(order.iter().map(|&i| self.in_pos[i as usize]));
        self.vel.clear();
        self.vel
            .extend(order.iter().map(|&i| self.in_vel[i as usize]));
        self.radius.clear();
        self.radius
            .extend(order.iter().map(|&i| self.in_radius[i as usize]));
        self.back.clear();
        self.back
            .extend(order.iter().map(|&i| self.in_back[i as usize]));
        self.sys.clear();
        self.sys.extend(self.back.iter().map(|b| b.0));
    }

    /// How many particles were copied in (before the sort).
    pub fn copied(&self) -> usize {
        self.in_pos.len()
    }

    /// The particles the next [`sort`](Self::sort) orders (as copied in, or as
    /// [`unsort`](Self::unsort) left them): positions, velocities, and where each came from
    /// (its system first).
    pub fn inputs_mut(&mut self) -> (&mut [Vec2], &mut [Vec2], &[(u16, u32)]) {
        (&mut self.in_pos, &mut self.in_vel, &self.in_back)
    }

    /// Makes the sorted particles the input of the next [`sort`](Self::sort) (a substep moves
    /// them and sorts them again): each keeps its system and spawn rank, so the next order is
    /// as canonical as the first.
    pub fn unsort(&mut self) {
        core::mem::swap(&mut self.in_pos, &mut self.pos);
        core::mem::swap(&mut self.in_vel, &mut self.vel);
        core::mem::swap(&mut self.in_radius, &mut self.radius);
        core::mem::swap(&mut self.in_back, &mut self.back);
        self.sorted_key.clear();
        let key = &self.key;
        self.sorted_key
            .extend(self.order.iter().map(|&i| key[i as usize]));
        core::mem::swap(&mut self.key, &mut self.sorted_key);
    }

    /// Lists every particle's neighbours (those of a system it has a rule with, within the
    /// rule's radius), at most `max` each in the order of [`AROUND`] and of the cells; returns
    /// how many particles had more, and how many neighbours were listed in all.
    pub fn find_neighbours(&mut self, pairs: &Pairs, max: usize) -> (u64, u64) {
        use core::sync::atomic::{AtomicU64, Ordering::Relaxed};
        self.stride = max + 1;
        let n = self.len();
        self.rows.resize(n * self.stride, 0);
        let (pos, sys, start, g) = (&self.pos, &self.sys, &self.start, self.geometry);
        let stride = self.stride;
        let (capped, listed) = (AtomicU64::new(0), AtomicU64::new(0));
        let piece = super::solve::piece(n);
        crate::math::par::for_rows_mut_by(&mut self.rows, stride, piece, |first, rows| {
            let (mut over, mut count) = (0, 0);
            for (k, row) in rows.chunks_exact_mut(stride).enumerate() {
                over += row_of(first + k, pos, sys, start, &g, pairs, row) as u64;
                count += row[0] as u64;
            }
            capped.fetch_add(over, Relaxed);
            listed.fetch_add(count, Relaxed);
        });
        (capped.into_inner(), listed.into_inner())
    }

    /// Particle `i`'s neighbours.
    #[inline(always)]
    pub fn neighbours(&self, i: usize) -> &[u32] {
        let row = &self.rows[i * self.stride..(i + 1) * self.stride];
        &row[1..1 + row[0] as usize]
    }

    /// Bytes kept.
    pub fn bytes(&self) -> usize {
        let v2 = core::mem::size_of::<Vec2>();
        v2 * (self.pos.capacity()
            + self.vel.capacity()
            + self.in_pos.capacity()
            + self.in_vel.capacity())
            + 2 * self.sys.capacity()
            + 4 * (self.radius.capacity() + self.in_radius.capacity())
            + 8 * (self.back.capacity() + self.in_back.capacity())
            + 8 * (self.key.capacity() + self.sorted_key.capacity())
            + 4 * (self.rows.capacity()
                + self.start.capacity()
                + self.order.capacity()
                + self.cell.capacity())
    }
}

/// Fills `row` with particle `i`'s neighbours; returns whether it had more than fit.
fn row_of(
    i: usize,
    pos: &[Vec2],
    sys: &[u16],
    start: &[u32],
    g: &CellGeometry,
    pairs: &Pairs,
    row: &mut [u32],
) -> bool {
    let (p, si) = (pos[i], sys[i]);
    let c = g.xy(p);
    let (cols, rows) = (g.cols as i32, g.rows as i32);
    let max = row.len() - 1;
    let mut count = 0;
    for (dx, dy) in AROUND {
        let (x, y) = (c.x as i32 + dx, c.y as i32 + dy);
        if x < 0 || y < 0 || x >= cols || y >= rows {
            continue;
        }
        let cell = (y * cols + x) as usize;
        for j in start[cell] as usize..start[cell + 1] as usize {
            if j == i {
                continue;
            }
            let Some(pair) = pairs.get(si, sys[j]) else {
                continue;
            };
            if pos[j].distance_squared(p) < pair.list * pair.list {
                if count == max {
                    row[0] = count as u32;
                    return true;
                }
                count += 1;
                row[count] = j as u32;
            }
        }
    }
    row[0] = count as u32;
    false
}
