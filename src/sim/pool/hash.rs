//! The pool's exact state as a hash, in an order-free sum over its particles.

use super::ParticlePool;

impl ParticlePool {
    /// Feeds the pool's exact state into `hasher` (for the state hash): every live particle's
    /// bits together with its serial, combined so that the pool's order does not matter, then
    /// the spawn counter and the counters.
    pub fn hash_into(&self, hasher: &mut impl core::hash::Hasher) {
        use core::hash::{BuildHasher, Hasher as _};
        hasher.write_usize(self.len());
        let mut sum = 0u64;
        for i in 0..self.len() {
            let mut h = bevy::platform::hash::FixedHasher.build_hasher();
            h.write_u32(self.id[i]);
            for v in [self.position[i], self.velocity[i]] {
                h.write_u32(v.x.to_bits());
                h.write_u32(v.y.to_bits());
            }
            for f in [self.size[i], self.life[i], self.lifetime[i]] {
                h.write_u32(f.to_bits());
            }
            h.write_u32(u32::from_le_bytes(self.color[i]));
            sum = sum.wrapping_add(crate::math::rng::mix64(h.finish()));
        }
        hasher.write_u64(sum);
        hasher.write_u32(self.next_id);
        let c = &self.counters;
        hasher.write_u64(c.spawned);
        for d in c.died {
            hasher.write_u64(d);
        }
        hasher.write_u64(c.dropped);
        hasher.write_u64(c.rejected);
    }
}
