//! Spawning many particles at once, with [`OverflowPolicy::ReplaceOldest`] bounded: the victims
//! of one batch come from one heap of the pool's ages, built once, instead of a scan of the pool
//! for every replaced particle.

use core::cmp::Ordering;
use std::collections::BinaryHeap;

use super::{DeathCause, OverflowPolicy, Particle, ParticlePool};

/// A particle as a candidate for replacement: the greatest is the oldest (largest age, then the
/// one spawned first).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Victim {
    age: f32,
    /// The spawn rank as the batch began; particles spawned by the batch rank after every other.
    rank: u64,
    slot: u32,
}

impl Victim {
    pub(super) fn new(age: f32, rank: u64, slot: usize) -> Self {
        // `+ 0.0` makes a negative zero positive, so that equal ages tie.
        Self {
            age: age + 0.0,
            rank,
            slot: slot as u32,
        }
    }

    pub(super) fn slot(&self) -> usize {
        self.slot as usize
    }
}

impl Ord for Victim {
    fn cmp(&self, other: &Self) -> Ordering {
        self.age
            .total_cmp(&other.age)
            .then(other.rank.cmp(&self.rank))
    }
}

impl PartialOrd for Victim {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl PartialEq for Victim {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Victim {}

impl ParticlePool {
    /// Spawns `n` particles made by `next`, each through the overflow policy exactly as `n`
    /// calls of [`spawn`](Self::spawn) would, but bounded: once a
    /// [`ReplaceOldest`](OverflowPolicy::ReplaceOldest) pool is full, the batch's victims come
    /// from one heap of the pool (O(len) to build, O(log len) a replacement) instead of a scan
    /// of the pool for each. A full [`DropNew`](OverflowPolicy::DropNew) pool counts the rest as
    /// dropped without calling `next` (no random draws for spawns that cannot happen).
    pub fn spawn_batch(&mut self, n: usize, mut next: impl FnMut() -> Particle) {
        let mut heap: Option<BinaryHeap<Victim>> = None;
        let mut newborn = 1u64 << 32;
        for _ in 0..n {
            let full = self.is_full();
            if full && self.overflow() == OverflowPolicy::DropNew {
                self.count_dropped(1);
                continue;
            }
            let p = next();
            if !full || !Self::acceptable(&p) {
                self.spawn(p);
                continue;
            }
            let heap = heap.get_or_insert_with(|| self.victim_heap());
            let Some(victim) = heap.pop() else {
                self.count_dropped(1);
                continue;
            };
            let i = victim.slot();
            self.replace(i, &p);
            heap.push(Victim::new(p.lifetime - p.life, newborn, i));
            newborn += 1;
        }
        if let Some(heap) = heap {
            // The heap's storage is kept for the next batch: nothing is allocated once warm.
            self.victims = heap.into_vec();
        }
    }

    /// Every live particle as a [`Victim`], in a heap (the storage kept from the last batch).
    fn victim_heap(&mut self) -> BinaryHeap<Victim> {
        let mut all = core::mem::take(&mut self.victims);
        all.clear();
        all.extend((0..self.len()).map(|i| self.victim(i)));
        BinaryHeap::from(all)
    }

    /// Particle `i` as a candidate for replacement.
    pub(super) fn victim(&self, i: usize) -> Victim {
        let age = self.lifetime[i] - self.life[i];
        Victim::new(age, self.spawn_rank(i) as u64, i)
    }

    /// Overwrites particle `i` with `p`, a fresh serial, counting the death and the spawn.
    pub(super) fn replace(&mut self, i: usize, p: &Particle) {
        self.log_death(i, DeathCause::Replaced);
        let id = self.take_id();
        self.rearranged();
        self.id[i] = id;
        self.write(i, p);
        self.counters.died[DeathCause::Replaced.index()] += 1;
        self.counters.spawned += 1;
        self.log_birth(i);
    }
}

impl ParticlePool {
    /// Index of the particle with the largest age (`lifetime - life`, a NaN age largest of
    /// all); ties go to the one spawned first, so the choice does not depend on the pool's order.
    pub fn oldest(&self) -> Option<usize> {
        (0..self.len())
            .map(|i| self.victim(i))
            .max()
            .map(|v| v.slot())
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
        self.overwrite_links(i);
    }
}

#[cfg(test)]
mod tests {
    use bevy::prelude::*;

    use super::*;

    fn particle(life: f32, lifetime: f32) -> Particle {
        Particle {
            position: Vec2::new(life, lifetime),
            velocity: Vec2::ZERO,
            size: 0.01,
            life,
            lifetime,
            color: [255; 4],
        }
    }

    /// A full pool with particles of mixed ages (some equal, some negative).
    fn full_pool() -> ParticlePool {
        let mut pool = ParticlePool::new(64).with_overflow(OverflowPolicy::ReplaceOldest);
        for k in 0..64u32 {
            let life = [0.5, 1.0, 2.0, 0.5, 3.0][k as usize % 5] + (k % 7) as f32 * 0.25;
            pool.spawn(particle(life, 2.0));
        }
        pool
    }

    #[test]
    fn a_batch_replaces_the_particles_that_spawn_one_at_a_time_would() {
        for n in [1, 5, 63, 64, 100, 200] {
            let (mut one, mut batch) = (full_pool(), full_pool());
            let made = |k: usize| particle(1.0 + (k % 3) as f32, 1.0 + (k % 4) as f32);
            for k in 0..n {
                one.spawn(made(k));
            }
            let mut k = 0;
            batch.spawn_batch(n, || {
                k += 1;
                made(k - 1)
            });
            assert_eq!(batch.ids(), one.ids(), "n = {n}");
            assert_eq!(batch.positions(), one.positions(), "n = {n}");
            assert_eq!(batch.counters(), one.counters(), "n = {n}");
        }
    }

    #[test]
    fn a_full_drop_new_pool_draws_nothing() {
        let mut pool = ParticlePool::new(2);
        let mut calls = 0;
        pool.spawn_batch(5, || {
            calls += 1;
            particle(1.0, 1.0)
        });
        assert_eq!((calls, pool.len(), pool.counters().dropped), (2, 2, 3));
    }
}
