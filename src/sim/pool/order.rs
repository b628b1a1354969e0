//! The spawn order of a pool's particles, whatever order the pool is in: what the renderer
//! draws by, so that re-sorting the pools by cell never changes which particle is on top.

use super::ParticlePool;

/// Below this many particles the order is found by a comparison sort.
const SMALL: usize = 2048;

/// The direct placement is used while the ranks span at most this many slots per particle.
const SPAN_PER_PARTICLE: usize = 4;

/// Scratch of [`ParticlePool::spawn_order_into`], kept between frames so that nothing is
/// allocated once warm.
#[derive(Debug, Default, Clone)]
pub struct SpawnOrderScratch {
    /// A ribbon order's (strand, place in spawn order) pairs.
    pub(super) strands: Vec<(u64, u32)>,
    slots: Vec<u32>,
    pairs: Vec<u64>,
    tmp: Vec<u64>,
    counts: Vec<u32>,
}

impl ParticlePool {
    /// Writes into `order` the indices of the live particles in spawn order, oldest first (by
    /// [`spawn_rank`](Self::spawn_rank)), so that newer particles draw over older ones however
    /// the pool has been reordered.
    ///
    /// O(n): an ordered pool is detected in one pass; otherwise, since live ranks usually span
    /// few more values than there are particles, each index is placed directly at its rank in a
    /// table and the table compacted (a radix sort when the ranks are spread wider).
    pub fn spawn_order_into(&self, order: &mut Vec<u32>, scratch: &mut SpawnOrderScratch) {
        let n = self.len();
        order.clear();
        let (mut lo, mut hi, mut sorted, mut last) = (u32::MAX, 0u32, true, 0u32);
        for i in 0..n {
            let r = self.spawn_rank(i);
            (lo, hi) = (lo.min(r), hi.max(r));
            sorted &= r >= last;
            last = r;
        }
        if sorted {
            order.extend(0..n as u32);
        } else if n < SMALL {
            order.extend(0..n as u32);
            order.sort_unstable_by_key(|&i| self.spawn_rank(i as usize));
        } else if ((hi - lo) as usize) < SPAN_PER_PARTICLE * n {
            self.place_by_rank(lo, hi, order, &mut scratch.slots);
        } else {
            self.radix_by_rank(order, scratch);
        }
    }

    /// One slot per rank in `lo..=hi`: every index is written at its rank, then the filled
    /// slots are read in order.
    fn place_by_rank(&self, lo: u32, hi: u32, order: &mut Vec<u32>, slots: &mut Vec<u32>) {
        slots.clear();
        slots.resize((hi - lo) as usize + 1, u32::MAX);
        for i in 0..self.len() {
            slots[(self.spawn_rank(i) - lo) as usize] = i as u32;
        }
        order.extend(slots.iter().copied().filter(|&i| i != u32::MAX));
    }

    /// A three-pass radix sort of (rank, index) pairs by the rank's 11-bit digits.
    fn radix_by_rank(&self, order: &mut Vec<u32>, scratch: &mut SpawnOrderScratch) {
        let SpawnOrderScratch {
            pairs, tmp, counts, ..
        } = scratch;
        pairs.clear();
        pairs.extend((0..self.len()).map(|i| (self.spawn_rank(i) as u64) << 32 | i as u64));
        tmp.clear();
        tmp.resize(pairs.len(), 0);
        for shift in [32u32, 43, 54] {
            radix_pass(pairs, tmp, counts, shift);
            core::mem::swap(pairs, tmp);
        }
        order.extend(pairs.iter().map(|&p| p as u32));
    }
}

/// One stable counting pass: `src` ordered by bits `shift..shift + 11` into `dst`.
fn radix_pass(src: &[u64], dst: &mut [u64], counts: &mut Vec<u32>, shift: u32) {
    let digit = |p: u64| ((p >> shift) & 0x7ff) as usize;
    counts.clear();
    counts.resize(1 << 11, 0);
    for &p in src {
        counts[digit(p)] += 1;
    }
    let mut sum = 0;
    for c in counts.iter_mut() {
        (*c, sum) = (sum, sum + *c);
    }
    for &p in src {
        let d = digit(p);
        dst[counts[d] as usize] = p;
        counts[d] += 1;
    }
}

#[cfg(test)]
mod tests {
    use bevy::prelude::*;

    use super::SpawnOrderScratch;
    use crate::sim::{DeathCause, Particle, ParticlePool};

    fn particle(x: f32) -> Particle {
        Particle {
            position: Vec2::new(x, 0.0),
            velocity: Vec2::ZERO,
            size: 0.01,
            life: 1.0,
            lifetime: 1.0,
            color: [255; 4],
        }
    }

    #[test]
    fn the_spawn_order_survives_reordering_and_deaths() {
        // Small, direct placement (dense ranks), radix (ranks spread by many deaths).
        for (n, keep_every) in [(10usize, 1usize), (20_000, 1), (200_000, 50)] {
            let mut pool = ParticlePool::new(n);
            for k in 0..n {
                pool.spawn(particle(k as f32));
            }
            // Kill some by swap-remove (this reorders), then reverse the pool.
            let mut k = 0;
            while k < pool.len() {
                if k % 7 == 0 || k % keep_every != 0 {
                    pool.kill(k, DeathCause::Age);
                }
                k += 1;
            }
            let reversed: Vec<u32> = (0..pool.len() as u32).rev().collect();
            pool.permute(&reversed, &mut Default::default());
            let (mut order, mut scratch) = (Vec::new(), SpawnOrderScratch::default());
            pool.spawn_order_into(&mut order, &mut scratch);
            assert_eq!(order.len(), pool.len());
            let xs: Vec<f32> = order
                .iter()
                .map(|&i| pool.positions()[i as usize].x)
                .collect();
            assert!(xs.is_sorted(), "oldest first (n = {n}, every {keep_every})");
        }
    }
}
