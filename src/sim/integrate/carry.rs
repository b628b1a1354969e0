//! Local space in the integrator's pass: each linked particle carried by its anchor's motion
//! this tick, chunk by chunk while the chunk is in cache.

use bevy::prelude::*;

use super::super::pool::AnchorMove;

/// Moving anchors up to which [`carry`] takes one branch-free pass over the chunk per anchor
/// (each particle carried or kept by a select, which vectorises); past it, one pass looking up
/// each particle's anchor.
const CARRY_PASSES: usize = 8;

/// `a` where `mask` is all ones, else `b` (bit for bit).
#[inline(always)]
fn pick(mask: u32, a: Vec2, b: Vec2) -> Vec2 {
    let one = |a: f32, b: f32| f32::from_bits((a.to_bits() & mask) | (b.to_bits() & !mask));
    Vec2::new(one(a.x, b.x), one(a.y, b.y))
}

/// Shifts one particle's place (`link` its anchor) by `by` if it follows `anchor`.
#[inline(always)]
fn shift_one(anchor: u16, by: Vec2, link: u16, p: &mut Vec2) {
    let mask = 0u32.wrapping_sub((link == anchor) as u32);
    *p = pick(mask, *p + by, *p);
}

/// Carries one particle (`link` its anchor) by `m` if it follows `anchor`: a select by bit
/// masks, so that the loop around it stays branch-free.
#[inline(always)]
fn carry_one(anchor: u16, m: &AnchorMove, link: u16, p: &mut Vec2, v: &mut Vec2) {
    let mask = 0u32.wrapping_sub((link == anchor) as u32);
    *p = pick(mask, m.point(*p), *p);
    *v = pick(mask, m.velocity(*v), *v);
}

/// Carries each linked particle by its anchor's motion (a link past `moves` is none), or every
/// particle by the turn in `fold`.
#[inline(always)]
pub(super) fn carry(
    position: &mut [Vec2],
    velocity: &mut [Vec2],
    links: &[u16],
    moves: &[AnchorMove],
    fold: Fold,
) {
    if let Fold::Turn(m) = fold {
        return turn_all(position, velocity, &m);
    }
    if links.is_empty() {
        return;
    }
    let moving = moves.iter().filter(|m| !m.is_still()).count();
    if moving > CARRY_PASSES {
        for ((p, v), &k) in position.iter_mut().zip(velocity.iter_mut()).zip(links) {
            if let Some(m) = moves.get(k as usize) {
                *p = m.point(*p);
                *v = m.velocity(*v);
            }
        }
        return;
    }
    for (k, m) in moves.iter().enumerate().filter(|(_, m)| !m.is_still()) {
        let k = k as u16;
        if let Some(shift) = m.shift() {
            // A translation leaves the velocities as they are: only the places are read.
            for (p, &l) in position.iter_mut().zip(links) {
                shift_one(k, shift, l, p);
            }
            continue;
        }
        for ((p, v), &l) in position.iter_mut().zip(velocity.iter_mut()).zip(links) {
            // A select by bit masks and a plain store: no conditional (scattered) writes.
            carry_one(k, m, l, p, v);
        }
    }
}

/// The motion of the one anchor every particle of a pool follows, done in the step itself: a
/// shift joins the step's constant term (no pass, no read of the links), a turn is one pass
/// with no select ([`turn_all`]).
#[derive(Clone, Copy)]
pub(super) enum Fold {
    None,
    Shift(Vec2),
    Turn(AnchorMove),
}

impl Fold {
    pub(super) fn of(m: &AnchorMove) -> Self {
        match m.shift() {
            _ if m.is_still() => Fold::None,
            Some(shift) => Fold::Shift(shift),
            None => Fold::Turn(*m),
        }
    }
}

/// What [`carry`] does this tick, from the anchors' moves, links and the one slot every link is
/// (if one): every particle following one anchor (or none), its motion joins the step.
pub(super) fn plan<'a>(
    taken: Option<(&'a [AnchorMove], &'a [u16], Option<u16>)>,
) -> (&'a [AnchorMove], &'a [u16], Fold) {
    match taken {
        Some((moves, _, Some(k))) => (&[], &[], moves.get(k as usize).map_or(Fold::None, Fold::of)),
        Some((moves, links, None)) => (moves, links, Fold::None),
        None => (&[], &[], Fold::None),
    }
}

/// Turns every particle with the anchor's motion `m` (all follow it: no select).
#[inline(always)]
fn turn_all(position: &mut [Vec2], velocity: &mut [Vec2], m: &AnchorMove) {
    for (p, v) in position.iter_mut().zip(velocity.iter_mut()) {
        *p = m.point(*p);
        *v = m.velocity(*v);
    }
}
