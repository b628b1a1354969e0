//! Running the built-in [`ReactionRules`](super::ReactionRules): contact triggers read the
//! [`ContactSet`], probabilistic triggers the grid's counts.

use bevy::prelude::*;

use super::buffer::{Effect, ReactionBuffer, RuleId};
use super::rule::{Kernel, LifeLoss, Trigger};
use super::rules::{ReactionRules, ResolvedRule};
use crate::detect::{ContactRequests, ContactSet, DetectionMethod, ParticleGrid};
use crate::plugin::{IpsConfig, IpsTick};
use crate::sim::rng::CounterRng;
use crate::sim::{ParticlePool, SystemRegistry};

/// Scratch kept between ticks so that rules allocate nothing once warm.
#[derive(Default)]
pub(crate) struct RuleScratch {
    hits: Vec<u32>,
    marks: Vec<u64>,
    fired: Vec<(u32, f32)>,
    parts: Vec<Vec<(u32, f32)>>,
    total: Vec<f32>,
    partner: Vec<f32>,
    prob: Vec<f32>,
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
    let mut totals_ready = false;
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
                scratch.hits.clear();
                for &(p, _) in &r.partners {
                    let Some(list) = contacts.between(r.subject, p) else {
                        continue;
                    };
                    let partner = pools.get(registry.entity(p)).ok();
                    for (i, j) in list {
                        if let (Some(w), Some(partner)) = (within, partner)
                            && subject.positions()[i as usize]
                                .distance_squared(partner.positions()[j as usize])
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
                // Each subject particle fires once, however many partners it touches: mark it in
                // a bitset, then visit the marks in index order.
                let words = subject.len().div_ceil(64);
                scratch.marks.clear();
                scratch.marks.resize(words, 0);
                for &i in &scratch.hits {
                    scratch.marks[i as usize / 64] |= 1 << (i % 64);
                }
                for (w, &bits) in scratch.marks.iter().enumerate() {
                    let mut bits = bits;
                    while bits != 0 {
                        let i = (w * 64) as u32 + bits.trailing_zeros();
                        bits &= bits - 1;
                        emit(&mut buffer, r, rid, subject, i, 1.0);
                    }
                }
            }
            Trigger::Probability { kernel } => {
                if !totals_ready {
                    totals(&grid, &mut scratch.total);
                    totals_ready = true;
                }
                probability_field(
                    &grid,
                    r,
                    kernel,
                    &scratch.total,
                    &mut scratch.partner,
                    &mut scratch.prob,
                );
                let rng = CounterRng::new(config.seed, tick.0, 0x5255_4c45_0000 + id as u64);
                let keys = grid.keys(r.subject);
                if !r.kill && r.lose.is_none() {
                    // Detect only: the same draws, counted without listing them.
                    let n = count_triggers(keys, &scratch.prob, &rng);
                    buffer.detected_n(rid, n);
                    continue;
                }
                draw_triggers(
                    keys,
                    &scratch.prob,
                    &rng,
                    &mut scratch.fired,
                    &mut scratch.parts,
                );
                for &(i, p) in &scratch.fired {
                    emit(&mut buffer, r, rid, subject, i, p);
                }
            }
        }
    }
}

/// Particles of a system per parallel chunk of probability draws.
const DRAW_CHUNK: usize = 32 * 1024;

/// Every particle `i` (cell `keys[i]`) fires with probability `prob[cell]`: the list of
/// `(i, p)` that fired, in index order. Counter-based draws make the chunks independent, so large
/// systems are drawn in parallel with the same result.
fn draw_triggers(
    keys: &[u32],
    prob: &[f32],
    rng: &CounterRng,
    fired: &mut Vec<(u32, f32)>,
    parts: &mut Vec<Vec<(u32, f32)>>,
) {
    fired.clear();
    let draw = |start: usize, keys: &[u32], out: &mut Vec<(u32, f32)>| {
        for (k, &c) in keys.iter().enumerate() {
            let p = prob[c as usize];
            let i = start + k;
            if p > 0.0 && rng.uniform(i as u64) < p {
                out.push((i as u32, p));
            }
        }
    };
    if keys.len() < 2 * DRAW_CHUNK {
        draw(0, keys, fired);
        return;
    }
    let chunks = keys.len().div_ceil(DRAW_CHUNK);
    parts.resize_with(chunks.max(parts.len()), Vec::new);
    bevy::tasks::ComputeTaskPool::get().scope(|scope| {
        for (c, (chunk, part)) in keys.chunks(DRAW_CHUNK).zip(parts.iter_mut()).enumerate() {
            let draw = &draw;
            scope.spawn(async move {
                part.clear();
                draw(c * DRAW_CHUNK, chunk, part);
            });
        }
    });
    for part in parts.iter().take(chunks) {
        fired.extend_from_slice(part);
    }
}

/// How many particles [`draw_triggers`] would list.
fn count_triggers(keys: &[u32], prob: &[f32], rng: &CounterRng) -> u64 {
    let count = |start: usize, keys: &[u32]| -> u64 {
        keys.iter()
            .enumerate()
            .map(|(k, &c)| (rng.uniform((start + k) as u64) < prob[c as usize]) as u64)
            .sum()
    };
    if keys.len() < 2 * DRAW_CHUNK {
        return count(0, keys);
    }
    bevy::tasks::ComputeTaskPool::get()
        .scope(|scope| {
            for (c, chunk) in keys.chunks(DRAW_CHUNK).enumerate() {
                let count = &count;
                scope.spawn(async move { count(c * DRAW_CHUNK, chunk) });
            }
        })
        .into_iter()
        .sum()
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

/// The count of all systems in every cell.
fn totals(grid: &ParticleGrid, total: &mut Vec<f32>) {
    total.clear();
    total.resize(grid.cells(), 0.0);
    for s in 0..grid.systems() {
        for (t, w) in total.iter_mut().zip(grid.starts(s).windows(2)) {
            *t += (w[1] - w[0]) as f32;
        }
    }
}

/// `prob[c]` = the trigger probability of a particle in cell `c`.
fn probability_field(
    grid: &ParticleGrid,
    r: &ResolvedRule,
    kernel: &Kernel,
    total: &[f32],
    partner: &mut Vec<f32>,
    prob: &mut Vec<f32>,
) {
    let cells = grid.cells();
    partner.clear();
    partner.resize(cells, 0.0);
    for &(p, w) in &r.partners {
        for (v, s) in partner.iter_mut().zip(grid.starts(p).windows(2)) {
            *v += w * (s[1] - s[0]) as f32;
        }
    }
    prob.clear();
    prob.resize(cells, 0.0);
    let (cols, rows) = (grid.cols() as i32, grid.rows() as i32);
    if kernel.taps.len() == 1 && kernel.taps[0].offset == IVec2::ZERO {
        let t = kernel.taps[0];
        for ((pr, pa), to) in prob.iter_mut().zip(partner.iter()).zip(total) {
            let den = t.total_weight * to;
            *pr = if den > 0.0 {
                (t.partner_weight * pa / den).min(1.0)
            } else {
                0.0
            };
        }
        return;
    }
    for y in 0..rows {
        for x in 0..cols {
            let (mut num, mut den) = (0.0f32, 0.0f32);
            for t in &kernel.taps {
                let (nx, ny) = (x + t.offset.x, y + t.offset.y);
                if nx < 0 || ny < 0 || nx >= cols || ny >= rows {
                    continue;
                }
                let c = (ny * cols + nx) as usize;
                num += t.partner_weight * partner[c];
                den += t.total_weight * total[c];
            }
            prob[(y * cols + x) as usize] = if den > 0.0 { (num / den).min(1.0) } else { 0.0 };
        }
    }
}
