//! Probability draws: which particles of a system fire, given each cell's probability.
//!
//! Every particle `i` in cell `keys[i]` fires when its counter draw `uniform(i)` is below
//! `prob[cell]`. Counter-based draws make chunks independent, so large systems are drawn in
//! parallel with the same result. Draws are made a block at a time (a loop that vectorises, in
//! AVX2 where the CPU has it), then compared with each particle's cell probability (a gather).

use crate::math::rng::CounterRng;

/// Particles of a system per parallel chunk of probability draws.
const DRAW_CHUNK: usize = 32 * 1024;

/// Particles per block of draws.
const BLOCK: usize = 256;

crate::math::simd::dispatch! {
    /// How many of the particles `start..` (cells `keys`) fire.
    fn count_fired(keys: &[u32], prob: &[f32], rng: &CounterRng, start: u32) -> u64 {
        let mut d = [0f32; BLOCK];
        let mut fired = 0u64;
        for (b, keys) in keys.chunks(BLOCK).enumerate() {
            let d = &mut d[..keys.len()];
            rng.uniforms(start + (b * BLOCK) as u32, d);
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
    /// Appends `(i, p)` for every particle `i` of `start..` (cells `keys`) that fires, where
    /// `p` is its cell's probability.
    fn list_fired(
        keys: &[u32],
        prob: &[f32],
        rng: &CounterRng,
        start: u32,
        out: &mut Vec<(u32, f32)>,
    ) {
        let mut d = [0f32; BLOCK];
        for (b, keys) in keys.chunks(BLOCK).enumerate() {
            let first = start + (b * BLOCK) as u32;
            let d = &mut d[..keys.len()];
            rng.uniforms(first, d);
            for ((&c, &u), i) in keys.iter().zip(d.iter()).zip(first..) {
                let p = prob[c as usize];
                if u < p {
                    out.push((i, p));
                }
            }
        }
    }
}

/// The particles that fire, as `(i, p)` in index order, in `fired`; `parts` is per-chunk
/// scratch kept between ticks.
pub(crate) fn draw_triggers(
    keys: &[u32],
    prob: &[f32],
    rng: &CounterRng,
    fired: &mut Vec<(u32, f32)>,
    parts: &mut Vec<Vec<(u32, f32)>>,
) {
    fired.clear();
    if keys.len() < 2 * DRAW_CHUNK {
        list_fired(keys, prob, rng, 0, fired);
        return;
    }
    let chunks = keys.len().div_ceil(DRAW_CHUNK);
    parts.resize_with(chunks.max(parts.len()), Vec::new);
    bevy::tasks::ComputeTaskPool::get().scope(|scope| {
        for (c, (chunk, part)) in keys.chunks(DRAW_CHUNK).zip(parts.iter_mut()).enumerate() {
            scope.spawn(async move {
                part.clear();
                list_fired(chunk, prob, rng, (c * DRAW_CHUNK) as u32, part);
            });
        }
    });
    for part in parts.iter().take(chunks) {
        fired.extend_from_slice(part);
    }
}

/// How many particles [`draw_triggers`] would list.
pub(crate) fn count_triggers(keys: &[u32], prob: &[f32], rng: &CounterRng) -> u64 {
    if keys.len() < 2 * DRAW_CHUNK {
        return count_fired(keys, prob, rng, 0);
    }
    bevy::tasks::ComputeTaskPool::get()
        .scope(|scope| {
            for (c, chunk) in keys.chunks(DRAW_CHUNK).enumerate() {
                scope.spawn(async move { count_fired(chunk, prob, rng, (c * DRAW_CHUNK) as u32) });
            }
        })
        .into_iter()
        .sum()
}
