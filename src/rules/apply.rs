//! `Apply`: the [`ReactionBuffer`] applied to the pools at once.

use bevy::prelude::*;
use rand::rngs::Xoshiro256PlusPlus;

use super::buffer::{Effect, Reaction, ReactionBuffer, RuleId};
use super::counts::ReactionCounts;
use crate::config::IpsConfig;
use crate::math::rng::stream_rng;
use crate::schedule::IpsTick;
use crate::sim::{DeathCause, ParticlePool, ParticleTemplate, SystemRegistry};

/// A particle to create: a transformation's product or a free spawn. Spawns are made in the
/// order of [`sort_key`](Self::sort_key).
#[derive(Debug, Clone, Copy)]
struct PendingSpawn {
    /// The rank of the rule that made it.
    rank: u32,
    /// The system it is created in.
    target: usize,
    /// The system of the particle it replaces (`usize::MAX` for a free spawn).
    source: usize,
    /// The index of the particle it replaces (a hash of the position for a free spawn).
    index: u32,
    /// Where it appears.
    position: Vec2,
}

impl PendingSpawn {
    /// Target first, so that each target's spawns draw from one stream; then rank, source, index
    /// and position, a total order.
    fn sort_key(&self) -> (usize, u32, usize, u32, u32, u32) {
        (
            self.target,
            self.rank,
            self.source,
            self.index,
            self.position.x.to_bits(),
            self.position.y.to_bits(),
        )
    }
}

/// Scratch kept between ticks.
#[derive(Default)]
pub(crate) struct ApplyScratch {
    causes: Vec<Vec<Option<DeathCause>>>,
    spawns: Vec<PendingSpawn>,
    applied: Vec<u64>,
    transforms: Vec<(usize, usize)>,
}

type Pools<'w, 's> = Query<'w, 's, (&'static mut ParticlePool, &'static ParticleTemplate)>;

/// Applies every reaction of the tick: kills (once per particle, first rule wins), summed life
/// losses (death and transformation at 0), then the spawns of transformations and free spawns
/// through each pool's overflow policy. Updates the [`ReactionCounts`].
pub(crate) fn apply_reactions(
    config: Res<IpsConfig>,
    tick: Res<IpsTick>,
    registry: Res<SystemRegistry>,
    mut pools: Pools,
    mut buffer: ResMut<ReactionBuffer>,
    mut counts: ResMut<ReactionCounts>,
    mut scratch: Local<ApplyScratch>,
) {
    let buffer = &mut *buffer;
    let scratch = &mut *scratch;
    let ranks = buffer.ranks();
    let rank = |r: RuleId| ranks.get(r.0 as usize).copied().unwrap_or(u32::MAX);
    scratch.applied.clear();
    scratch.applied.resize(buffer.names.len(), 0);
    for (i, d) in buffer.detected.iter_mut().enumerate() {
        if i < scratch.applied.len() {
            scratch.applied[i] += *d;
        }
        *d = 0;
    }
    scratch.spawns.clear();
    scratch.transforms.clear();
    if !buffer.reactions.is_empty() {
        // A total order, so the result does not depend on the order rules wrote in.
        buffer
            .reactions
            .sort_unstable_by_key(|r| reaction_key(r, rank(r.rule)));
        apply_effects(&buffer.reactions, &registry, &mut pools, scratch, &rank);
        buffer.reactions.clear();
    }
    for f in buffer.spawns.drain(..) {
        if f.system < registry.len() && f.position.is_finite() {
            // Free spawns sort after transformations of the same rank, by position.
            scratch.spawns.push(PendingSpawn {
                rank: rank(f.rule),
                target: f.system,
                source: usize::MAX,
                index: f.position.x.to_bits() ^ f.position.y.to_bits().rotate_left(16),
                position: f.position,
            });
            scratch.applied[f.rule.0 as usize] += 1;
        }
    }
    let seed = (config.seed, tick.0 ^ 0x5350_4157_4e00_0000);
    spawn_pending(&mut scratch.spawns, &registry, &mut pools, seed);
    counts.record(
        &buffer.names,
        &scratch.applied,
        &scratch.transforms,
        &registry,
    );
}

/// The total order of a tick's reactions: by particle, then rule rank, then effect.
fn reaction_key(r: &Reaction, rank: u32) -> (usize, u32, u32, u8, u32, Option<usize>) {
    let (tag, amount, into) = match r.effect {
        Effect::Kill { into } => (0u8, 0u32, into),
        Effect::LoseLife { amount, into } => (1, amount.to_bits(), into),
    };
    (r.system, r.index, rank, tag, amount, into)
}

/// Marks the deaths and subtracts the life losses of the sorted `list`, queues the
/// transformations' spawns, then removes the dead from every pool.
fn apply_effects(
    list: &[Reaction],
    registry: &SystemRegistry,
    pools: &mut Pools,
    scratch: &mut ApplyScratch,
    rank: &impl Fn(RuleId) -> u32,
) {
    let systems = registry.len();
    scratch.causes.resize_with(systems, Vec::new);
    for (s, causes) in scratch.causes.iter_mut().enumerate() {
        causes.clear();
        if let Ok((pool, _)) = pools.get(registry.entity(s)) {
            causes.resize(pool.len(), None);
        }
    }
    for group in list.chunk_by(|a, b| a.system == b.system && a.index == b.index) {
        let (sys, idx) = (group[0].system, group[0].index);
        if sys >= systems {
            continue;
        }
        let Ok((mut pool, _)) = pools.get_mut(registry.entity(sys)) else {
            continue;
        };
        let i = idx as usize;
        if i >= pool.len() {
            continue;
        }
        let position = pool.positions()[i];
        let Some((rule, into)) = particle_outcome(group, &mut pool.lives_mut()[i], scratch) else {
            continue;
        };
        scratch.causes[sys][i] = Some(DeathCause::Reaction);
        if let Some(target) = into {
            scratch.spawns.push(PendingSpawn {
                rank: rank(rule),
                target,
                source: sys,
                index: idx,
                position,
            });
            scratch.transforms.push((sys, target));
        }
    }
    for (s, causes) in scratch.causes.iter().enumerate() {
        if causes.iter().any(Option::is_some)
            && let Ok((mut pool, _)) = pools.get_mut(registry.entity(s))
        {
            pool.compact(causes);
        }
    }
}

/// What the reactions in `group` (one particle's, sorted) do to it: the first kill wins;
/// otherwise its life losses add up (one per rule) and it dies at zero life. Returns the rule
/// that decided its death and the system it turns into, or `None` if it lives.
fn particle_outcome(
    group: &[Reaction],
    life: &mut f32,
    scratch: &mut ApplyScratch,
) -> Option<(RuleId, Option<usize>)> {
    if let Some(k) = group
        .iter()
        .find(|r| matches!(r.effect, Effect::Kill { .. }))
    {
        let Effect::Kill { into } = k.effect else {
            unreachable!()
        };
        scratch.applied[k.rule.0 as usize] += 1;
        return Some((k.rule, into));
    }
    let mut total = 0.0f32;
    let mut last_rule = None;
    let mut into = None;
    for r in group {
        if last_rule == Some(r.rule) {
            continue;
        }
        last_rule = Some(r.rule);
        if let Effect::LoseLife { amount, into: t } = r.effect {
            total += amount.max(0.0);
            into = into.or(t);
            scratch.applied[r.rule.0 as usize] += 1;
        }
    }
    *life -= total;
    (*life <= 0.0).then_some((group[0].rule, into))
}

/// Creates the pending spawns in [`PendingSpawn::sort_key`] order, each target drawing from one
/// stream keyed by (seed, tick) and the target.
fn spawn_pending(
    spawns: &mut [PendingSpawn],
    registry: &SystemRegistry,
    pools: &mut Pools,
    (seed, tick_key): (u64, u64),
) {
    spawns.sort_unstable_by_key(PendingSpawn::sort_key);
    let mut current: Option<(usize, Xoshiro256PlusPlus)> = None;
    for s in spawns.iter() {
        let Ok((mut pool, template)) = pools.get_mut(registry.entity(s.target)) else {
            continue;
        };
        if current.as_ref().is_none_or(|(t, _)| *t != s.target) {
            current = Some((s.target, stream_rng(seed, tick_key, s.target as u64)));
        }
        let rng = &mut current.as_mut().unwrap().1;
        let p = template.sample(s.position, rng);
        pool.spawn(p);
    }
}

#[cfg(test)]
mod tests {
    use super::{ApplyScratch, particle_outcome};
    use crate::rules::buffer::{Effect, Reaction, RuleId};

    fn reaction(rule: u16, effect: Effect) -> Reaction {
        Reaction {
            system: 0,
            index: 0,
            rule: RuleId(rule),
            effect,
        }
    }

    fn scratch(rules: usize) -> ApplyScratch {
        ApplyScratch {
            applied: vec![0; rules],
            ..Default::default()
        }
    }

    #[test]
    fn the_first_kill_wins_over_life_losses() {
        let group = [
            reaction(2, Effect::Kill { into: Some(1) }),
            reaction(3, Effect::Kill { into: None }),
            reaction(
                4,
                Effect::LoseLife {
                    amount: 5.0,
                    into: None,
                },
            ),
        ];
        let (mut life, mut s) = (10.0, scratch(5));
        assert_eq!(
            particle_outcome(&group, &mut life, &mut s),
            Some((RuleId(2), Some(1)))
        );
        assert_eq!(life, 10.0, "a killed particle loses no life");
        assert_eq!(s.applied, [0, 0, 1, 0, 0], "only the winning rule reacted");
    }

    #[test]
    fn life_losses_add_up_once_per_rule_and_kill_at_zero() {
        let lose = |rule, amount, into| reaction(rule, Effect::LoseLife { amount, into });
        // Rule 1 twice (two partners touching): it counts once.
        let group = [
            lose(1, 0.75, Some(2)),
            lose(1, 0.75, Some(2)),
            lose(3, 0.5, None),
        ];
        let (mut life, mut s) = (2.0, scratch(4));
        assert_eq!(particle_outcome(&group, &mut life, &mut s), None);
        assert_eq!(life, 0.75);
        assert_eq!(s.applied, [0, 1, 0, 1]);
        let (mut life, mut s) = (1.25, scratch(4));
        assert_eq!(
            particle_outcome(&group, &mut life, &mut s),
            Some((RuleId(1), Some(2))),
            "at zero life it dies and turns into the first rule's target"
        );
    }
}
