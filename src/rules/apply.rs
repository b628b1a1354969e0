//! `Apply`: the [`ReactionBuffer`] applied to the pools at once.

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use rand::rngs::Xoshiro256PlusPlus;

use super::buffer::{Notice, Reaction, ReactionBuffer, ReactionEffect, RuleId};
use super::counts::ReactionCounts;
use crate::config::IpsConfig;
use crate::math::rng::stream_rng;
use crate::schedule::IpsTick;
use crate::sim::{DeathCause, ParticlePool, ParticleSystemRegistry, ParticleTemplate};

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
    /// The spawn rank of the particle it replaces ([`ParticlePool::spawn_rank`]; a hash of the
    /// position for a free spawn): an identity, so the order does not depend on the pool's.
    order: u32,
    /// Where it appears.
    position: Vec2,
}

impl PendingSpawn {
    /// Target first, so that each target's spawns draw from one stream; then rank, source, the
    /// replaced particle's identity and position, a total order.
    fn sort_key(&self) -> (usize, u32, usize, u32, u32, u32) {
        (
            self.target,
            self.rank,
            self.source,
            self.order,
            self.position.x.to_bits(),
            self.position.y.to_bits(),
        )
    }
}

/// Scratch kept between ticks (a resource, so that the memory report reads its size when asked).
#[derive(Resource, Default)]
pub(crate) struct ApplyScratch {
    causes: Vec<Vec<Option<DeathCause>>>,
    spawns: Vec<PendingSpawn>,
    applied: Vec<u64>,
    transforms: Vec<(usize, usize)>,
    ranks: Vec<u32>,
    user: Vec<usize>,
}

impl ApplyScratch {
    /// Bytes held.
    pub(super) fn bytes(&self) -> usize {
        self.causes.iter().map(Vec::capacity).sum::<usize>()
            + core::mem::size_of::<PendingSpawn>() * self.spawns.capacity()
            + 8 * self.applied.capacity()
            + 16 * self.transforms.capacity()
    }
}

type Pools<'w, 's> = Query<'w, 's, (&'static mut ParticlePool, &'static ParticleTemplate)>;

/// Applies every reaction of the tick: each particle's first rule in rank order decides (a kill,
/// or a life loss with death and transformation at 0), then the spawns of transformations and
/// free spawns through each pool's overflow policy. Updates the [`ReactionCounts`].
pub(crate) fn apply_reactions(
    mut w: ApplyWorld,
    mut buffer: ResMut<ReactionBuffer>,
    mut counts: ResMut<ReactionCounts>,
    mut scratch: ResMut<ApplyScratch>,
) {
    let buffer = &mut *buffer;
    let scratch = &mut *scratch;
    let registry = &*w.registry;
    refuse_bad_writes(buffer, &mut counts, registry.len());
    buffer.ranks_into(&mut scratch.ranks, &mut scratch.user);
    let ranks = core::mem::take(&mut scratch.ranks);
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
        let tell = Tell {
            notify: &buffer.notify,
            notices: &mut buffer.notices,
        };
        apply_reaction_effects(
            &buffer.reactions,
            registry,
            &mut w.pools,
            scratch,
            &rank,
            tell,
        );
        buffer.reactions.clear();
    }
    queue_free_spawns(buffer, scratch, &rank, registry.len());
    let seed = (w.config.seed, w.tick.0 ^ 0x5350_4157_4e00_0000);
    spawn_pending(&mut scratch.spawns, registry, &mut w.pools, seed);
    counts.record(
        &buffer.names,
        &scratch.applied,
        &scratch.transforms,
        registry,
    );
    scratch.ranks = ranks;
}

/// What applying the reactions reads and writes besides the buffer.
#[derive(SystemParam)]
pub(crate) struct ApplyWorld<'w, 's> {
    config: Res<'w, IpsConfig>,
    tick: Res<'w, IpsTick>,
    registry: Res<'w, ParticleSystemRegistry>,
    pools: Pools<'w, 's>,
}

/// Drops the buffer's writes that name a system, target or rule that does not exist, counted in
/// `counts.refused` (logged once).
fn refuse_bad_writes(buffer: &mut ReactionBuffer, counts: &mut ReactionCounts, systems: usize) {
    let refused = buffer.refuse_bad(systems);
    if refused > 0 {
        if counts.refused == 0 {
            error!(
                "bevy_ips: {refused} reaction buffer writes refused this tick: a system or a \
                 target past the {systems} systems, or a rule id never registered (counted in \
                 ReactionCounts::refused; logged once)"
            );
        }
        counts.refused += refused;
    }
}

/// The tick's free spawns into the pending spawns (after transformations of the same rank, by
/// position), counted and told to the game as their rules ask.
fn queue_free_spawns(
    buffer: &mut ReactionBuffer,
    scratch: &mut ApplyScratch,
    rank: &impl Fn(RuleId) -> u32,
    systems: usize,
) {
    for f in buffer.spawns.drain(..) {
        if f.system < systems && f.position.is_finite() {
            // Free spawns sort after transformations of the same rank, by position.
            scratch.spawns.push(PendingSpawn {
                rank: rank(f.rule),
                target: f.system,
                source: usize::MAX,
                order: f.position.x.to_bits() ^ f.position.y.to_bits().rotate_left(16),
                position: f.position,
            });
            scratch.applied[f.rule.0 as usize] += 1;
            if buffer.notify.get(f.rule.0 as usize) == Some(&true) {
                buffer.notices.push(Notice {
                    rule: f.rule,
                    system: f.system,
                    position: f.position,
                    died: false,
                    into: None,
                });
            }
        }
    }
}

/// The total order of a tick's reactions: by particle, then rule rank, then effect.
fn reaction_key(r: &Reaction, rank: u32) -> (usize, u32, u32, u8, u32, Option<usize>) {
    let (tag, amount, into) = match r.effect {
        ReactionEffect::Kill { into } => (0u8, 0u32, into),
        ReactionEffect::LoseLife { amount, into } => (1, amount.to_bits(), into),
    };
    (r.system, r.index, rank, tag, amount, into)
}

/// The rules that notify the game, and where their reactions are recorded.
struct Tell<'a> {
    notify: &'a [bool],
    notices: &'a mut Vec<Notice>,
}

/// Marks the deaths and subtracts the life losses of the sorted `list`, queues the
/// transformations' spawns, records the reactions of rules that notify, then removes the dead
/// from every pool.
fn apply_reaction_effects(
    list: &[Reaction],
    registry: &ParticleSystemRegistry,
    pools: &mut Pools,
    scratch: &mut ApplyScratch,
    rank: &impl Fn(RuleId) -> u32,
    tell: Tell,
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
        let (position, order) = (pool.positions()[i], pool.spawn_rank(i));
        let outcome = particle_outcome(group, &mut pool.lives_mut()[i], scratch);
        let first = &group[0];
        if !first.pair_partner && tell.notify.get(first.rule.0 as usize) == Some(&true) {
            tell.notices.push(Notice {
                rule: first.rule,
                system: sys,
                position,
                died: outcome.is_some(),
                into: outcome.and_then(|(_, into)| into),
            });
        }
        let Some((rule, into)) = outcome else {
            continue;
        };
        scratch.causes[sys][i] = Some(DeathCause::Reaction);
        if let Some(target) = into {
            scratch.spawns.push(PendingSpawn {
                rank: rank(rule),
                target,
                source: sys,
                order,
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

/// What the reactions in `group` (one particle's, sorted by rank) do to it: the first rule
/// decides, whatever the others wrote — its kill, or its life loss (once, however many times the
/// rule wrote it), with death at zero life. Returns the rule and the system it turns into if it
/// dies, `None` if it lives.
fn particle_outcome(
    group: &[Reaction],
    life: &mut f32,
    scratch: &mut ApplyScratch,
) -> Option<(RuleId, Option<usize>)> {
    let first = group.first()?;
    if !first.pair_partner {
        scratch.applied[first.rule.0 as usize] += 1;
    }
    // The group is sorted by (rank, effect): a kill of the first rule comes before its losses.
    match first.effect {
        ReactionEffect::Kill { into } => Some((first.rule, into)),
        ReactionEffect::LoseLife { amount, into } => {
            *life -= amount.max(0.0);
            (*life <= 0.0).then_some((first.rule, into))
        }
    }
}

/// Creates the pending spawns in [`PendingSpawn::sort_key`] order, each target drawing from one
/// stream keyed by (seed, tick) and the target.
fn spawn_pending(
    spawns: &mut [PendingSpawn],
    registry: &ParticleSystemRegistry,
    pools: &mut Pools,
    (seed, tick_key): (u64, u64),
) {
    spawns.sort_unstable_by_key(PendingSpawn::sort_key);
    // One batch a target, drawing from one stream; a full pool that drops new particles takes
    // none and counts them without a draw.
    for group in spawns.chunk_by(|a, b| a.target == b.target) {
        let target = group[0].target;
        let Some(entity) = registry.entries().get(target).map(|e| e.entity) else {
            continue;
        };
        let Ok((mut pool, template)) = pools.get_mut(entity) else {
            continue;
        };
        let mut rng: Xoshiro256PlusPlus = stream_rng(seed, tick_key, target as u64);
        let mut at = group.iter().map(|s| s.position);
        pool.spawn_batch(group.len(), || {
            template.sample(at.next().unwrap_or_default(), &mut rng)
        });
    }
}

#[cfg(test)]
mod tests {
    use super::{ApplyScratch, particle_outcome};
    use crate::rules::buffer::{Reaction, ReactionEffect, RuleId};

    fn reaction(rule: u16, effect: ReactionEffect) -> Reaction {
        Reaction {
            system: 0,
            index: 0,
            rule: RuleId(rule),
            effect,
            pair_partner: false,
        }
    }

    fn scratch(rules: usize) -> ApplyScratch {
        ApplyScratch {
            applied: vec![0; rules],
            ..Default::default()
        }
    }

    fn lose(rule: u16, amount: f32, into: Option<usize>) -> Reaction {
        reaction(rule, ReactionEffect::LoseLife { amount, into })
    }

    #[test]
    fn the_first_rule_wins_whatever_the_others_do() {
        // A life loss ranked first beats a later kill.
        let group = [
            lose(1, 0.5, None),
            reaction(2, ReactionEffect::Kill { into: Some(1) }),
            lose(3, 5.0, None),
        ];
        let (mut life, mut s) = (2.0, scratch(4));
        assert_eq!(particle_outcome(&group, &mut life, &mut s), None);
        assert_eq!(life, 1.5, "only the first rule's loss");
        assert_eq!(s.applied, [0, 1, 0, 0], "only the winning rule reacted");
        // A kill ranked first: no life is lost.
        let group = [
            reaction(2, ReactionEffect::Kill { into: Some(1) }),
            lose(4, 5.0, None),
        ];
        let (mut life, mut s) = (10.0, scratch(5));
        assert_eq!(
            particle_outcome(&group, &mut life, &mut s),
            Some((RuleId(2), Some(1)))
        );
        assert_eq!(life, 10.0);
    }

    #[test]
    fn a_rule_written_twice_counts_once_and_kills_at_zero() {
        // Rule 1 twice (two partners touching): it counts and takes life once.
        let group = [lose(1, 0.75, Some(2)), lose(1, 0.75, Some(2))];
        let (mut life, mut s) = (2.0, scratch(2));
        assert_eq!(particle_outcome(&group, &mut life, &mut s), None);
        assert_eq!((life, s.applied[1]), (1.25, 1));
        let (mut life, mut s) = (0.5, scratch(2));
        assert_eq!(
            particle_outcome(&group, &mut life, &mut s),
            Some((RuleId(1), Some(2))),
            "at zero life it dies and turns into the rule's target"
        );
    }

    #[test]
    fn a_pair_partner_is_applied_but_not_counted() {
        let mut partner = reaction(0, ReactionEffect::Kill { into: None });
        partner.pair_partner = true;
        let (mut life, mut s) = (1.0, scratch(1));
        assert!(particle_outcome(&[partner], &mut life, &mut s).is_some());
        assert_eq!(s.applied, [0]);
    }
}
