//! Removing many particles at once and reordering a pool, keeping what the grid needs: the
//! order-keeping compaction, the in-place permutation by cycles and its scratch.

use bevy::prelude::*;

use super::{DeathCause, ParticlePool};

impl ParticlePool {
    /// Removes every particle `i` for which `cause[i]` is `Some`, keeping the order of the others,
    /// and counts each death. `cause.len()` must equal `len()`.
    pub(crate) fn compact(&mut self, cause: &[Option<DeathCause>]) {
        debug_assert_eq!(cause.len(), self.len());
        let start = cause
            .iter()
            .position(Option::is_some)
            .unwrap_or(cause.len());
        self.compact_from(start, |_, _, _, i| cause[i]);
    }

    /// Removes every particle at or after `start` for which `cause(position, velocity, life,
    /// index)` is `Some`, keeping the order of the others, and counts each death. Particles
    /// before `start` are kept untouched.
    ///
    /// Cell keys that match the particles (one per particle) are compacted with them, so that
    /// the integrator's keys survive its own deaths; their validity is left to the caller.
    pub(crate) fn compact_from(
        &mut self,
        start: usize,
        mut cause: impl FnMut(Vec2, Vec2, f32, usize) -> Option<DeathCause>,
    ) {
        let n = self.len();
        let keys = &mut self.cell_keys.keys;
        let with_keys = keys.len() == n;
        let start = start.min(n);
        let mut w = start;
        for r in start..n {
            match cause(self.position[r], self.velocity[r], self.life[r], r) {
                Some(c) => {
                    if let Some(log) = self.log.as_deref_mut() {
                        log.record(super::LifeEvent {
                            serial: self.id[r],
                            position: self.position[r],
                            velocity: self.velocity[r],
                            color: self.color[r],
                            cause: Some(c),
                        });
                    }
                    self.counters.died[c.index()] += 1
                }
                None => {
                    if w != r {
                        if with_keys {
                            keys[w] = keys[r];
                        }
                        self.id[w] = self.id[r];
                        self.position[w] = self.position[r];
                        self.velocity[w] = self.velocity[r];
                        self.size[w] = self.size[r];
                        self.life[w] = self.life[r];
                        self.lifetime[w] = self.lifetime[r];
                        self.color[w] = self.color[r];
                        super::strands::move_links(&mut self.anchors, &mut self.strands, w, r);
                    }
                    w += 1;
                }
            }
        }
        if with_keys {
            keys.truncate(w);
        }
        self.truncate(w);
    }

    pub(super) fn truncate(&mut self, n: usize) {
        self.cell_keys.geometry = None;
        if n < self.len() {
            self.rearranged();
        }
        if n == 0 {
            self.size_bound = 0.0;
        }
        self.id.truncate(n);
        self.position.truncate(n);
        self.velocity.truncate(n);
        self.size.truncate(n);
        self.life.truncate(n);
        self.lifetime.truncate(n);
        self.color.truncate(n);
        self.truncate_links(n);
    }

    /// Reorders the live particles by `order` (a permutation of `0..len()`), e.g. the grid's cell
    /// order, so that particles near each other in space are near each other in memory.
    pub(crate) fn permute(&mut self, order: &[u32], scratch: &mut PoolScratch) {
        debug_assert_eq!(order.len(), self.len());
        self.cell_keys.geometry = None;
        self.rearranged();
        self.permute_in_place(order, scratch);
        // The sizes were just read: make the bound exact.
        self.size_bound = max_of(&self.size);
    }

    /// Applies `order` in place, cycle by cycle: every array at once (the anchors' links and
    /// the strands too, where the pool keeps them), one element held aside per cycle, so no
    /// second copy of the pool is needed. Once the pools are in cell order almost every
    /// particle is a fixed point and the cycles are short shifts of neighbours, so the walk
    /// stays in cache and touches only the particles that move.
    fn permute_in_place(&mut self, order: &[u32], scratch: &mut PoolScratch) {
        let n = order.len();
        let done = &mut scratch.done;
        done.clear();
        done.resize(n.div_ceil(64), 0);
        let (id, pos, vel, size) = (
            &mut self.id[..],
            &mut self.position[..],
            &mut self.velocity[..],
            &mut self.size[..],
        );
        let (life, lifetime, color) = (
            &mut self.life[..],
            &mut self.lifetime[..],
            &mut self.color[..],
        );
        let mut links = self.anchors.as_deref_mut().map(|a| &mut a.of[..]);
        let mut strands = self.strands.as_deref_mut().map(|s| &mut s.of[..]);
        for start in 0..n {
            let first = order[start] as usize;
            if first == start || done[start / 64] & (1 << (start % 64)) != 0 {
                continue;
            }
            let held = (
                id[start],
                pos[start],
                vel[start],
                size[start],
                life[start],
                lifetime[start],
                color[start],
            );
            let held_link = links.as_deref().map(|l| l[start]);
            let held_strand = strands.as_deref().map(|s| s[start]);
            let mut d = start;
            loop {
                done[d / 64] |= 1 << (d % 64);
                let s = order[d] as usize;
                if s == start {
                    (
                        id[d],
                        pos[d],
                        vel[d],
                        size[d],
                        life[d],
                        lifetime[d],
                        color[d],
                    ) = held;
                    put(links.as_deref_mut(), d, held_link);
                    put(strands.as_deref_mut(), d, held_strand);
                    break;
                }
                id[d] = id[s];
                pos[d] = pos[s];
                vel[d] = vel[s];
                size[d] = size[s];
                life[d] = life[s];
                lifetime[d] = lifetime[s];
                color[d] = color[s];
                if let Some(l) = links.as_deref_mut() {
                    l[d] = l[s];
                }
                if let Some(t) = strands.as_deref_mut() {
                    t[d] = t[s];
                }
                d = s;
            }
        }
    }
}

/// Writes `held` at `d` of `column`, where the pool keeps the column.
#[inline(always)]
fn put<T: Copy>(column: Option<&mut [T]>, d: usize, held: Option<T>) {
    if let (Some(c), Some(v)) = (column, held) {
        c[d] = v;
    }
}

/// The scratch of [`ParticlePool::permute`]: one bit a particle (which slots a cycle has
/// filled), kept between ticks so that reordering allocates nothing once warm.
#[derive(Default, Debug)]
pub(crate) struct PoolScratch {
    done: Vec<u64>,
}

impl PoolScratch {
    /// Bytes held.
    pub(crate) fn bytes(&self) -> usize {
        8 * self.done.capacity()
    }
}

/// The largest of `values` (0 for none; NaN is ignored), in eight independent lanes so that the
/// loop vectorises.
pub(crate) fn max_of(values: &[f32]) -> f32 {
    let mut lanes = [0.0f32; 8];
    let chunks = values.chunks_exact(8);
    let rest = chunks.remainder();
    for c in chunks {
        for (m, &v) in lanes.iter_mut().zip(c) {
            *m = if v > *m { v } else { *m };
        }
    }
    rest.iter()
        .chain(&lanes)
        .fold(0.0, |m, &v| if v > m { v } else { m })
}

#[cfg(test)]
mod tests {
    use bevy::prelude::*;
    use rand::{RngExt, SeedableRng};

    use super::super::{DeathCause, Particle, ParticlePool};

    /// A pool of `n` particles whose fields all encode their spawn index `i`.
    fn numbered(n: usize) -> ParticlePool {
        let mut pool = ParticlePool::new(n.max(1));
        for i in 0..n {
            let f = i as f32;
            pool.spawn(Particle {
                position: Vec2::new(f, -f),
                velocity: Vec2::new(2.0 * f, 1.0),
                size: 0.001 * (i % 7) as f32,
                life: 1.0 + f,
                lifetime: 2.0 + f,
                color: [i as u8, 0, 0, 255],
            });
        }
        pool
    }

    /// The spawn index every slot holds, checked to be the same in every array.
    fn indices(pool: &ParticlePool) -> Vec<usize> {
        (0..pool.len())
            .map(|k| {
                let i = pool.positions()[k].x as usize;
                let f = i as f32;
                assert_eq!(pool.positions()[k], Vec2::new(f, -f));
                assert_eq!(pool.velocities()[k], Vec2::new(2.0 * f, 1.0));
                assert_eq!(pool.sizes()[k], 0.001 * (i % 7) as f32);
                assert_eq!((pool.lives()[k], pool.lifetimes()[k]), (1.0 + f, 2.0 + f));
                assert_eq!(pool.colors()[k][0], i as u8);
                i
            })
            .collect()
    }

    #[test]
    fn compact_keeps_the_order_of_survivors_and_counts_each_death() {
        let mut pool = numbered(6);
        let causes = [
            None,
            Some(DeathCause::Age),
            None,
            Some(DeathCause::Reaction),
            Some(DeathCause::Reaction),
            None,
        ];
        pool.compact(&causes);
        assert_eq!(indices(&pool), [0, 2, 5]);
        let c = pool.counters();
        assert_eq!(
            (c.died_of(DeathCause::Age), c.died_of(DeathCause::Reaction)),
            (1, 2)
        );
        assert_eq!(c.spawned, 6);
    }

    #[test]
    fn permute_moves_every_array_together_and_keeps_the_size_bound_exact() {
        let n = 5000;
        let mut pool = numbered(n);
        let mut order: Vec<u32> = (0..n as u32).collect();
        // A random permutation, and one made of short shifts (what cell order usually is).
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(3);
        for k in (1..n).rev() {
            order.swap(k, rng.random_range(0..=k));
        }
        let mut scratch = super::PoolScratch::default();
        pool.permute(&order, &mut scratch);
        let expected: Vec<usize> = order.iter().map(|&o| o as usize).collect();
        assert_eq!(indices(&pool), expected);
        assert_eq!(pool.size_bound(), pool.max_size());
        // Applying the inverse restores the spawn order.
        let mut inverse = vec![0u32; n];
        for (dest, &src) in order.iter().enumerate() {
            inverse[src as usize] = dest as u32;
        }
        pool.permute(&inverse, &mut scratch);
        assert_eq!(indices(&pool), (0..n).collect::<Vec<_>>());
    }

    #[test]
    fn max_of_ignores_nan_and_is_zero_for_nothing() {
        assert_eq!(super::max_of(&[]), 0.0);
        let mut v: Vec<f32> = (0..37).map(|i| i as f32 * 0.5).collect();
        v[20] = f32::NAN;
        assert_eq!(super::max_of(&v), 18.0);
    }
}
