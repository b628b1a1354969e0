//! Changing a pool's capacity at run time: checked, reserved up front, never losing a live
//! particle unless asked.

use super::{DeathCause, ParticlePool};
use crate::error::{IpsError, positive};

impl ParticlePool {
    /// Changes the capacity at run time without losing live particles.
    ///
    /// Growing reserves storage at once. Shrinking below the number alive keeps every live
    /// particle; the pool is then over capacity, refuses spawns (by its overflow policy) until
    /// enough have died, and releases the spare storage on a later call.
    ///
    /// A capacity that is zero, above [`MAX_CAPACITY`](Self::MAX_CAPACITY) or that the memory
    /// cannot hold is refused with an error and the pool is left as it was.
    pub fn set_capacity(&mut self, capacity: usize) -> Result<(), IpsError> {
        self.reserve_capacity(capacity)?;
        let keep = capacity.max(self.len());
        self.capacity = capacity;
        if self.position.capacity() > keep {
            self.shrink_storage(keep);
        }
        Ok(())
    }

    /// Checks `capacity` and reserves the storage it needs, without changing the capacity: after
    /// it succeeds, [`set_capacity`](Self::set_capacity) with the same value cannot fail (what
    /// a reload checks before it changes anything). The particles and counters are untouched
    /// either way.
    pub fn reserve_capacity(&mut self, capacity: usize) -> Result<(), IpsError> {
        positive("ParticlePool::capacity", capacity as f64)?;
        if capacity > Self::MAX_CAPACITY {
            return Err(IpsError::TooLarge {
                field: "ParticlePool::capacity",
                value: capacity as f64,
                max: Self::MAX_CAPACITY as f64,
            });
        }
        let keep = capacity.max(self.len());
        self.reserve_storage(keep)
            .map_err(|_| IpsError::OutOfMemory {
                field: "ParticlePool::capacity",
                value: capacity as f64,
                bytes: keep.saturating_mul(Self::BYTES_PER_PARTICLE) as f64,
            })
    }

    /// Kills the oldest particles (cause [`DeathCause::Replaced`]) until no more are alive than
    /// the capacity; returns how many died. After [`set_capacity`](Self::set_capacity) shrank
    /// the pool, this keeps the live particles that fit (the youngest), as a reloaded effect
    /// does.
    pub fn drop_over_capacity(&mut self) -> usize {
        let excess = self.len().saturating_sub(self.capacity);
        if excess == 0 {
            return 0;
        }
        // Oldest first (age, then spawn rank), as `oldest` orders them.
        let mut order: Vec<(f32, u32, usize)> = (0..self.len())
            .map(|i| (self.lifetime[i] - self.life[i], self.spawn_rank(i), i))
            .collect();
        order.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        let mut doomed: Vec<usize> = order[..excess].iter().map(|(.., i)| *i).collect();
        doomed.sort_unstable_by(|a, b| b.cmp(a));
        for i in doomed {
            self.kill(i, DeathCause::Replaced);
        }
        if self.position.capacity() > self.capacity {
            self.shrink_storage(self.capacity);
        }
        excess
    }

    /// Reserves room for `keep` particles in every array; on failure, releases what it took.
    fn reserve_storage(&mut self, keep: usize) -> Result<(), std::collections::TryReserveError> {
        let extra = keep - self.len();
        let result = (|| {
            self.id.try_reserve_exact(extra)?;
            self.position.try_reserve_exact(extra)?;
            self.velocity.try_reserve_exact(extra)?;
            self.size.try_reserve_exact(extra)?;
            self.life.try_reserve_exact(extra)?;
            self.lifetime.try_reserve_exact(extra)?;
            self.reserve_links(extra)?;
            self.color.try_reserve_exact(extra)
        })();
        if result.is_err() {
            self.shrink_storage(self.capacity.max(self.len()));
        }
        result
    }

    fn shrink_storage(&mut self, keep: usize) {
        self.id.shrink_to(keep);
        self.position.shrink_to(keep);
        self.velocity.shrink_to(keep);
        self.size.shrink_to(keep);
        self.life.shrink_to(keep);
        self.lifetime.shrink_to(keep);
        self.color.shrink_to(keep);
        self.cell_keys.keys.shrink_to(keep);
        self.shrink_links(keep);
    }
}
