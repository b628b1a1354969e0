//! `Apply`: the [`ReactionBuffer`] applied to the pools at once.

use bevy::prelude::*;

use super::buffer::{Effect, ReactionBuffer};
use crate::plugin::{IpsConfig, IpsTick};
use crate::sim::rng::stream_rng;
use crate::sim::{DeathCause, ParticlePool, ParticleTemplate, SystemRegistry};
use crate::stats::{IpsStats, RuleStats, TransformStats};

/// A particle to create: `(rank, target, source system, source index, position)`.
type PendingSpawn = (u32, usize, usize, u32, Vec2);

/// Scratch kept between ticks.
#[derive(Default)]
pub(crate) struct ApplyScratch {
    causes: Vec<Vec<Option<DeathCause>>>,
    spawns: Vec<PendingSpawn>,
    applied: Vec<u64>,
}

/// Applies every reaction of the tick: kills (once per particle, first rule wins), summed life
/// losses (death and transformation at 0), then the spawns of transformations and free spawns
/// through each pool's overflow policy. Updates the reaction and transformation statistics.
pub(crate) fn apply_reactions(
    config: Res<IpsConfig>,
    tick: Res<IpsTick>,
    registry: Res<SystemRegistry>,
    mut pools: Query<(&mut ParticlePool, &ParticleTemplate)>,
    mut buffer: ResMut<ReactionBuffer>,
    mut stats: ResMut<IpsStats>,
    mut scratch: Local<ApplyScratch>,
) {
    let buffer = &mut *buffer;
    let scratch = &mut *scratch;
    let ranks = buffer.ranks();
    let rank = |r: super::RuleId| ranks.get(r.0 as usize).copied().unwrap_or(u32::MAX);
    scratch.applied.clear();
    scratch.applied.resize(buffer.names.len(), 0);
    for (i, d) in buffer.detected.iter_mut().enumerate() {
        if i < scratch.applied.len() {
            scratch.applied[i] += *d;
        }
        *d = 0;
    }
    let systems = registry.len();
    scratch.causes.resize_with(systems, Vec::new);
    scratch.spawns.clear();
    let mut transforms: Vec<(usize, usize, u64)> = Vec::new();

    if !buffer.reactions.is_empty() {
        // A total order, so the result does not depend on the order rules wrote in.
        buffer.reactions.sort_unstable_by(|a, b| {
            let key = |r: &super::Reaction| {
                let (tag, amount, into) = match r.effect {
                    Effect::Kill { into } => (0u8, 0u32, into),
                    Effect::LoseLife { amount, into } => (1, amount.to_bits(), into),
                };
                (r.system, r.index, rank(r.rule), tag, amount, into)
            };
            key(a).cmp(&key(b))
        });
        for (s, causes) in scratch.causes.iter_mut().enumerate() {
            causes.clear();
            if let Ok((pool, _)) = pools.get(registry.entity(s)) {
                causes.resize(pool.len(), None);
            }
        }
        let mut start = 0;
        let list = &buffer.reactions;
        while start < list.len() {
            let (sys, idx) = (list[start].system, list[start].index);
            let mut end = start + 1;
            while end < list.len() && list[end].system == sys && list[end].index == idx {
                end += 1;
            }
            let group = &list[start..end];
            start = end;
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
            if let Some(k) = group
                .iter()
                .find(|r| matches!(r.effect, Effect::Kill { .. }))
            {
                let Effect::Kill { into } = k.effect else {
                    unreachable!()
                };
                scratch.causes[sys][i] = Some(DeathCause::Reaction);
                scratch.applied[k.rule.0 as usize] += 1;
                if let Some(t) = into {
                    scratch.spawns.push((rank(k.rule), t, sys, idx, position));
                    transforms.push((sys, t, 1));
                }
                continue;
            }
            // Only life losses: add them up (one per rule), in sorted order.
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
            let life = &mut pool.lives_mut()[i];
            *life -= total;
            if *life <= 0.0 {
                scratch.causes[sys][i] = Some(DeathCause::Reaction);
                if let Some(t) = into {
                    scratch
                        .spawns
                        .push((rank(group[0].rule), t, sys, idx, position));
                    transforms.push((sys, t, 1));
                }
            }
        }
        for (s, causes) in scratch.causes.iter().enumerate() {
            if causes.iter().any(Option::is_some)
                && let Ok((mut pool, _)) = pools.get_mut(registry.entity(s))
            {
                pool.compact(causes);
            }
        }
        buffer.reactions.clear();
    }

    for f in buffer.spawns.drain(..) {
        if f.system < systems && f.position.is_finite() {
            // Free spawns sort after transformations of the same rank, by position.
            scratch.spawns.push((
                rank(f.rule),
                f.system,
                usize::MAX,
                f.position.x.to_bits() ^ f.position.y.to_bits().rotate_left(16),
                f.position,
            ));
            scratch.applied[f.rule.0 as usize] += 1;
        }
    }
    if !scratch.spawns.is_empty() {
        scratch.spawns.sort_unstable_by(|a, b| {
            (a.1, a.0, a.2, a.3, a.4.x.to_bits(), a.4.y.to_bits()).cmp(&(
                b.1,
                b.0,
                b.2,
                b.3,
                b.4.x.to_bits(),
                b.4.y.to_bits(),
            ))
        });
        let mut current: Option<(usize, rand::rngs::Xoshiro256PlusPlus)> = None;
        for &(_, target, _, _, position) in &scratch.spawns {
            let Ok((mut pool, template)) = pools.get_mut(registry.entity(target)) else {
                continue;
            };
            if current.as_ref().is_none_or(|(t, _)| *t != target) {
                current = Some((
                    target,
                    stream_rng(config.seed, tick.0 ^ 0x5350_4157_4e00_0000, target as u64),
                ));
            }
            let rng = &mut current.as_mut().unwrap().1;
            let p = template.sample(position, rng);
            pool.spawn(p);
        }
    }

    // Statistics.
    for r in stats.reactions.iter_mut() {
        r.last = 0;
    }
    for (i, n) in scratch.applied.iter().enumerate() {
        let name = &buffer.names[i];
        let entry = match stats.reactions.iter().position(|r| &r.name == name) {
            Some(k) => &mut stats.reactions[k],
            None => {
                stats.reactions.push(RuleStats {
                    name: name.clone(),
                    ..default()
                });
                stats.reactions.last_mut().unwrap()
            }
        };
        // Variants of one rule (exact and probabilistic) share a name and a line.
        entry.last += *n;
        entry.total += *n;
    }
    for (from, to, n) in transforms {
        let (from, to) = (&registry.entries()[from].name, &registry.entries()[to].name);
        match stats
            .transforms
            .iter_mut()
            .find(|t| &t.from == from && &t.to == to)
        {
            Some(t) => t.total += n,
            None => stats.transforms.push(TransformStats {
                from: from.clone(),
                to: to.clone(),
                total: n,
            }),
        }
    }
}
