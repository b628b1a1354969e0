//! Running the built-in [`ReactionRules`](super::ReactionRules): contact triggers read the
//! [`ContactSet`], probabilistic triggers the grid's counts.

use bevy::prelude::*;

use super::buffer::{Effect, ReactionBuffer, RuleId};
use super::draws::{count_triggers, draw_triggers};
use super::field::TriggerField;
use super::rule::{LifeLoss, Trigger};
use super::rules::{ReactionRules, ResolvedRule};
use crate::config::{DetectionMethod, IpsConfig};
use crate::detect::{ContactRequests, ContactSet, ParticleGrid};
use crate::math::rng::CounterRng;
use crate::schedule::IpsTick;
use crate::sim::{ParticlePool, SystemRegistry};

/// Scratch kept between ticks so that rules allocate nothing once warm.
#[derive(Default)]
pub(crate) struct RuleScratch {
    hits: Vec<u32>,
    marks: Vec<u64>,
    fired: Vec<(u32, f32)>,
    parts: Vec<Vec<(u32, f32)>>,
    field: TriggerField,
}

/// `BuildGrid`: resolves the rules if they or the systems changed, tells detection which pairs
/// the contact rules need, and registers the rule names in the buffer.
pub(crate) fn prepare_rules(
    method: Res<DetectionMethod>,
    registry: Res<SystemRegistry>,
    mut rules: ResMut<ReactionRules>,
    mut requests: ResMut<ContactRequests>,
    mut buffer: ResMut<ReactionBuffer>,
) {
    let changed = rules.refresh(&registry);
    let kind = method.kind();
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    for (_, rule, r) in rules.resolved() {
        if matches!(rule.trigger, Trigger::Contact { .. }) && ReactionRules::runs_under(rule, kind)
        {
            for &(p, _) in &r.partners {
                pairs.push((r.subject.min(p), r.subject.max(p)));
            }
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    if requests.from_rules != pairs {
        requests.from_rules = pairs;
    }
    if changed || buffer.builtin != rules.rules().len() {
        let user: Vec<String> = buffer.names[buffer.builtin.min(buffer.names.len())..].to_vec();
        buffer.names = rules.rules().iter().map(|r| r.name.clone()).collect();
        buffer.builtin = buffer.names.len();
        for u in user {
            if !buffer.names.contains(&u) {
                buffer.names.push(u);
            }
        }
    }
}

/// `Interact`: every built-in rule that runs under the current method writes its reactions.
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_builtin_rules(
    config: Res<IpsConfig>,
    tick: Res<IpsTick>,
    method: Res<DetectionMethod>,
    registry: Res<SystemRegistry>,
    grid: Res<ParticleGrid>,
    contacts: Res<ContactSet>,
    rules: Res<ReactionRules>,
    pools: Query<&ParticlePool>,
    mut buffer: ResMut<ReactionBuffer>,
    mut scratch: Local<RuleScratch>,
) {
    let kind = method.kind();
    if kind.is_none() || grid.systems() != registry.len() {
        return;
    }
    let scratch = &mut *scratch;
    scratch.field.new_tick();
    for (id, rule, r) in rules.resolved() {
        if !ReactionRules::runs_under(rule, kind) {
            continue;
        }
        let Ok(subject) = pools.get(registry.entity(r.subject)) else {
            continue;
        };
        let rid = RuleId(id as u16);
        match &rule.trigger {
            Trigger::Contact { within } => {
                let partner = |p: usize| pools.get(registry.entity(p)).ok();
                contact_hits(r, *within, subject, &partner, &contacts, scratch);
                for i in marked(&mut scratch.marks, &scratch.hits, subject.len()) {
                    emit(&mut buffer, r, rid, subject, i, 1.0);
                }
            }
            Trigger::Probability { kernel } => {
                scratch.field.compute(&grid, r, kernel);
                let rng = CounterRng::new(config.seed, tick.0, 0x5255_4c45_0000 + id as u64);
                let keys = grid.keys(r.subject);
                let prob = &scratch.field.prob;
                if !r.kill && r.lose.is_none() {
                    // Detect only: the same draws, counted without listing them.
                    buffer.detected_n(rid, count_triggers(keys, prob, &rng));
                    continue;
                }
                draw_triggers(keys, prob, &rng, &mut scratch.fired, &mut scratch.parts);
                for &(i, p) in &scratch.fired {
                    emit(&mut buffer, r, rid, subject, i, p);
                }
            }
        }
    }
}

/// The subject particles of rule `r` in this tick's contacts (a particle once per contact, both
/// sides of a same-system pair), into `scratch.hits`. With `within`, only contacts whose centres
/// are at most that far apart.
fn contact_hits<'a>(
    r: &ResolvedRule,
    within: Option<f32>,
    subject: &ParticlePool,
    partner: &impl Fn(usize) -> Option<&'a ParticlePool>,
    contacts: &ContactSet,
    scratch: &mut RuleScratch,
) {
    scratch.hits.clear();
    for &(p, _) in &r.partners {
        let Some(list) = contacts.between(r.subject, p) else {
            continue;
        };
        let partner = partner(p);
        for (i, j) in list {
            if let (Some(w), Some(partner)) = (within, partner)
                && subject.positions()[i as usize].distance_squared(partner.positions()[j as usize])
                    > w * w
            {
                continue;
            }
            scratch.hits.push(i);
            if p == r.subject {
                scratch.hits.push(j);
            }
        }
    }
}

/// Each of `hits` once, in index order, however often it appears: marked in the bitset `marks`
/// (kept between ticks) for a pool of `len` particles.
fn marked<'m>(marks: &'m mut Vec<u64>, hits: &[u32], len: usize) -> impl Iterator<Item = u32> + 'm {
    marks.clear();
    marks.resize(len.div_ceil(64), 0);
    for &i in hits {
        marks[i as usize / 64] |= 1 << (i % 64);
    }
    marks.iter().enumerate().flat_map(|(w, &bits)| {
        let mut bits = bits;
        core::iter::from_fn(move || {
            (bits != 0).then(|| {
                let i = (w * 64) as u32 + bits.trailing_zeros();
                bits &= bits - 1;
                i
            })
        })
    })
}

fn emit(
    buffer: &mut ReactionBuffer,
    r: &ResolvedRule,
    rid: RuleId,
    subject: &ParticlePool,
    i: u32,
    p: f32,
) {
    if r.kill {
        buffer.push(r.subject, i, rid, Effect::Kill { into: r.into });
    } else if let Some(loss) = r.lose {
        let lifetime = subject.lifetimes()[i as usize];
        let amount = match loss {
            LifeLoss::Seconds(s) => s,
            LifeLoss::FractionOfLifetime(f) => f * lifetime,
            LifeLoss::ProbabilityTimesLifetime => p * lifetime,
        };
        buffer.push(
            r.subject,
            i,
            rid,
            Effect::LoseLife {
                amount,
                into: r.into,
            },
        );
    } else {
        buffer.detected(rid);
    }
}
