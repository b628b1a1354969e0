//! [`TriggerField`]: for a probabilistic trigger, the probability that a particle in each cell
//! fires this tick.
//!
//! Each pass is element by element over the cells' count arrays, written as zipped slices so
//! that it vectorises: a million-particle world has hundreds of thousands of cells, and a scalar
//! pass per cell cost as much as the draws themselves. The own-cell kernel (the thesis's, and
//! the most common) is one pass over blocks of cells whose sums stay in L1, so it reads each
//! system's counts once and writes only the probabilities.

use bevy::prelude::*;

use super::Kernel;
use super::ranked::ResolvedRule;
use crate::detect::ParticleGrid;
use crate::math::par::for_chunks_mut;

/// Cells per block of the own-cell pass (a divisor of the parallel chunk).
const BLOCK: usize = 256;
const _: () = assert!(crate::math::par::CHUNK.is_multiple_of(BLOCK));

/// Per-cell scratch of the probabilistic rules, kept between ticks.
#[derive(Default)]
pub(crate) struct TriggerField {
    /// The count of all systems in each cell (for general kernels), and whether it is this tick's.
    total: Vec<f32>,
    total_ready: bool,
    /// The weighted count of a rule's partners in each cell.
    partner: Vec<f32>,
    /// The trigger probability in each cell (per tick, after [`per_tick`](Self::per_tick)).
    pub prob: Vec<f32>,
    /// The probability per reference tick in each cell, kept when `per_tick` changed `prob`.
    reference: Vec<f32>,
    /// Whether `reference` holds this rule's values.
    scaled: bool,
}

/// `out[c] += w * count[c]`, where the counts are the differences of `starts`.
#[inline(always)]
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

crate::math::simd::dispatch! {
    /// `prob[c] = pw · Σ w · count_partner(c) / tw · Σ count_system(c)`, capped at 1, block by
    /// block (AVX2 where the CPU has it).
    fn own_cell_pass(
        prob: &mut [f32],
        first: usize,
        grid: &ParticleGrid,
        partners: &[(usize, f32)],
        pw: f32,
        tw: f32,
    ) {
        for (b, out) in prob.chunks_mut(BLOCK).enumerate() {
            let (c0, len) = (first + b * BLOCK, out.len());
            let (mut pa, mut to) = ([0.0f32; BLOCK], [0.0f32; BLOCK]);
            let (pa, to) = (&mut pa[..len], &mut to[..len]);
            for &(p, w) in partners {
                add_counts(pa, &grid.starts(p)[c0..=c0 + len], w);
            }
            for s in 0..grid.systems() {
                add_counts(to, &grid.starts(s)[c0..=c0 + len], 1.0);
            }
            for ((o, &a), &t) in out.iter_mut().zip(pa.iter()).zip(to.iter()) {
                *o = ratio(pw * a, tw * t);
            }
        }
    }
}

impl TriggerField {
    /// Bytes held.
    pub(crate) fn bytes(&self) -> usize {
        4 * (self.total.capacity()
            + self.partner.capacity()
            + self.prob.capacity()
            + self.reference.capacity())
    }

    /// Turns the probabilities per reference tick into probabilities per tick of a step that
    /// spans `ticks` reference ticks: `1 − (1 − P)^ticks`. Exactly `P` when `ticks` is 1.
    pub fn per_tick(&mut self, ticks: f32) {
        self.scaled = ticks != 1.0;
        if !self.scaled {
            return;
        }
        self.reference.clear();
        self.reference.extend_from_slice(&self.prob);
        for p in &mut self.prob {
            *p = 1.0 - (1.0 - *p).powf(ticks);
        }
    }

    /// The probability per reference tick in `cell` (what [`LifeLoss::ProbabilityTimesLifetime`]
    /// reads).
    ///
    /// [`LifeLoss::ProbabilityTimesLifetime`]: super::LifeLoss::ProbabilityTimesLifetime
    pub fn reference(&self, cell: u32) -> f32 {
        let values = if self.scaled {
            &self.reference
        } else {
            &self.prob
        };
        values[cell as usize]
    }

    /// Starts a tick: the totals are counted again when a general kernel first needs them.
    pub fn new_tick(&mut self) {
        self.total_ready = false;
    }

    /// Counts every system in every cell, once a tick.
    fn count_totals(&mut self, grid: &ParticleGrid) {
        if self.total_ready {
            return;
        }
        self.total.clear();
        self.total.resize(grid.cells(), 0.0);
        for s in 0..grid.systems() {
            add_counts(&mut self.total, grid.starts(s), 1.0);
        }
        self.total_ready = true;
    }

    /// The own-cell kernel in one blocked pass: partner and total sums of a block of cells in
    /// stack arrays, then the probabilities. The same sums, in the same order, as the general
    /// path.
    fn own_cell(&mut self, grid: &ParticleGrid, r: &ResolvedRule, pw: f32, tw: f32) {
        self.prob.clear();
        self.prob.resize(grid.cells(), 0.0);
        // Chunks of cells on the compute pool (a chunk is a whole number of blocks).
        for_chunks_mut(&mut self.prob, |first, out| {
            own_cell_pass(out, first, grid, &r.partners, pw, tw);
        });
    }

    /// `prob[c]` = the probability that a subject particle in cell `c` fires under `kernel`:
    /// `Σ_taps partner_weight · Σ_partners w · count / Σ_taps total_weight · total`, capped at 1.
    pub fn compute(&mut self, grid: &ParticleGrid, r: &ResolvedRule, kernel: &Kernel) {
        if let [t] = kernel.taps[..]
            && t.offset == IVec2::ZERO
        {
            self.own_cell(grid, r, t.partner_weight, t.total_weight);
            return;
        }
        self.count_totals(grid);
        let cells = grid.cells();
        self.partner.clear();
        self.partner.resize(cells, 0.0);
        for &(p, w) in &r.partners {
            add_counts(&mut self.partner, grid.starts(p), w);
        }
        self.prob.clear();
        self.prob.resize(cells, 0.0);
        let (partner, total) = (&self.partner, &self.total);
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
