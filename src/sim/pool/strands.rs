//! Ribbon strands in the pool: which emitter (or parent particle) made each particle, so that a
//! system drawn as ribbons joins each maker's particles in spawn order and never two makers'.
//! Kept only while the system is drawn as ribbons: a pool without them has no column.
//!
//! The per-particle columns beside the core arrays (the anchors' links, the strands) move with
//! their particles through every change of the pool here, in one place (a permutation moves
//! them in the pool's own in-place walk).

use bevy::prelude::*;

use super::{ParticlePool, SpawnOrderScratch};

/// The strand of a particle that belongs to none (a reaction's product, a plain spawn): it is
/// drawn joined to nothing.
pub const NO_STRAND: u64 = u64::MAX;

/// The strand of the particles an emitter makes: its entity (bit 63 set, so that it never
/// equals a parent particle's).
pub fn emitter_strand(emitter: Entity) -> u64 {
    emitter.to_bits() | 1 << 63
}

/// The strand of the particles a spawn rule makes at particle `serial` of the system at
/// registry index `system` (a rocket's trail).
pub fn parent_strand(system: usize, serial: u32) -> u64 {
    ((system as u64) << 32 | serial as u64) & !(1 << 63)
}

/// Each particle's strand, and the strand new spawns take.
#[derive(Clone, Debug, Default)]
pub(crate) struct Strands {
    pub of: Vec<u64>,
    pub spawning: u64,
}

/// `Emit`, before the emitters: a pool keeps its particles' strands while its system is drawn
/// as ribbons ([`ParticleRibbon`](crate::sim::ParticleRibbon)), and only then.
pub(crate) fn keep_ribbon_strands(
    mut pools: Query<(&mut ParticlePool, Has<crate::sim::ParticleRibbon>)>,
) {
    for (mut pool, ribbon) in &mut pools {
        if pool.strands.is_some() != ribbon {
            pool.keep_strands(ribbon);
        }
    }
}

impl ParticlePool {
    /// Keeps a strand per particle from now on (the particles alive now have none), or drops the
    /// column and its memory.
    pub(crate) fn keep_strands(&mut self, keep: bool) {
        match (keep, self.strands.is_some()) {
            (true, false) => {
                let mut of = Vec::with_capacity(self.capacity().max(self.len()));
                of.resize(self.len(), NO_STRAND);
                self.strands = Some(Box::new(Strands {
                    of,
                    spawning: NO_STRAND,
                }));
            }
            (false, true) => self.strands = None,
            _ => {}
        }
    }

    /// Sets the strand that the following spawns take ([`NO_STRAND`]: none).
    pub(crate) fn spawn_in_strand(&mut self, strand: u64) {
        if let Some(s) = self.strands.as_deref_mut() {
            s.spawning = strand;
        }
    }

    /// Whether the pool keeps its particles' strands.
    pub fn has_strands(&self) -> bool {
        self.strands.is_some()
    }

    /// Particle `i`'s strand, if the pool keeps them and it has one.
    pub fn strand_of(&self, i: usize) -> Option<u64> {
        let s = *self.strands.as_deref()?.of.get(i)?;
        (s != NO_STRAND).then_some(s)
    }

    /// The ribbons' drawing order: into `order` the live particles by strand, each strand in
    /// spawn order (oldest first), and into `chains`, for each entry, how many entries of its
    /// strand are before it (bits 0–15) and after it (bits 16–31), both capped at 65,535. A
    /// particle without a strand is a strand of its own, and so is every particle of a pool
    /// that keeps no strands.
    pub fn ribbon_order_into(
        &self,
        order: &mut Vec<u32>,
        chains: &mut Vec<u32>,
        scratch: &mut SpawnOrderScratch,
    ) {
        chains.clear();
        let Some(s) = self.strands.as_deref() else {
            self.spawn_order_into(order, scratch);
            chains.resize(order.len(), 0);
            return;
        };
        self.spawn_order_into(order, scratch);
        // By strand, then by place in the spawn order: each strand keeps its spawn order.
        let pairs = &mut scratch.strands;
        pairs.clear();
        pairs.extend(
            order
                .iter()
                .enumerate()
                .map(|(k, &i)| (s.of[i as usize], k as u32)),
        );
        pairs.sort_unstable();
        // `chains` holds the new order until it is swapped in.
        chains.extend(pairs.iter().map(|&(_, k)| order[k as usize]));
        core::mem::swap(order, chains);
        chains.clear();
        chains.resize(order.len(), 0);
        let mut start = 0;
        while start < order.len() {
            let strand = s.of[order[start] as usize];
            let mut end = start + 1;
            while end < order.len() && strand != NO_STRAND && s.of[order[end] as usize] == strand {
                end += 1;
            }
            for (k, c) in chains[start..end].iter_mut().enumerate() {
                let after = end - start - 1 - k;
                *c = k.min(0xffff) as u32 | (after.min(0xffff) as u32) << 16;
            }
            start = end;
        }
    }

    /// Bytes the strands hold (none for a pool not drawn as ribbons).
    pub(super) fn strand_bytes(&self) -> usize {
        self.strands.as_deref().map_or(0, |s| 8 * s.of.capacity())
    }

    /// The columns' part of a spawn at the end.
    pub(super) fn push_links(&mut self) {
        if let Some(a) = self.anchors.as_deref_mut() {
            a.all = one_link(a.all, a.spawning, a.of.is_empty());
            a.of.push(a.spawning);
        }
        if let Some(s) = self.strands.as_deref_mut() {
            s.of.push(s.spawning);
        }
    }

    /// The columns' part of a new particle written over particle `i`.
    pub(super) fn overwrite_links(&mut self, i: usize) {
        if let Some(a) = self.anchors.as_deref_mut() {
            a.all = one_link(a.all, a.spawning, a.of.len() == 1);
            a.of[i] = a.spawning;
        }
        if let Some(s) = self.strands.as_deref_mut() {
            s.of[i] = s.spawning;
        }
    }

    /// The columns' part of a swap-remove of particle `i`.
    pub(super) fn swap_remove_links(&mut self, i: usize) {
        if let Some(a) = self.anchors.as_deref_mut() {
            a.of.swap_remove(i);
        }
        if let Some(s) = self.strands.as_deref_mut() {
            s.of.swap_remove(i);
        }
    }

    /// The columns' part of a truncation to `n` particles.
    pub(super) fn truncate_links(&mut self, n: usize) {
        if let Some(a) = self.anchors.as_deref_mut() {
            a.of.truncate(n);
        }
        if let Some(s) = self.strands.as_deref_mut() {
            s.of.truncate(n);
        }
    }

    /// The columns' part of reserving `extra` more particles.
    pub(super) fn reserve_links(
        &mut self,
        extra: usize,
    ) -> Result<(), std::collections::TryReserveError> {
        if let Some(a) = self.anchors.as_deref_mut() {
            a.of.try_reserve_exact(extra)?;
        }
        if let Some(s) = self.strands.as_deref_mut() {
            s.of.try_reserve_exact(extra)?;
        }
        Ok(())
    }

    /// The columns' part of shrinking the storage to `keep` particles.
    pub(super) fn shrink_links(&mut self, keep: usize) {
        if let Some(a) = self.anchors.as_deref_mut() {
            a.of.shrink_to(keep);
        }
        if let Some(s) = self.strands.as_deref_mut() {
            s.of.shrink_to(keep);
        }
    }
}

/// Whether every link is still one (`all`) after one more is set to `link`, `alone` if it is
/// then the only one.
fn one_link(all: Option<u16>, link: u16, alone: bool) -> Option<u16> {
    if alone || all == Some(link) {
        Some(link)
    } else {
        None
    }
}

/// The columns' part of a compaction's move of particle `r` to `w` (the columns apart, for a
/// compaction that holds other parts of the pool).
pub(super) fn move_links(
    anchors: &mut Option<Box<super::anchors::Anchors>>,
    strands: &mut Option<Box<Strands>>,
    w: usize,
    r: usize,
) {
    if let Some(a) = anchors.as_deref_mut() {
        a.of[w] = a.of[r];
    }
    if let Some(s) = strands.as_deref_mut() {
        s.of[w] = s.of[r];
    }
}

#[cfg(test)]
mod tests {
    use super::super::{DeathCause, Particle, PoolScratch};
    use super::*;

    fn particle(x: f32) -> Particle {
        Particle {
            position: Vec2::new(x, 0.0),
            velocity: Vec2::ZERO,
            size: 1.0,
            life: 1.0,
            lifetime: 10.0,
            color: [255; 4],
        }
    }

    /// The ribbon order's strands, each as the x positions (spawn indices) of its particles.
    fn strands(pool: &ParticlePool) -> Vec<Vec<i32>> {
        let (mut order, mut chains) = (Vec::new(), Vec::new());
        pool.ribbon_order_into(&mut order, &mut chains, &mut SpawnOrderScratch::default());
        let mut out: Vec<Vec<i32>> = Vec::new();
        for (&i, &c) in order.iter().zip(&chains) {
            if c & 0xffff == 0 {
                out.push(Vec::new());
            }
            out.last_mut()
                .unwrap()
                .push(pool.positions()[i as usize].x as i32);
        }
        out
    }

    #[test]
    fn ribbons_join_each_makers_particles_in_spawn_order_through_every_move_of_the_pool() {
        let mut pool = ParticlePool::new(32);
        assert_eq!(pool.strand_bytes(), 0, "no ribbons, no column");
        pool.spawn(particle(-1.0));
        pool.keep_strands(true);
        assert!(pool.strand_bytes() >= 8 * 32);
        let (a, b) = (emitter_strand(Entity::from_bits(7)), parent_strand(2, 9));
        // Two makers take turns; one plain spawn between them.
        for k in 0..10 {
            pool.spawn_in_strand(if k % 2 == 0 { a } else { b });
            if k == 5 {
                pool.spawn_in_strand(NO_STRAND);
            }
            pool.spawn(particle(k as f32));
        }
        pool.spawn_in_strand(NO_STRAND);
        let expected = |pool: &ParticlePool| {
            let mut s = strands(pool);
            s.sort();
            s
        };
        let before = expected(&pool);
        assert_eq!(
            before,
            vec![vec![-1], vec![0, 2, 4, 6, 8], vec![1, 3, 7, 9], vec![5]]
        );
        let order: Vec<u32> = (0..pool.len() as u32).rev().collect();
        pool.permute(&order, &mut PoolScratch::default());
        assert_eq!(expected(&pool), before, "a permutation keeps the strands");
        let at = |pool: &ParticlePool, x: f32| pool.positions().iter().position(|p| p.x == x);
        pool.kill(at(&pool, 4.0).unwrap(), DeathCause::Reaction);
        let causes: Vec<_> = (0..pool.len())
            .map(|i| (pool.positions()[i].x == 7.0).then_some(DeathCause::Age))
            .collect();
        pool.compact(&causes);
        assert_eq!(
            expected(&pool),
            vec![vec![-1], vec![0, 2, 6, 8], vec![1, 3, 9], vec![5]]
        );
        pool.keep_strands(false);
        assert_eq!(pool.strand_bytes(), 0);
    }

    #[test]
    fn chain_words_count_the_entries_before_and_after() {
        let mut pool = ParticlePool::new(8);
        pool.keep_strands(true);
        pool.spawn_in_strand(emitter_strand(Entity::from_bits(1)));
        for k in 0..3 {
            pool.spawn(particle(k as f32));
        }
        let (mut order, mut chains) = (Vec::new(), Vec::new());
        pool.ribbon_order_into(&mut order, &mut chains, &mut SpawnOrderScratch::default());
        assert_eq!(order, vec![0, 1, 2]);
        assert_eq!(chains, vec![2 << 16, 1 | 1 << 16, 2]);
    }
}
