//! [`ParticlePool`]: the fixed-capacity, structure-of-arrays store of one particle system.

use bevy::prelude::*;

mod reorder;
mod types;

pub(crate) use reorder::PoolScratch;
#[cfg(test)]
pub(crate) use reorder::max_of;
pub use types::{DeathCause, OverflowPolicy, Particle, PoolCounters, SpawnResult};

use super::cells::CellKeys;
use crate::error::{IpsError, positive};

/// The particles of one particle system: fixed capacity, structure of arrays, alive particles
/// dense in `0..len()`.
///
/// Spawning writes at `len()` (O(1)); [`kill`](Self::kill) swap-removes (O(1)); bulk deaths in the
/// integrator use an order-keeping compaction, which keeps neighbours in memory near each other and
/// makes the grid's sort close to sequential. Storage is reserved for `capacity` particles up front
/// and never reallocated by spawning. 32 bytes a particle.
#[derive(Component, Debug, Clone)]
pub struct ParticlePool {
    capacity: usize,
    overflow: OverflowPolicy,
    pub(crate) position: Vec<Vec2>,
    pub(crate) velocity: Vec<Vec2>,
    pub(crate) size: Vec<f32>,
    pub(crate) life: Vec<f32>,
    pub(crate) lifetime: Vec<f32>,
    pub(crate) color: Vec<[u8; 4]>,
    pub(crate) counters: PoolCounters,
    /// Cell keys written by the integrator for the grid (not particle state).
    pub(crate) cell_keys: CellKeys,
    /// At least the largest size alive (see [`size_bound`](Self::size_bound)).
    size_bound: f32,
}

impl Default for ParticlePool {
    fn default() -> Self {
        Self::new(1024)
    }
}

impl ParticlePool {
    /// Bytes of storage per particle slot.
    pub const BYTES_PER_PARTICLE: usize = 8 + 8 + 4 + 4 + 4 + 4;

    /// A pool for up to `capacity` particles that drops new particles when full.
    ///
    /// # Panics
    /// If `capacity` is zero (see [`try_new`](Self::try_new)).
    pub fn new(capacity: usize) -> Self {
        Self::try_new(capacity, OverflowPolicy::DropNew).unwrap_or_else(|e| panic!("{e}"))
    }

    /// A pool for up to `capacity` particles, or an error if `capacity` is zero.
    pub fn try_new(capacity: usize, overflow: OverflowPolicy) -> Result<Self, IpsError> {
        positive("ParticlePool::capacity", capacity as f64)?;
        Ok(Self {
            capacity,
            overflow,
            position: Vec::with_capacity(capacity),
            velocity: Vec::with_capacity(capacity),
            size: Vec::with_capacity(capacity),
            life: Vec::with_capacity(capacity),
            lifetime: Vec::with_capacity(capacity),
            color: Vec::with_capacity(capacity),
            counters: PoolCounters::default(),
            cell_keys: CellKeys::default(),
            size_bound: 0.0,
        })
    }

    /// Sets the overflow policy (builder style).
    pub fn with_overflow(mut self, overflow: OverflowPolicy) -> Self {
        self.overflow = overflow;
        self
    }

    /// The overflow policy.
    pub fn overflow(&self) -> OverflowPolicy {
        self.overflow
    }

    /// Changes the overflow policy.
    pub fn set_overflow(&mut self, overflow: OverflowPolicy) {
        self.overflow = overflow;
    }

    /// The most particles the pool holds.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Changes the capacity at run time without losing live particles.
    ///
    /// Growing reserves storage at once. Shrinking below the number alive keeps every live
    /// particle; the pool is then over capacity, refuses spawns (by its overflow policy) until
    /// enough have died, and releases the spare storage on a later call.
    pub fn set_capacity(&mut self, capacity: usize) -> Result<(), IpsError> {
        positive("ParticlePool::capacity", capacity as f64)?;
        self.capacity = capacity;
        let keep = capacity.max(self.len());
        let extra = keep - self.len();
        self.position.reserve_exact(extra);
        self.velocity.reserve_exact(extra);
        self.size.reserve_exact(extra);
        self.life.reserve_exact(extra);
        self.lifetime.reserve_exact(extra);
        self.color.reserve_exact(extra);
        if self.position.capacity() > keep {
            self.shrink_storage(keep);
        }
        Ok(())
    }

    fn shrink_storage(&mut self, keep: usize) {
        self.position.shrink_to(keep);
        self.velocity.shrink_to(keep);
        self.size.shrink_to(keep);
        self.life.shrink_to(keep);
        self.lifetime.shrink_to(keep);
        self.color.shrink_to(keep);
        self.cell_keys.keys.shrink_to(keep);
    }

    /// Bytes of storage the pool holds: its reserved slots and the cell keys it carries to the
    /// grid.
    pub fn storage_bytes(&self) -> usize {
        8 * (self.position.capacity() + self.velocity.capacity())
            + 4 * (self.size.capacity()
                + self.life.capacity()
                + self.lifetime.capacity()
                + self.color.capacity()
                + self.cell_keys.keys.capacity())
    }

    /// Number of live particles.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// Whether no particle is alive.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Whether a new particle would overflow.
    pub fn is_full(&self) -> bool {
        self.len() >= self.capacity
    }

    /// Running totals (spawned, died by cause, dropped).
    pub fn counters(&self) -> &PoolCounters {
        &self.counters
    }

    /// Centres of the live particles.
    pub fn positions(&self) -> &[Vec2] {
        &self.position
    }

    /// Centres of the live particles, writable (e.g. for a user rule that pushes particles).
    pub fn positions_mut(&mut self) -> &mut [Vec2] {
        self.cell_keys.geometry = None;
        &mut self.position
    }

    /// Velocities of the live particles.
    pub fn velocities(&self) -> &[Vec2] {
        &self.velocity
    }

    /// Velocities of the live particles, writable (e.g. for a user rule that exchanges momentum).
    pub fn velocities_mut(&mut self) -> &mut [Vec2] {
        &mut self.velocity
    }

    /// Sizes (square side; contact radius is half of it).
    pub fn sizes(&self) -> &[f32] {
        &self.size
    }

    /// Remaining life in seconds.
    pub fn lives(&self) -> &[f32] {
        &self.life
    }

    /// Remaining life, writable (e.g. for a rule that makes particles lose life).
    pub fn lives_mut(&mut self) -> &mut [f32] {
        &mut self.life
    }

    /// Total lifetimes in seconds.
    pub fn lifetimes(&self) -> &[f32] {
        &self.lifetime
    }

    /// Base colours (sRGB, 8 bits a channel).
    pub fn colors(&self) -> &[[u8; 4]] {
        &self.color
    }

    /// The largest particle size alive (0 when empty). Used by the grid to know how far a contact
    /// can reach.
    pub fn max_size(&self) -> f32 {
        self.size.iter().copied().fold(0.0, f32::max)
    }

    /// An upper bound of the sizes alive, kept without a scan: every spawn raises it, and it is
    /// made exact again whenever the pool is reordered (the grid does so at least every few ticks)
    /// or emptied. Contact searches only need a bound; [`max_size`](Self::max_size) is exact.
    pub fn size_bound(&self) -> f32 {
        self.size_bound
    }

    /// Opacity of particle `i`: remaining life over lifetime, in `0..=1`.
    pub fn opacity(&self, i: usize) -> f32 {
        (self.life[i] / self.lifetime[i]).clamp(0.0, 1.0)
    }

    /// Particle `i`, or `None` past the live range.
    pub fn get(&self, i: usize) -> Option<Particle> {
        (i < self.len()).then(|| Particle {
            position: self.position[i],
            velocity: self.velocity[i],
            size: self.size[i],
            life: self.life[i],
            lifetime: self.lifetime[i],
            color: self.color[i],
        })
    }

    /// Adds a particle, following the overflow policy when the pool is full.
    ///
    /// A particle with a non-finite position or velocity, or a lifetime that is not positive, is
    /// rejected and counted in [`PoolCounters::rejected`].
    pub fn spawn(&mut self, p: Particle) -> SpawnResult {
        if !(p.position.is_finite()
            && p.velocity.is_finite()
            && p.size.is_finite()
            && p.size >= 0.0
            && p.lifetime.is_finite()
            && p.lifetime > 0.0
            && p.life.is_finite())
        {
            self.counters.rejected += 1;
            return SpawnResult::Rejected;
        }
        self.cell_keys.geometry = None;
        if !self.is_full() {
            self.size_bound = self.size_bound.max(p.size);
            let i = self.len();
            self.position.push(p.position);
            self.velocity.push(p.velocity);
            self.size.push(p.size);
            self.life.push(p.life);
            self.lifetime.push(p.lifetime);
            self.color.push(p.color);
            self.counters.spawned += 1;
            return SpawnResult::Spawned(i);
        }
        match self.overflow {
            OverflowPolicy::DropNew => {
                self.counters.dropped += 1;
                SpawnResult::Dropped
            }
            OverflowPolicy::ReplaceOldest => {
                let Some(i) = self.oldest() else {
                    self.counters.dropped += 1;
                    return SpawnResult::Dropped;
                };
                self.write(i, &p);
                self.counters.died[DeathCause::Replaced.index()] += 1;
                self.counters.spawned += 1;
                SpawnResult::Replaced(i)
            }
        }
    }

    /// Index of the particle with the largest age (`lifetime - life`); ties go to the lower index.
    pub fn oldest(&self) -> Option<usize> {
        let mut best: Option<(usize, f32)> = None;
        for (i, (l, t)) in self.life.iter().zip(&self.lifetime).enumerate() {
            let age = t - l;
            if best.is_none_or(|(_, a)| age > a) {
                best = Some((i, age));
            }
        }
        best.map(|(i, _)| i)
    }

    fn write(&mut self, i: usize, p: &Particle) {
        self.cell_keys.geometry = None;
        self.size_bound = self.size_bound.max(p.size);
        self.position[i] = p.position;
        self.velocity[i] = p.velocity;
        self.size[i] = p.size;
        self.life[i] = p.life;
        self.lifetime[i] = p.lifetime;
        self.color[i] = p.color;
    }

    /// Kills particle `i` by swap-remove (O(1)): the last live particle moves to `i`.
    ///
    /// # Panics
    /// If `i >= len()`.
    pub fn kill(&mut self, i: usize, cause: DeathCause) {
        assert!(
            i < self.len(),
            "ParticlePool::kill: index {i} out of {} live",
            self.len()
        );
        self.cell_keys.geometry = None;
        self.position.swap_remove(i);
        self.velocity.swap_remove(i);
        self.size.swap_remove(i);
        self.life.swap_remove(i);
        self.lifetime.swap_remove(i);
        self.color.swap_remove(i);
        self.counters.died[cause.index()] += 1;
    }

    /// Removes every particle without counting deaths, and resets the counters: a fresh start.
    pub fn reset(&mut self) {
        self.truncate(0);
        self.counters = PoolCounters::default();
    }

    /// Feeds every live particle's exact bits into `hasher` (for the state hash).
    pub fn hash_into(&self, hasher: &mut impl core::hash::Hasher) {
        hasher.write_usize(self.len());
        for v in self.position.iter().chain(&self.velocity) {
            hasher.write_u32(v.x.to_bits());
            hasher.write_u32(v.y.to_bits());
        }
        for f in self.size.iter().chain(&self.life).chain(&self.lifetime) {
            hasher.write_u32(f.to_bits());
        }
        for c in &self.color {
            hasher.write_u32(u32::from_le_bytes(*c));
        }
        let c = &self.counters;
        hasher.write_u64(c.spawned);
        for d in c.died {
            hasher.write_u64(d);
        }
        hasher.write_u64(c.dropped);
        hasher.write_u64(c.rejected);
    }
}
