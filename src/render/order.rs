//! The draw order: every system's particles in spawn order (oldest first), so that the grid's
//! re-sorting of the pools never changes which overlapping particle is on top. The particles'
//! data goes up in pool order; this order (one index a particle) tells the vertex shader which
//! particle each drawn instance is. It is kept between frames and recomputed only for a pool
//! whose indices changed ([`ParticlePool::arrangement`]), and uploaded only when it changed.
//! Beside it is kept the frame's key: the last change of every part drawn, which tells a frame
//! that needs no packing (nothing changed since the last).

use bevy::prelude::*;

use crate::sim::{ParticlePool, SpawnOrderScratch};

/// The draw order kept between frames, the scratch of the extraction's ordering and what the
/// last frame drew (to know when nothing changed).
#[derive(Default)]
pub struct DrawOrderScratch {
    /// The frame's key (per system drawn, in drawing order: its entity and the change ticks of
    /// its parts; then the frame's own), the last frame's and this frame's.
    key: Vec<u32>,
    next_key: Vec<u32>,
    scratch: SpawnOrderScratch,
    /// Per system drawn: its layer's z and its registry index (this frame's drawing order).
    pub(super) systems: Vec<(f32, usize)>,
    cached: Vec<CachedOrder>,
    /// Last frame's systems and where their particles start; this frame's, being built.
    layout: Vec<(Entity, u32)>,
    next_layout: Vec<(Entity, u32)>,
    recomputed: bool,
}

/// One system's spawn order (a ribbon system's: by strand, with its chain words), for the pool
/// arrangement it was computed from.
struct CachedOrder {
    entity: Entity,
    key: (u64, usize, bool),
    order: Vec<u32>,
    chains: Vec<u32>,
    seen: bool,
}

impl DrawOrderScratch {
    /// Starts a frame.
    pub(super) fn begin(&mut self) {
        self.next_layout.clear();
        self.next_key.clear();
        self.recomputed = false;
        for c in &mut self.cached {
            c.seen = false;
        }
    }

    /// System `entity`, whose `pool` is drawn from data index `base` (as ribbons when
    /// `ribbon`) and whose parts last changed at `ticks`: its spawn order, kept from the last
    /// frame unless the pool's indices changed.
    pub(super) fn add_system(
        &mut self,
        entity: Entity,
        (pool, ribbon): (&ParticlePool, bool),
        base: u32,
        ticks: &[u32],
    ) {
        self.next_layout.push((entity, base));
        let bits = entity.to_bits();
        self.next_key.extend([bits as u32, (bits >> 32) as u32]);
        self.next_key.extend_from_slice(ticks);
        let ribbon = ribbon && pool.has_strands();
        let key = (pool.arrangement(), pool.len(), ribbon);
        let k = match self.cached.iter().position(|c| c.entity == entity) {
            Some(k) => k,
            None => {
                self.cached.push(CachedOrder {
                    entity,
                    key: (u64::MAX, usize::MAX, false),
                    order: Vec::new(),
                    chains: Vec::new(),
                    seen: false,
                });
                self.cached.len() - 1
            }
        };
        let c = &mut self.cached[k];
        c.seen = true;
        if c.key != key {
            if ribbon {
                pool.ribbon_order_into(&mut c.order, &mut c.chains, &mut self.scratch);
            } else {
                pool.spawn_order_into(&mut c.order, &mut self.scratch);
                c.chains.clear();
            }
            c.key = key;
            self.recomputed = true;
        }
    }

    /// Ends the frame's key with `globals` (the frame's own parts): whether the key differs
    /// from the last frame's, i.e. whether the instances must be packed again.
    pub(super) fn repack(&mut self, globals: &[u32]) -> bool {
        self.next_key.extend_from_slice(globals);
        core::mem::swap(&mut self.key, &mut self.next_key);
        self.key != self.next_key
    }

    /// Ends the frame: forgets systems no longer drawn, and writes the whole order into `order`
    /// (data indices in drawing order, then the ribbon systems' chain words one system after
    /// another) when it changed. Whether it changed.
    pub(super) fn finish(&mut self, order: &mut Vec<u32>) -> bool {
        self.cached.retain(|c| c.seen);
        let changed = self.recomputed || self.layout != self.next_layout;
        core::mem::swap(&mut self.layout, &mut self.next_layout);
        if !changed {
            return false;
        }
        order.clear();
        for &(entity, base) in &self.layout {
            if let Some(c) = self.cached.iter().find(|c| c.entity == entity) {
                order.extend(c.order.iter().map(|&i| base + i));
            }
        }
        for &(entity, _) in &self.layout {
            if let Some(c) = self.cached.iter().find(|c| c.entity == entity) {
                order.extend_from_slice(&c.chains);
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{Particle, emitter_strand};

    fn pool_of(n: usize, ribbon: bool) -> ParticlePool {
        let mut pool = ParticlePool::new(16);
        pool.keep_strands(ribbon);
        for k in 0..n {
            // Two emitters taking turns.
            pool.spawn_in_strand(emitter_strand(Entity::from_bits(1 + (k % 2) as u64)));
            pool.spawn(Particle {
                position: Vec2::new(k as f32, 0.0),
                velocity: Vec2::ZERO,
                size: 1.0,
                life: 1.0,
                lifetime: 1.0,
                color: [255; 4],
            });
        }
        pool
    }

    #[test]
    fn a_ribbon_systems_order_runs_by_strand_and_its_chain_words_follow_the_order() {
        let (plain, ribbon) = (pool_of(3, false), pool_of(4, true));
        let mut scratch = DrawOrderScratch::default();
        scratch.begin();
        scratch.add_system(Entity::from_bits(10), (&plain, false), 0, &[0]);
        scratch.add_system(Entity::from_bits(11), (&ribbon, true), 3, &[0]);
        let mut order = Vec::new();
        assert!(scratch.finish(&mut order));
        // The plain system in spawn order; the ribbon's two strands (spawns 0, 2 and 1, 3),
        // then its four chain words.
        let strands = ribbon.strand_of(0) < ribbon.strand_of(1);
        let (a, b) = if strands {
            ([3, 5], [4, 6])
        } else {
            ([4, 6], [3, 5])
        };
        assert_eq!(order[..3], [0, 1, 2]);
        assert_eq!(order[3..7], [a[0], a[1], b[0], b[1]]);
        assert_eq!(order[7..], [1 << 16, 1, 1 << 16, 1]);
        // The next frame, nothing changed: nothing written.
        scratch.begin();
        scratch.add_system(Entity::from_bits(10), (&plain, false), 0, &[0]);
        scratch.add_system(Entity::from_bits(11), (&ribbon, true), 3, &[0]);
        assert!(!scratch.finish(&mut order));
    }
}
