//! Local space in the pool: which emitter (anchor) each particle moves with, and where each
//! anchor was at the last tick and is drawn now. Kept only once a local-space emitter feeds the
//! pool: a pool without one has no column and pays nothing.

use bevy::prelude::*;

use super::ParticlePool;

/// The anchor index of a particle that moves with none.
pub(crate) const NO_ANCHOR: u16 = u16::MAX;

/// The most anchors a pool follows at once (local-space emitters feeding it): anchor indices
/// are 16 bits a particle.
pub const MAX_ANCHORS: usize = NO_ANCHOR as usize;

/// A place and a turn in the plane: where an anchor is, and how it is rotated (`turn` is
/// `(cos, sin)` of its angle).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// The anchor's origin, world units.
    pub origin: Vec2,
    /// Its rotation as a unit `(cos, sin)`.
    pub turn: Vec2,
}

impl Pose {
    /// The pose at `origin` turned by `turn` (normalised; a zero turn is no turn).
    pub fn new(origin: Vec2, turn: Vec2) -> Self {
        Self {
            origin,
            turn: turn.normalize_or(Vec2::X),
        }
    }

    /// A 2D pose from a 3D transform: its translation's x and y, its rotation about z.
    pub fn of(transform: &GlobalTransform) -> Self {
        let (_, rotation, translation) = transform.to_scale_rotation_translation();
        Self::new(translation.truncate(), (rotation * Vec3::X).truncate())
    }

    /// The motion from `self` to `to`: what carries a point fixed to the anchor at `self` to
    /// where it is fixed at `to`.
    pub fn motion_to(&self, to: &Pose) -> AnchorMove {
        let turn = to.turn.rotate(Vec2::new(self.turn.x, -self.turn.y));
        AnchorMove {
            from: self.origin,
            to: to.origin,
            turn,
            still: self == to,
        }
    }
}

/// An anchor's motion over a tick (or from its last tick to the frame drawn): points turn by
/// `turn` about `from` and move to `to`; velocities turn by `turn`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnchorMove {
    from: Vec2,
    to: Vec2,
    turn: Vec2,
    still: bool,
}

impl AnchorMove {
    /// No motion.
    pub const STILL: AnchorMove = AnchorMove {
        from: Vec2::ZERO,
        to: Vec2::ZERO,
        turn: Vec2::X,
        still: true,
    };

    /// The motion back.
    pub fn inverse(&self) -> AnchorMove {
        AnchorMove {
            from: self.to,
            to: self.from,
            turn: Vec2::new(self.turn.x, -self.turn.y),
            still: self.still,
        }
    }

    /// The motion's shift when it is a translation only (the anchor did not turn).
    #[inline]
    pub fn shift(&self) -> Option<Vec2> {
        (self.turn == Vec2::X).then(|| self.to - self.from)
    }

    /// Whether the anchor did not move.
    pub fn is_still(&self) -> bool {
        self.still
    }

    /// Where the point `p`, fixed to the anchor, is carried.
    #[inline]
    pub fn point(&self, p: Vec2) -> Vec2 {
        self.to + self.turn.rotate(p - self.from)
    }

    /// The velocity `v` turned with the anchor.
    #[inline]
    pub fn velocity(&self, v: Vec2) -> Vec2 {
        self.turn.rotate(v)
    }
}

/// One anchor a pool follows.
#[derive(Clone, Debug)]
pub(crate) struct AnchorSlot {
    /// The emitter that is the anchor (`None`: a free slot).
    pub emitter: Option<Entity>,
    /// Its pose at the last tick.
    pub pose: Pose,
    /// Its motion this tick, by which the integrator carries its particles.
    pub moved: AnchorMove,
    /// From its pose at the last tick to its pose in the frame drawn.
    pub drawn: AnchorMove,
    /// Whether an emitter claimed it this tick.
    pub seen: bool,
}

/// A pool's anchors and its particles' links to them.
#[derive(Clone, Debug, Default)]
pub(crate) struct Anchors {
    pub slots: Vec<AnchorSlot>,
    /// Per particle, its slot or [`NO_ANCHOR`].
    pub of: Vec<u16>,
    /// The slot new spawns take.
    pub spawning: u16,
    /// Each slot's motion this tick, for the integrator.
    pub moves: Vec<AnchorMove>,
    /// Whether any of `moves` moves (until the integrator took them).
    pub moving: bool,
    /// `Some(k)` when every particle's link is `k` (kept through spawns, found again once a
    /// tick when lost): the integrator then folds a translation of `k` into the step itself.
    pub all: Option<u16>,
}

impl Anchors {
    /// This tick's motions for the integrator, taken once (a second integration carries
    /// nothing): each slot's, the links, and the one slot every link is, if it is one.
    pub(crate) fn take_moves(&mut self) -> Option<(&[AnchorMove], &[u16], Option<u16>)> {
        if !self.moving {
            return None;
        }
        self.moving = false;
        Some((&self.moves, &self.of, self.all))
    }
}

impl ParticlePool {
    /// The slot of the local-space `emitter` now at `pose`, claimed for this tick (a new one
    /// when it has none: the first tick moves nothing); `None` when the pool already follows
    /// [`MAX_ANCHORS`]. Makes the links (every particle none) the first time.
    pub(crate) fn claim_anchor(&mut self, emitter: Entity, pose: Pose) -> Option<u16> {
        let (len, capacity) = (self.len(), self.capacity);
        let anchors = self.anchors.get_or_insert_with(|| {
            let mut of = Vec::with_capacity(capacity.max(len));
            of.resize(len, NO_ANCHOR);
            Box::new(Anchors {
                of,
                spawning: NO_ANCHOR,
                all: Some(NO_ANCHOR),
                ..default()
            })
        });
        let slots = &mut anchors.slots;
        let k = match slots.iter().position(|s| s.emitter == Some(emitter)) {
            Some(k) => k,
            None => {
                let free = slots.iter().position(|s| s.emitter.is_none());
                let k = free.unwrap_or(slots.len());
                if k >= MAX_ANCHORS {
                    return None;
                }
                let slot = AnchorSlot {
                    emitter: Some(emitter),
                    pose,
                    moved: AnchorMove::STILL,
                    drawn: AnchorMove::STILL,
                    seen: false,
                };
                match free {
                    Some(k) => slots[k] = slot,
                    None => slots.push(slot),
                }
                k
            }
        };
        let slot = &mut slots[k];
        if !slot.seen {
            slot.moved = slot.pose.motion_to(&pose);
            slot.pose = pose;
            slot.seen = true;
        }
        Some(k as u16)
    }

    /// Sets the anchor that the following spawns take ([`NO_ANCHOR`]: none).
    pub(crate) fn spawn_with_anchor(&mut self, slot: u16) {
        if let Some(a) = self.anchors.as_deref_mut() {
            a.spawning = slot;
        }
    }

    /// Ends the anchors' claims of this tick: frees the slots no emitter claimed (their
    /// particles go on in world space) and lays out each slot's motion for the integrator,
    /// which carries every local particle by it ([`carry`](Self::carry)).
    pub(crate) fn settle_anchors(&mut self) {
        let Some(a) = self.anchors.as_deref_mut() else {
            return;
        };
        a.moves.clear();
        for (k, slot) in a.slots.iter_mut().enumerate() {
            if slot.emitter.is_some() && !slot.seen {
                slot.emitter = None;
                let k = k as u16;
                a.of.iter_mut()
                    .filter(|l| **l == k)
                    .for_each(|l| *l = NO_ANCHOR);
                if a.all == Some(k) {
                    a.all = Some(NO_ANCHOR);
                }
            }
            if !slot.seen {
                slot.moved = AnchorMove::STILL;
            }
            slot.seen = false;
            a.moves.push(slot.moved);
        }
        a.moving = a.moves.iter().any(|m| !m.is_still());
        if a.all.is_none() {
            // Deaths may have left one link (a scan that mostly stops at the first mismatch).
            let first = a.of.first().copied().unwrap_or(NO_ANCHOR);
            a.all = a.of.iter().all(|&l| l == first).then_some(first);
        }
    }

    /// The motion back over this tick's motion of the anchor in `slot` (still for none): a
    /// particle its emitter makes where it is now starts back by it, so that this tick's carry
    /// puts it there.
    pub(crate) fn carry_back(&self, slot: u16) -> AnchorMove {
        self.anchors
            .as_deref()
            .and_then(|a| a.slots.get(slot as usize))
            .map_or(AnchorMove::STILL, |s| s.moved.inverse())
    }

    /// Bytes the links and the anchors hold (none without a local-space emitter).
    pub(super) fn anchor_bytes(&self) -> usize {
        self.anchors.as_deref().map_or(0, |a| {
            2 * a.of.capacity() + a.slots.capacity() * size_of::<AnchorSlot>()
        })
    }

    /// Particle `i`'s anchor slot, if it moves with one.
    pub(crate) fn anchor_of(&self, i: usize) -> Option<u16> {
        let k = *self.anchors.as_deref()?.of.get(i)?;
        (k != NO_ANCHOR).then_some(k)
    }

    /// The one anchor slot every particle's link is, when the pool knows it is one.
    #[cfg(test)]
    pub(crate) fn anchors_all(&self) -> Option<u16> {
        self.anchors.as_deref()?.all
    }

    /// How many particles move with an anchor.
    pub fn anchored(&self) -> usize {
        self.anchors
            .as_deref()
            .map_or(0, |a| a.of.iter().filter(|&&k| k != NO_ANCHOR).count())
    }

    /// Where particle `i` is seen from its anchor (its position in the anchor's frame), if it
    /// moves with one.
    pub fn local_position(&self, i: usize) -> Option<Vec2> {
        let a = self.anchors.as_deref()?;
        let pose = a.slots.get(self.anchor_of(i)? as usize)?.pose;
        let back = Vec2::new(pose.turn.x, -pose.turn.y);
        Some(back.rotate(self.position[i] - pose.origin))
    }

    /// Each anchor's motion from its last tick to the frame drawn, and the particles' links:
    /// what the renderer applies so that local particles are drawn with their anchor as it is
    /// drawn, not as it was at the tick. `None` when every anchor is drawn where it ticked.
    #[cfg(feature = "render")]
    pub(crate) fn drawn_anchors(&self) -> Option<(&[AnchorSlot], &[u16])> {
        let a = self.anchors.as_deref()?;
        a.slots
            .iter()
            .any(|s| !s.drawn.is_still())
            .then_some((&a.slots[..], &a.of[..]))
    }

    /// Sets where each anchor is drawn (from each emitter's pose this frame, `None` for one
    /// that is gone).
    pub(crate) fn set_drawn_anchors(&mut self, mut pose_of: impl FnMut(Entity) -> Option<Pose>) {
        let Some(a) = self.anchors.as_deref_mut() else {
            return;
        };
        for slot in &mut a.slots {
            slot.drawn = slot
                .emitter
                .and_then(&mut pose_of)
                .map_or(AnchorMove::STILL, |now| slot.pose.motion_to(&now));
        }
    }

    /// Whether the drawn poses differ from what `pose_of` gives (so that the pool is written
    /// only when they change).
    pub(crate) fn drawn_anchors_differ(
        &self,
        mut pose_of: impl FnMut(Entity) -> Option<Pose>,
    ) -> bool {
        let Some(a) = self.anchors.as_deref() else {
            return false;
        };
        a.slots.iter().any(|slot| {
            let now = slot
                .emitter
                .and_then(&mut pose_of)
                .map_or(AnchorMove::STILL, |now| slot.pose.motion_to(&now));
            now != slot.drawn
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::{DeathCause, Particle, PoolScratch};
    use super::*;

    #[test]
    fn links_stay_with_their_particles_through_every_move_of_the_pool() {
        let mut pool = ParticlePool::new(16);
        // No local-space emitter, no memory for links.
        assert_eq!(pool.anchor_bytes(), 0);
        let slot = pool.claim_anchor(Entity::PLACEHOLDER, Pose::new(Vec2::ZERO, Vec2::X));
        assert!(
            pool.anchor_bytes() >= 2 * 16,
            "a link a slot of the capacity"
        );
        for k in 0..8u32 {
            // Even serials move with the anchor.
            pool.spawn_with_anchor(if k.is_multiple_of(2) {
                slot.unwrap()
            } else {
                NO_ANCHOR
            });
            pool.spawn(Particle {
                position: Vec2::new(k as f32, 0.0),
                velocity: Vec2::ZERO,
                size: 1.0,
                life: 1.0 + k as f32,
                lifetime: 10.0,
                color: [255; 4],
            });
        }
        let linked_iff_even = |pool: &ParticlePool| {
            (0..pool.len())
                .all(|i| pool.anchor_of(i).is_some() == (pool.ids()[i].is_multiple_of(2)))
        };
        let order: Vec<u32> = (0..8).rev().collect();
        pool.permute(&order, &mut PoolScratch::default());
        assert!(linked_iff_even(&pool));
        pool.kill(1, DeathCause::Reaction);
        assert!(linked_iff_even(&pool));
        let causes: Vec<_> = (0..pool.len())
            .map(|i| (i % 3 == 0).then_some(DeathCause::Age))
            .collect();
        pool.compact(&causes);
        assert!(linked_iff_even(&pool) && pool.len() == 4);
        assert_eq!(
            pool.anchored(),
            (0..4).filter(|&i| pool.ids()[i].is_multiple_of(2)).count()
        );
        // The tick that claimed the anchor keeps it; one in which no emitter claims it lets
        // its particles go.
        let linked = pool.anchored();
        pool.settle_anchors();
        assert_eq!(pool.anchored(), linked);
        pool.settle_anchors();
        assert_eq!(pool.anchored(), 0);
    }

    #[test]
    fn a_motion_carries_a_fixed_point_and_turns_a_velocity() {
        let a = Pose::new(Vec2::new(10.0, 0.0), Vec2::X);
        let b = Pose::new(Vec2::new(0.0, 5.0), Vec2::Y);
        let m = a.motion_to(&b);
        // One unit right of the anchor at `a` is one unit up from it at `b`.
        assert!((m.point(Vec2::new(11.0, 0.0)) - Vec2::new(0.0, 6.0)).length() < 1e-6);
        assert!((m.velocity(Vec2::X) - Vec2::Y).length() < 1e-6);
        assert!(a.motion_to(&a).is_still() && !m.is_still());
        let p = Vec2::new(3.0, -2.0);
        assert!((m.inverse().point(m.point(p)) - p).length() < 1e-5);
    }
}
