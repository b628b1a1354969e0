//! Seeded randomness. Two kinds, both derived from the one seed in [`IpsConfig`](crate::IpsConfig)
//! so that the same seed gives bit-identical state whatever the thread count or frame rate:
//!
//! - *streams* ([`stream_rng`]): a `rand` Xoshiro256++ generator per emitter (or per reaction
//!   spawn), seeded from the seed and a stable key;
//! - *counter draws* ([`CounterRng`]): one uniform number per (seed, tick, stream, particle) by
//!   hashing the counter, for per-particle probability tests. No state is carried, so any particle
//!   can be drawn in any order, on any thread, and the loop vectorises. `rand` has no
//!   counter-based generator; SplitMix64's finaliser is the standard mixing function for this.

use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;

/// SplitMix64's finaliser: a bijective 64-bit mix with full avalanche.
#[inline(always)]
pub const fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

/// Combines a seed with keys into a new 64-bit key.
#[inline]
pub const fn derive(seed: u64, a: u64, b: u64) -> u64 {
    mix64(mix64(seed ^ mix64(a.wrapping_add(GOLDEN))).wrapping_add(b.wrapping_mul(GOLDEN)))
}

/// A generator stream for `key` under `seed`.
pub fn stream_rng(seed: u64, a: u64, b: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(derive(seed, a, b))
}

/// Counter-based uniform draws for one (seed, tick, stream): `draw(i)` is a pure function of
/// those and the counter `i` (a particle's spawn serial, never its place in the pool).
///
/// A draw is 24 bits of a 32-bit integer hash (Wellons's `lowbias32`, a bijection with low bias)
/// of the index combined with the key; 32-bit arithmetic vectorises where 64-bit multiplies do
/// not, and 24 bits convert to `f32` exactly.
#[derive(Debug, Clone, Copy)]
pub struct CounterRng {
    mul: u32,
    xor: u32,
}

/// `2^24`: draws are 24-bit.
const DRAW_SCALE: f32 = (1u32 << 24) as f32;

impl CounterRng {
    /// Draws for `stream` (e.g. a rule and system pair) at `tick`.
    pub const fn new(seed: u64, tick: u64, stream: u64) -> Self {
        let key = derive(seed, tick, stream);
        Self {
            // An odd multiplier keeps `i -> i * mul ^ xor` a bijection of the index.
            mul: (key as u32) | 1,
            xor: (key >> 32) as u32,
        }
    }

    /// The multiplier and the mask of the index (`draw(i)` hashes `i * mul ^ xor`), for a
    /// shader that makes the same draws.
    #[cfg_attr(not(feature = "render"), allow(dead_code))]
    pub(crate) const fn parts(&self) -> (u32, u32) {
        (self.mul, self.xor)
    }

    /// A uniform integer in `0..2^24` for particle `i`.
    #[inline(always)]
    pub fn draw(&self, i: u32) -> u32 {
        lowbias32(i.wrapping_mul(self.mul) ^ self.xor) >> 8
    }

    /// A uniform `f32` in `[0, 1)` for particle `i`: `draw(i) / 2^24`, exact.
    #[inline(always)]
    pub fn uniform(&self, i: u32) -> f32 {
        self.draw(i) as f32 * (1.0 / DRAW_SCALE)
    }

    /// `out[k] = uniform(ids[k])`: a branch-free loop that vectorises.
    #[cfg(any(test, feature = "testing"))]
    #[inline(always)]
    pub fn uniforms(&self, ids: &[u32], out: &mut [f32]) {
        for (u, &i) in out.iter_mut().zip(ids) {
            *u = self.uniform(i);
        }
    }
}

/// Chris Wellons's `lowbias32` integer hash: a 32-bit bijection with full avalanche.
#[inline(always)]
pub(crate) const fn lowbias32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^ (x >> 16)
}
