//! Probability draws: which particles of a system fire, given each cell's probability.
//!
//! Every particle `i` in cell `keys[i]` fires when its counter draw `uniform(ids[i])` (keyed by
//! its spawn serial, so the result does not depend on the pool's order) is below `prob[cell]`.
//! Counter-based draws make chunks independent, so large systems are drawn in parallel with the
//! same result. The draw, the gather of the cell's probability and the comparison are one
//! branch-free loop over a block of particles (it vectorises; the gather only with AVX-512).

use crate::math::par::{chunked_sum, ordered_chunks};
use crate::math::rng::CounterRng;

/// Particles per block of draws.
const BLOCK: usize = 256;

crate::math::simd::dispatch! {
    /// How many of the particles `start..` (cells `keys`) fire: one fused, branch-free pass
    /// (the draw, the cell's probability and the comparison per particle), which vectorises
    /// with a gather of the probabilities.
    fn count_fired(keys: &[u32], ids: &[u32], prob: &[f32], rng: &CounterRng) -> u64 {
        let Some(last) = prob.len().checked_sub(1) else {
            return 0;
        };
        let mut fired = 0u64;
        for (keys, ids) in keys.chunks(BLOCK).zip(ids.chunks(BLOCK)) {
            // A key is always a cell of the grid; the clamp only lets the compiler drop the
            // bounds check, so that the gather vectorises.
            let hits = keys
                .iter()
                .zip(ids)
                .map(|(&c, &i)| (rng.uniform(i) < prob[(c as usize).min(last)]) as u32);
            fired += hits.sum::<u32>() as u64;
        }
        fired
    }
}

crate::math::simd::dispatch! {
    /// Appends `(i, cell)` for every particle `i` of `start..` (cells `keys`, serials `ids`)
    /// that fires: a block's outcomes in one fused pass as in [`count_fired`], then its firing
    /// particles written without a branch on the outcome.
    fn list_fired(
        keys: &[u32],
        ids: &[u32],
        prob: &[f32],
        rng: &CounterRng,
        start: u32,
        out: &mut Vec<(u32, u32)>,
    ) {
        let Some(last) = prob.len().checked_sub(1) else {
            return;
        };
        let (mut hit, mut fired) = ([0u32; BLOCK], [(0u32, 0u32); BLOCK]);
        for (b, (keys, ids)) in keys.chunks(BLOCK).zip(ids.chunks(BLOCK)).enumerate() {
            let first = start + (b * BLOCK) as u32;
            let hit = &mut hit[..keys.len()];
            for ((h, &c), &i) in hit.iter_mut().zip(keys).zip(ids) {
                *h = (rng.uniform(i) < prob[(c as usize).min(last)]) as u32;
            }
            let mut len = 0;
            for ((&h, &c), i) in hit.iter().zip(keys).zip(first..) {
                fired[len] = (i, c);
                len += h as usize;
            }
            out.extend_from_slice(&fired[..len]);
        }
    }
}

/// The particles that fire, as `(i, cell)` in index order, in `fired`; `parts` is per-chunk
/// scratch kept between ticks.
pub(crate) fn draw_triggers(
    keys: &[u32],
    ids: &[u32],
    prob: &[f32],
    rng: &CounterRng,
    fired: &mut Vec<(u32, u32)>,
    parts: &mut Vec<Vec<(u32, u32)>>,
) {
    fired.clear();
    ordered_chunks(keys.len(), fired, parts, |r, part| {
        let (k, i) = (&keys[r.clone()], &ids[r.clone()]);
        list_fired(k, i, prob, rng, r.start as u32, part);
    });
}

/// How many particles [`draw_triggers`] would list.
pub(crate) fn count_triggers(keys: &[u32], ids: &[u32], prob: &[f32], rng: &CounterRng) -> u64 {
    chunked_sum(keys.len(), |r| {
        count_fired(&keys[r.clone()], &ids[r.clone()], prob, rng)
    })
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};

    use super::{count_triggers, draw_triggers};
    use crate::math::rng::CounterRng;

    /// The fused counting pass and the listing pass give the particles the definition gives:
    /// `uniform(id) < prob[cell]`, on the wide loops and the baseline alike.
    #[test]
    fn counting_and_listing_agree_with_the_definition() {
        let mut r = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(9);
        let cells = 1000;
        let prob: Vec<f32> = (0..cells).map(|_| r.random_range(0.0..1.0)).collect();
        let n = 100_003;
        let keys: Vec<u32> = (0..n).map(|_| r.random_range(0..cells as u32)).collect();
        let ids: Vec<u32> = (0..n as u32).map(|i| i * 7 + 3).collect();
        let rng = CounterRng::new(1, 2, 3);
        let expected: Vec<(u32, u32)> = (0..n)
            .filter(|&i| rng.uniform(ids[i]) < prob[keys[i] as usize])
            .map(|i| (i as u32, keys[i]))
            .collect();
        for baseline in [false, true] {
            let exec = crate::math::Execution {
                baseline_simd: baseline,
                ..Default::default()
            };
            let (mut fired, mut parts) = (Vec::new(), Vec::new());
            let counted = exec.scope(|| {
                draw_triggers(&keys, &ids, &prob, &rng, &mut fired, &mut parts);
                count_triggers(&keys, &ids, &prob, &rng)
            });
            assert_eq!(fired, expected, "baseline {baseline}");
            assert_eq!(counted as usize, expected.len(), "baseline {baseline}");
        }
        assert_eq!(
            count_triggers(&keys, &ids, &[], &rng),
            0,
            "no cells, no draws"
        );
    }
}
