//! Probability draws: which particles of a system fire, given each cell's probability.
//!
//! Every particle `i` in cell `keys[i]` fires when its counter draw `uniform(ids[i])` (keyed by
//! its spawn serial, so the result does not depend on the pool's order) is below `prob[cell]`. Counter-based draws make chunks independent, so large systems are drawn in
//! parallel with the same result. Draws are made a block at a time (a loop that vectorises, in
//! AVX2 where the CPU has it), then compared with each particle's cell probability (a gather).

use crate::math::par::{chunked_sum, ordered_chunks};
use crate::math::rng::CounterRng;

/// Particles per block of draws.
const BLOCK: usize = 256;

crate::math::simd::dispatch! {
    /// How many of the particles `start..` (cells `keys`) fire.
    fn count_fired(keys: &[u32], ids: &[u32], prob: &[f32], rng: &CounterRng) -> u64 {
        let mut d = [0f32; BLOCK];
        let mut fired = 0u64;
        for (keys, ids) in keys.chunks(BLOCK).zip(ids.chunks(BLOCK)) {
            let d = &mut d[..keys.len()];
            rng.uniforms(ids, d);
            let hits = keys
                .iter()
                .zip(d.iter())
                .map(|(&c, &u)| (u < prob[c as usize]) as u32);
            fired += hits.sum::<u32>() as u64;
        }
        fired
    }
}

crate::math::simd::dispatch! {
    /// Appends `(i, cell)` for every particle `i` of `start..` (cells `keys`, serials `ids`)
    /// that fires.
    fn list_fired(
        keys: &[u32],
        ids: &[u32],
        prob: &[f32],
        rng: &CounterRng,
        start: u32,
        out: &mut Vec<(u32, u32)>,
    ) {
        let mut d = [0f32; BLOCK];
        for (b, (keys, ids)) in keys.chunks(BLOCK).zip(ids.chunks(BLOCK)).enumerate() {
            let first = start + (b * BLOCK) as u32;
            let d = &mut d[..keys.len()];
            rng.uniforms(ids, d);
            for ((&c, &u), i) in keys.iter().zip(d.iter()).zip(first..) {
                if u < prob[c as usize] {
                    out.push((i, c));
                }
            }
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
