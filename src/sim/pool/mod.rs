//! [`ParticlePool`]: the fixed-capacity, structure-of-arrays store of one particle system.

use bevy::prelude::*;

mod anchors;
mod capacity;
mod hash;
mod log;
mod order;
mod reorder;
mod replace;
mod strands;
mod types;

pub(crate) use anchors::NO_ANCHOR;
pub use anchors::{AnchorMove, MAX_ANCHORS, Pose};
pub use log::LifeEvent;
pub use order::SpawnOrderScratch;
pub(crate) use reorder::PoolScratch;
#[cfg(test)]
pub(crate) use reorder::max_of;
pub(crate) use strands::{NO_STRAND, emitter_strand, keep_ribbon_strands, parent_strand};
pub use types::{DeathCause, OverflowPolicy, Particle, PoolCounters, SpawnResult};

use super::cell_keys::CellKeys;
use crate::error::IpsError;

/// The particles of one particle system: fixed capacity, structure of arrays, alive particles
/// dense in `0..len()`.
///
/// Spawning writes at `len()` (O(1)); [`kill`](Self::kill) swap-removes (O(1)); bulk deaths in the
/// integrator use an order-keeping compaction, which keeps neighbours in memory near each other and
/// makes the grid's sort close to sequential. Storage is reserved for `capacity` particles up front
/// and never reallocated by spawning. 36 bytes a particle (with its identity).
///
/// # Identity
/// Every particle gets a **serial** when it is spawned ([`ids`](Self::ids)): the pool's spawn
/// counter, which only the pool's own spawns advance. Pools are reordered (the grid sorts them by
/// cell), so a particle's index says nothing stable about it; everything that must not depend on
/// the detection method or the thread count — random draws, reaction matching, the order in which
/// reaction products are created, the draw order and the state hash — is keyed on the serial.
/// Serials wrap after 2³² spawns; orderings use [`spawn_rank`](Self::spawn_rank), which counts
/// back from the newest spawn, so they stay exact as long as no live particle is older than 2³²
/// later spawns of its system.
#[derive(Component, Debug, Clone)]
pub struct ParticlePool {
    capacity: usize,
    overflow: OverflowPolicy,
    pub(crate) id: Vec<u32>,
    next_id: u32,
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
    /// The storage of [`spawn_batch`](Self::spawn_batch)'s heap, kept between batches.
    victims: Vec<replace::Victim>,
    /// Bumped whenever a particle is added, removed or moved to another index.
    arrangement: u64,
    /// The deaths and births since the spawn rules last read them, while a rule reads them.
    pub(crate) log: Option<Box<log::LifeLog>>,
    /// The anchors of local-space particles and each particle's link, once a local-space
    /// emitter feeds the pool.
    pub(crate) anchors: Option<Box<anchors::Anchors>>,
    /// Each particle's ribbon strand (its maker), while the system is drawn as ribbons.
    pub(crate) strands: Option<Box<strands::Strands>>,
}

/// The first [`ParticlePool::arrangement`] of a new pool: distinct for every pool the process
/// makes (in the high bits, the low bits counting its changes), so a pool put in another's
/// place never passes for it.
fn fresh_arrangement() -> u64 {
    static POOLS: core::sync::atomic::AtomicU64 = core::sync::atomic::AtomicU64::new(0);
    POOLS.fetch_add(1, core::sync::atomic::Ordering::Relaxed) << 40
}

impl Default for ParticlePool {
    fn default() -> Self {
        Self::new(1024)
    }
}

impl ParticlePool {
    /// Bytes of storage per particle slot.
    pub const BYTES_PER_PARTICLE: usize = 8 + 8 + 4 + 4 + 4 + 4 + 4;

    /// The largest capacity a pool accepts: particle indices are `u32` throughout the crate
    /// (contacts, cell ranges, reactions).
    pub const MAX_CAPACITY: usize = u32::MAX as usize;

    /// A pool for up to `capacity` particles that drops new particles when full.
    ///
    /// # Panics
    /// If `capacity` is zero (see [`try_new`](Self::try_new)).
    pub fn new(capacity: usize) -> Self {
        Self::try_new(capacity, OverflowPolicy::DropNew).unwrap_or_else(|e| panic!("{e}"))
    }

    /// A pool for up to `capacity` particles, or an error if `capacity` is zero, above
    /// [`MAX_CAPACITY`](Self::MAX_CAPACITY), or more than the memory can hold (the storage is
    /// reserved up front, and a refused reservation is an error, not an abort).
    pub fn try_new(capacity: usize, overflow: OverflowPolicy) -> Result<Self, IpsError> {
        let mut pool = Self {
            capacity: 1,
            overflow,
            id: Vec::new(),
            next_id: 0,
            position: Vec::new(),
            velocity: Vec::new(),
            size: Vec::new(),
            life: Vec::new(),
            lifetime: Vec::new(),
            color: Vec::new(),
            counters: PoolCounters::default(),
            cell_keys: CellKeys::default(),
            size_bound: 0.0,
            victims: Vec::new(),
            arrangement: fresh_arrangement(),
            log: None,
            anchors: None,
            strands: None,
        };
        pool.set_capacity(capacity)?;
        Ok(pool)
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

    /// Bytes of storage the pool holds: its reserved slots and the cell keys it carries to the
    /// grid.
    pub fn storage_bytes(&self) -> usize {
        8 * (self.position.capacity() + self.velocity.capacity())
            + 4 * (self.id.capacity()
                + self.size.capacity()
                + self.life.capacity()
                + self.lifetime.capacity()
                + self.color.capacity()
                + self.cell_keys.keys.capacity())
            + self.anchor_bytes()
            + self.strand_bytes()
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

    /// The spawn serial of every live particle (see [Identity](Self#identity)).
    pub fn ids(&self) -> &[u32] {
        &self.id
    }

    /// The serial the next spawn gets: how many particles this pool has created, modulo 2³².
    pub fn next_id(&self) -> u32 {
        self.next_id
    }

    /// Particle `i`'s place in spawn order, counted so that it survives serial wrap-around:
    /// smaller is older; the newest particle has `u32::MAX`. Orderings that must not depend on
    /// the pool's order (matching, reaction spawns, drawing) sort by it.
    #[inline]
    pub fn spawn_rank(&self, i: usize) -> u32 {
        self.id[i].wrapping_sub(self.next_id)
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
    /// With [`OverflowPolicy::ReplaceOldest`] a full pool finds the oldest particle by a scan,
    /// O(len) a call; [`spawn_batch`](Self::spawn_batch) spawns many for one scan.
    pub fn spawn(&mut self, p: Particle) -> SpawnResult {
        if !Self::acceptable(&p) {
            self.counters.rejected += 1;
            return SpawnResult::Rejected;
        }
        self.cell_keys.geometry = None;
        if !self.is_full() {
            self.size_bound = self.size_bound.max(p.size);
            let i = self.len();
            let id = self.take_id();
            self.rearranged();
            self.id.push(id);
            self.position.push(p.position);
            self.velocity.push(p.velocity);
            self.size.push(p.size);
            self.life.push(p.life);
            self.lifetime.push(p.lifetime);
            self.color.push(p.color);
            self.push_links();
            self.counters.spawned += 1;
            self.log_birth(i);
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
                self.replace(i, &p);
                SpawnResult::Replaced(i)
            }
        }
    }

    /// Whether `p` can be spawned: a finite position and velocity, a finite size `>= 0`, a
    /// finite lifetime `> 0` and a finite life.
    fn acceptable(p: &Particle) -> bool {
        p.position.is_finite()
            && p.velocity.is_finite()
            && p.size.is_finite()
            && p.size >= 0.0
            && p.lifetime.is_finite()
            && p.lifetime > 0.0
            && p.life.is_finite()
    }

    /// Counts `n` spawns refused because the pool was full (emission bounded by the room).
    pub(crate) fn count_dropped(&mut self, n: u64) {
        self.counters.dropped += n;
    }

    /// A fresh serial.
    fn take_id(&mut self) -> u32 {
        let id = self.next_id;
        self.next_id = id.wrapping_add(1);
        id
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
        self.log_death(i, cause);
        self.cell_keys.geometry = None;
        self.rearranged();
        self.id.swap_remove(i);
        self.position.swap_remove(i);
        self.velocity.swap_remove(i);
        self.size.swap_remove(i);
        self.life.swap_remove(i);
        self.lifetime.swap_remove(i);
        self.color.swap_remove(i);
        self.swap_remove_links(i);
        self.counters.died[cause.index()] += 1;
    }

    /// A number that changes whenever a particle is added, removed or moved to another index
    /// (and stays while particles only move in space or age): whoever keeps something per index,
    /// such as the renderer's spawn order, recomputes it only when this changed.
    pub fn arrangement(&self) -> u64 {
        self.arrangement
    }

    /// Marks the indices as changed ([`arrangement`](Self::arrangement)).
    #[inline]
    pub(crate) fn rearranged(&mut self) {
        self.arrangement = self.arrangement.wrapping_add(1);
    }

    /// Removes every particle without counting deaths, and resets the counters: a fresh start.
    pub fn reset(&mut self) {
        self.truncate(0);
        self.next_id = 0;
        self.counters = PoolCounters::default();
    }
}
