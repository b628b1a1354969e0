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

/// Counter-based uniform draws for one (seed, tick, stream): `uniform(i)` is a pure function of
/// those and `i`.
#[derive(Debug, Clone, Copy)]
pub struct CounterRng {
    key: u64,
}

impl CounterRng {
    /// Draws for `stream` (e.g. a rule and system pair) at `tick`.
    pub const fn new(seed: u64, tick: u64, stream: u64) -> Self {
        Self {
            key: derive(seed, tick, stream),
        }
    }

    /// A uniform `f32` in `[0, 1)` for counter `i` (24 random bits).
    #[inline(always)]
    pub fn uniform(&self, i: u64) -> f32 {
        let h = mix64(self.key ^ i.wrapping_mul(GOLDEN));
        (h >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
    }

    /// 64 random bits for counter `i`.
    #[inline(always)]
    pub fn bits(&self, i: u64) -> u64 {
        mix64(self.key ^ i.wrapping_mul(GOLDEN))
    }
}
