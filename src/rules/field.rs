//! [`TriggerField`]: for a probabilistic trigger, the probability that a particle in each cell
//! fires this tick.
//!
//! Each pass is element by element over the cells' count arrays, written as zipped slices so
//! that it vectorises: a million-particle world has hundreds of thousands of cells, and a scalar
//! pass per cell cost as much as the draws themselves.

use bevy::prelude::*;

use super::rule::Kernel;
use super::rules::ResolvedRule;
use crate::detect::ParticleGrid;

/// Per-cell scratch of the probabilistic rules, kept between ticks.
#[derive(Default)]
pub(crate) struct TriggerField {
    /// The count of all systems in each cell.
    total: Vec<f32>,
    /// The weighted count of a rule's partners in each cell.
    partner: Vec<f32>,
    /// The trigger probability in each cell.
    pub prob: Vec<f32>,
}

/// `out[c] += w * count[c]`, where the counts are the differences of `starts`.
fn add_counts(out: &mut [f32], starts: &[u32], w: f32) {
    for ((o, &a), &b) in out.iter_mut().zip(starts).zip(&starts[1..]) {
        *o += w * (b - a) as f32;
    }
}

/// `a / b` capped at 1, or 0 where `b` is not positive.
#[inline(always)]
fn ratio(a: f32, b: f32) -> f32 {
    if b > 0.0 { (a / b).min(1.0) } else { 0.0 }
}

impl TriggerField {
    /// Counts every system in every cell; once a tick, before the rules.
    pub fn count_totals(&mut self, grid: &ParticleGrid) {
        self.total.clear();
        self.total.resize(grid.cells(), 0.0);
        for s in 0..grid.systems() {
            add_counts(&mut self.total, grid.starts(s), 1.0);
        }
    }

    /// `prob[c]` = the probability that a subject particle in cell `c` fires under `kernel`:
    /// `Σ_taps partner_weight · Σ_partners w · count / Σ_taps total_weight · total`, capped at 1.
    pub fn compute(&mut self, grid: &ParticleGrid, r: &ResolvedRule, kernel: &Kernel) {
        let cells = grid.cells();
        self.partner.clear();
        self.partner.resize(cells, 0.0);
        for &(p, w) in &r.partners {
            add_counts(&mut self.partner, grid.starts(p), w);
        }
        self.prob.clear();
        self.prob.resize(cells, 0.0);
        let (partner, total) = (&self.partner, &self.total);
        if let [t] = kernel.taps[..]
            && t.offset == IVec2::ZERO
        {
            // Own cell only: one element-wise pass.
            for ((pr, &pa), &to) in self.prob.iter_mut().zip(partner).zip(total) {
                *pr = ratio(t.partner_weight * pa, t.total_weight * to);
            }
            return;
        }
        let (cols, rows) = (grid.cols() as i32, grid.rows() as i32);
        for y in 0..rows {
            for x in 0..cols {
                let (mut num, mut den) = (0.0f32, 0.0f32);
                for t in &kernel.taps {
                    let (nx, ny) = (x + t.offset.x, y + t.offset.y);
                    if nx < 0 || ny < 0 || nx >= cols || ny >= rows {
                        continue;
                    }
                    let n = (ny * cols + nx) as usize;
                    num += t.partner_weight * partner[n];
                    den += t.total_weight * total[n];
                }
                self.prob[(y * cols + x) as usize] = ratio(num, den);
            }
        }
    }
}
