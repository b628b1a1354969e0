//! Colliders as solid walls for the force pass: a system in a force rule meets, as walls, the
//! colliders of every group that one of its collider rules stops or bounces it on. A particle
//! is kept out of them along its whole step (sampled at most its radius apart, so a wall one
//! particle thick stops it at any speed) and pushed out through the side it came in by; like
//! the world's edges, a wall stops a particle and does not throw it back. A wall the game moves
//! pushes what it meets, so a cup carries its water.

use bevy::prelude::*;

use super::solve::for_pieces;
use crate::rules::colliders::{ColliderOutcome, ColliderRules, IpsCollider, Placed};
use crate::sim::ParticleSystemRegistry;

use super::bodies::Bodies;
use super::pairs::Pairs;

/// The walls of each system taking part: `placed[of[s].0..of[s].1]`.
#[derive(Debug, Default)]
pub(crate) struct Solids {
    placed: Vec<Placed>,
    of: Vec<(u32, u32)>,
}

/// The most samples a step is tested at.
const MAX_SAMPLES: usize = 64;

impl Solids {
    /// Places the walls of every system taking part from the collider rules that stop or
    /// bounce it.
    pub fn gather<'a>(
        &mut self,
        pairs: &Pairs,
        registry: &ParticleSystemRegistry,
        rules: Option<&ColliderRules>,
        colliders: impl Iterator<Item = (&'a IpsCollider, &'a GlobalTransform)> + Clone,
    ) {
        self.placed.clear();
        self.of.clear();
        for &i in &pairs.systems {
            let first = self.placed.len() as u32;
            let name = &registry.entries()[i].name;
            let holds = rules.into_iter().flat_map(|r| r.rules()).filter(|r| {
                r.enabled
                    && r.subject == *name
                    && matches!(
                        r.outcome,
                        ColliderOutcome::Stop | ColliderOutcome::Bounce { .. }
                    )
            });
            for rule in holds {
                let mine = colliders.clone().filter(|(c, _)| c.group == rule.group);
                self.placed
                    .extend(mine.filter_map(|(c, t)| Placed::new(c.shape, t)));
            }
            self.of.push((first, self.placed.len() as u32));
        }
    }

    /// Whether no system has a wall.
    pub fn is_empty(&self) -> bool {
        self.placed.is_empty()
    }

    /// `fix[i]`: how far particle `i`, which moved from `start[i]` to `pos[i]`, must move to stay
    /// out of its system's walls.
    pub fn hold_out(&self, b: &Bodies, pos: &[Vec2], start: &[Vec2], fix: &mut Vec<Vec2>) {
        fix.resize(pos.len(), Vec2::ZERO);
        for_pieces(fix, |first, piece| {
            for (k, f) in piece.iter_mut().enumerate() {
                let i = first + k;
                let (a, z) = self.of[b.sys[i] as usize];
                let walls = &self.placed[a as usize..z as usize];
                *f = if walls.is_empty() {
                    Vec2::ZERO
                } else {
                    held(start[i], pos[i], b.radius[i], walls) - pos[i]
                };
            }
        });
    }
}

/// Where a particle of radius `r` moving from `from` to `to` ends, kept out of `walls`: at the
/// first sample of its step that touches one, pushed back out of every wall it touches there,
/// each the way it came in (in a corner, a particle resting on the floor is still stopped by the
/// side: stopping at the first wall let it slide through the other).
fn held(from: Vec2, to: Vec2, r: f32, walls: &[Placed]) -> Vec2 {
    let step = to - from;
    let samples = ((step.length() / r.max(1e-3)).ceil() as usize).clamp(1, MAX_SAMPLES);
    for k in 1..=samples {
        let q = from + step * (k as f32 / samples as f32);
        if walls.iter().any(|w| w.touches(q, r)) {
            return out_of(q, r, step, walls);
        }
    }
    to
}

/// How many times a particle is pushed out of the walls it touches at one place: a push out of
/// one wall can press it into another (a corner), so it is tested again.
const ROUNDS: usize = 4;

/// `q` pushed out of every wall in `walls` it touches, in their order, for at most
/// [`ROUNDS`] rounds (until a round moves it no more).
fn out_of(mut q: Vec2, r: f32, step: Vec2, walls: &[Placed]) -> Vec2 {
    for _ in 0..ROUNDS {
        let mut moved = false;
        for w in walls {
            if !w.touches(q, r) {
                continue;
            }
            let t = w.touch(q, r, step);
            if t.depth > 0.0 {
                q += t.normal * t.depth;
                moved = true;
            }
        }
        if !moved {
            break;
        }
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rules::colliders::ColliderShape;

    fn rect(half: Vec2, at: Vec2) -> Placed {
        let t = GlobalTransform::from_translation(at.extend(0.0));
        Placed::new(ColliderShape::Rect { half_size: half }, &t).unwrap()
    }

    /// A cup's corner: a floor 6 thick with its top at `y = 0` and a side 6 thick with its
    /// inner face at `x = 0`. A particle resting on the floor against the side and pushed into
    /// the side (and a little down) stays out of both, inside the cup, whichever wall comes first.
    #[test]
    fn a_particle_in_a_corner_is_held_by_both_walls() {
        let floor = rect(Vec2::new(50.0, 3.0), Vec2::new(40.0, -3.0));
        let side = rect(Vec2::new(3.0, 50.0), Vec2::new(-3.0, 40.0));
        let r = 3.0;
        let from = Vec2::new(r, r);
        for walls in [[floor, side], [side, floor]] {
            for push in [2.0, 5.0, 8.0, 12.0] {
                let to = from + Vec2::new(-push, -0.5);
                let end = held(from, to, r, &walls);
                assert!(
                    end.x >= r - 1e-4 && end.y >= r - 1e-4,
                    "pushed {push} into the side: held at {end}"
                );
                assert!(walls.iter().all(|w| !w.touches(end, r - 1e-3)), "{end}");
            }
        }
    }
}
