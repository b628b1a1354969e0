//! Running the built-in [`ReactionRules`](super::ReactionRules): contact triggers read the
//! [`ContactSet`], probabilistic triggers the grid's counts.

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;

use super::buffer::{ReactionBuffer, ReactionEffect, RuleId};
use super::draws::{count_triggers, draw_triggers};
use super::hits::{mark_contact_hits, marked};
use super::matching::{Candidate, Claims, match_pairs};
use super::probability::TriggerField;
use super::ranked::{ReactionRules, ResolvedEffect, ResolvedRule};
use super::rate_curve::FieldRate;
use super::{LifeLoss, Trigger};
use crate::config::{DetectionMethod, IpsConfig};
use crate::detect::{ContactRequests, ContactSet, ParticleGrid};
use crate::fields::{Fields, ScalarField};
use crate::math::Execution;
use crate::math::rng::CounterRng;
use crate::schedule::IpsTick;
use crate::sim::{ParticlePool, ParticleSystemRegistry};

/// Scratch kept between ticks so that rules allocate nothing once warm (a resource, so that the
/// memory report reads its size when asked).
#[derive(Resource, Default)]
pub(crate) struct RuleScratch {
    marks: Vec<u64>,
    fired: Vec<(u32, u32)>,
    parts: Vec<Vec<(u32, u32)>>,
    field: TriggerField,
    claims: Claims,
    candidates: Vec<Candidate>,
}

impl RuleScratch {
    /// Bytes held (for the memory report).
    pub(crate) fn bytes(&self) -> usize {
        8 * (self.marks.capacity() + self.fired.capacity())
            + self.parts.iter().map(|p| 8 * p.capacity()).sum::<usize>()
            + self.field.bytes()
            + self.claims.bytes()
            + core::mem::size_of::<Candidate>() * self.candidates.capacity()
    }
}

/// `BuildGrid`: resolves the rules if they or the systems changed, tells detection which pairs
/// the contact rules need, and registers the rule names in the buffer.
pub(crate) fn prepare_rules(
    method: Res<DetectionMethod>,
    registry: Res<ParticleSystemRegistry>,
    mut rules: ResMut<ReactionRules>,
    mut requests: ResMut<ContactRequests>,
    mut buffer: ResMut<ReactionBuffer>,
    mut pairs: Local<Vec<(usize, usize, bool)>>,
) {
    let changed = rules.refresh(&registry);
    let kind = method.kind();
    pairs.clear();
    for (_, rule, r) in rules.resolved() {
        let Trigger::Contact { within } = rule.trigger else {
            continue;
        };
        if !ReactionRules::runs_under(rule, kind) {
            continue;
        }
        for &(p, _) in &r.partners {
            // A rule that only marks its subjects (not a consuming one, no distance of its
            // own) needs only which particles of the first system touch the second.
            let listed = r.partner.is_some() || within.is_some() || r.subject >= p;
            pairs.push((r.subject.min(p), r.subject.max(p), listed));
        }
    }
    crate::detect::merge_requests(&mut pairs);
    if requests.from_rules != *pairs {
        requests.from_rules.clone_from(&pairs);
    }
    if changed || buffer.builtin != rules.rules().len() {
        // User rules keep their names and their notify switches; their ids may move.
        let first_user = buffer.builtin.min(buffer.names.len());
        let user: Vec<(String, bool)> = (first_user..buffer.names.len())
            .map(|k| (buffer.names[k].clone(), buffer.notifies(RuleId(k as u16))))
            .collect();
        buffer.names = rules.rules().iter().map(|r| r.name.clone()).collect();
        buffer.builtin = buffer.names.len();
        buffer.notify.clear();
        for (u, on) in user {
            let id = buffer.rule(&u);
            buffer.set_notify(id, on);
        }
    }
    // The built-in rules' switches, every tick (the panel or the game may flip `notify`). A
    // rule that releases into the fields records its reactions too (the game hears only those
    // of rules that notify).
    for (k, r) in rules.rules().iter().enumerate() {
        buffer.set_notify(RuleId(k as u16), r.notify || !r.releases.is_empty());
    }
}

/// What the built-in rules read each tick.
#[derive(SystemParam)]
pub(crate) struct RuleInputs<'w, 's> {
    exec: Option<Res<'w, Execution>>,
    config: Res<'w, IpsConfig>,
    tick: Res<'w, IpsTick>,
    time: Res<'w, Time>,
    method: Res<'w, DetectionMethod>,
    registry: Res<'w, ParticleSystemRegistry>,
    grid: Res<'w, ParticleGrid>,
    contacts: Res<'w, ContactSet>,
    rules: Res<'w, ReactionRules>,
    pools: Query<'w, 's, &'static ParticlePool>,
    fields: Option<Res<'w, Fields>>,
}

impl RuleInputs<'_, '_> {
    /// The pool of system `s`, if it has one.
    fn pool(&self, s: usize) -> Option<&ParticlePool> {
        let entity = self.registry.entries().get(s)?.entity;
        self.pools.get(entity).ok()
    }
}

/// `Interact`: every built-in rule that runs under the current method writes its reactions, in
/// rank order; a particle reacts to the first rule that takes it ([`Claims`]), consuming rules are
/// matched one-to-one, and probabilistic triggers draw by spawn serial at the per-tick
/// probability of the current timestep.
pub(crate) fn run_builtin_rules(
    inputs: RuleInputs,
    mut buffer: ResMut<ReactionBuffer>,
    mut scratch: ResMut<RuleScratch>,
) {
    Execution::of(inputs.exec.as_deref()).scope(|| {
        let kind = inputs.method.kind();
        if kind.is_none() || inputs.grid.systems() != inputs.registry.len() {
            return;
        }
        let scratch = &mut *scratch;
        let lens = (0..inputs.registry.len()).map(|s| inputs.pool(s).map_or(0, ParticlePool::len));
        scratch.claims.reset(lens);
        scratch.field.new_tick();
        for (id, rule, r) in inputs.rules.resolved() {
            if !ReactionRules::runs_under(rule, kind) {
                continue;
            }
            let Some(subject) = inputs.pool(r.subject) else {
                continue;
            };
            let run = RuleRun {
                id: RuleId(id as u16),
                // A rule that releases into the fields records its firings as a rule that
                // notifies does (the game hears only those that notify).
                records: buffer.notifies(RuleId(id as u16)),
                r,
                subject,
            };
            match &rule.trigger {
                Trigger::Contact { within } => {
                    run.contact(*within, &inputs, scratch, &mut buffer);
                }
                Trigger::Probability {
                    kernel,
                    reference_hz,
                } => {
                    let ticks = reference_ticks(*reference_hz, inputs.time.delta_secs_f64());
                    scratch.field.compute(&inputs.grid, r, kernel);
                    scratch.field.per_tick(ticks);
                    let salt = 0x5255_4c45_0000 + id as u64;
                    let rng = CounterRng::new(inputs.config.seed, inputs.tick.0, salt);
                    run.probability(&rng, &inputs.grid, scratch, &mut buffer);
                }
                Trigger::Field {
                    field,
                    above,
                    below,
                    per_second,
                    by_value,
                } => {
                    let fields = inputs.fields.as_deref();
                    let Some(field) = fields.and_then(|f| f.get(field)) else {
                        continue;
                    };
                    let rate = FieldRate {
                        per_second: *per_second,
                        by_value: by_value.as_ref(),
                        dt: inputs.time.delta_secs_f64(),
                    };
                    let salt = 0x4649_454c_0000 + id as u64;
                    let rng = CounterRng::new(inputs.config.seed, inputs.tick.0, salt);
                    let window = (*above, *below);
                    run.field(field, window, (rate, &rng), scratch, &mut buffer);
                }
            }
        }
    })
}

/// One rule's run in a tick: its id, whether each firing is recorded where it happens (for the
/// game's messages and the fields' releases), its resolved form and its subject system's pool.
struct RuleRun<'a> {
    id: RuleId,
    records: bool,
    r: &'a ResolvedRule,
    subject: &'a ParticlePool,
}

impl RuleRun<'_> {
    /// A contact trigger: consuming rules matched one-to-one, the others mark every subject
    /// particle in contact.
    fn contact(
        &self,
        within: Option<f32>,
        inputs: &RuleInputs,
        scratch: &mut RuleScratch,
        buffer: &mut ReactionBuffer,
    ) {
        let (r, rid, subject) = (self.r, self.id, self.subject);
        let pool_of = |s: usize| inputs.pool(s);
        if r.partner.is_some() {
            self.consume(within, &pool_of, &inputs.contacts, scratch, buffer);
            return;
        }
        let marks = &mut scratch.marks;
        mark_contact_hits(r, within, subject, &pool_of, &inputs.contacts, marks);
        if !r.effect.changes() {
            // Detect only: the particles that fired, counted without listing them unless the
            // game is told about each.
            let fired: u32 = marks.iter().map(|w| w.count_ones()).sum();
            buffer.detected_n(rid, fired as u64);
            if self.records {
                for i in marked(marks) {
                    buffer.notice(rid, r.subject, subject.positions()[i as usize]);
                }
            }
            return;
        }
        for i in marked(marks) {
            if scratch.claims.take(r.subject, i)
                && let Some(e) = effect_of(&r.effect, subject, i, 1.0)
            {
                buffer.push(r.subject, i, rid, e);
            }
        }
    }

    /// A consuming contact rule: pairs matched one-to-one, both sides get their effects.
    fn consume<'p>(
        &self,
        within: Option<f32>,
        pool_of: &impl Fn(usize) -> Option<&'p ParticlePool>,
        contacts: &ContactSet,
        scratch: &mut RuleScratch,
        buffer: &mut ReactionBuffer,
    ) {
        let (r, rid, subject) = (self.r, self.id, self.subject);
        let Some(partner_effect) = &r.partner else {
            return;
        };
        let matching = (&mut scratch.claims, &mut scratch.candidates);
        match_pairs(r, within, pool_of, contacts, matching, |p, i, j| {
            if let Some(e) = effect_of(&r.effect, subject, i, 1.0) {
                buffer.push(r.subject, i, rid, e);
            }
            if let Some(e) = pool_of(p).and_then(|pp| effect_of(partner_effect, pp, j, 1.0)) {
                buffer.push_partner(p, j, rid, e);
            }
            if !r.effect.changes() {
                buffer.detected(rid);
                if self.records {
                    buffer.notice(rid, r.subject, subject.positions()[i as usize]);
                }
            }
        });
    }

    /// A field trigger: each subject particle where the field is within `(above, below)` draws
    /// by its spawn serial against the per-tick probability of `rate` at the value there.
    fn field(
        &self,
        field: &ScalarField,
        (above, below): (Option<f32>, Option<f32>),
        (rate, rng): (FieldRate, &CounterRng),
        scratch: &mut RuleScratch,
        buffer: &mut ReactionBuffer,
    ) {
        let (r, rid, subject) = (self.r, self.id, self.subject);
        let changes = r.effect.changes();
        let flat = rate.probability(1.0);
        for (i, (&x, &id)) in subject.positions().iter().zip(subject.ids()).enumerate() {
            let v = field.sample(x);
            if above.is_some_and(|a| v <= a) || below.is_some_and(|b| v >= b) {
                continue;
            }
            let p = match rate.by_value {
                None => flat,
                Some(curve) => rate.probability(curve.at(v)),
            };
            if rng.uniform(id) >= p {
                continue;
            }
            let i = i as u32;
            if !changes {
                buffer.detected(rid);
                if self.records {
                    buffer.notice(rid, r.subject, x);
                }
                continue;
            }
            if scratch.claims.take(r.subject, i)
                && let Some(e) = effect_of(&r.effect, subject, i, p)
            {
                buffer.push(r.subject, i, rid, e);
            }
        }
    }

    /// A probabilistic trigger: each subject particle draws by its spawn serial against the
    /// probability of its cell (`scratch.field`, computed for this rule and tick).
    fn probability(
        &self,
        rng: &CounterRng,
        grid: &ParticleGrid,
        scratch: &mut RuleScratch,
        buffer: &mut ReactionBuffer,
    ) {
        let (r, rid, subject) = (self.r, self.id, self.subject);
        let (keys, ids) = (grid.keys(r.subject), subject.ids());
        if keys.len() != ids.len() {
            return;
        }
        let prob = &scratch.field.prob;
        if !r.effect.changes() && !self.records {
            // Detect only: the same draws, counted without listing them.
            buffer.detected_n(rid, count_triggers(keys, ids, prob, rng));
            return;
        }
        draw_triggers(keys, ids, prob, rng, &mut scratch.fired, &mut scratch.parts);
        if !r.effect.changes() {
            // Detect only, told to the game: each firing at its particle.
            buffer.detected_n(rid, scratch.fired.len() as u64);
            for &(i, _) in &scratch.fired {
                buffer.notice(rid, r.subject, subject.positions()[i as usize]);
            }
            return;
        }
        for &(i, cell) in &scratch.fired {
            let p = scratch.field.reference(cell);
            if scratch.claims.take(r.subject, i)
                && let Some(e) = effect_of(&r.effect, subject, i, p)
            {
                buffer.push(r.subject, i, rid, e);
            }
        }
    }
}

/// How many ticks of a `reference_hz` clock a step of `dt` seconds spans; exactly 1 when it is
/// within a millionth of 1 (a 60 Hz timestep is not exact in binary).
fn reference_ticks(reference_hz: f32, dt: f64) -> f32 {
    let ticks = reference_hz as f64 * dt;
    if (ticks - 1.0).abs() < 1e-6 {
        1.0
    } else {
        ticks as f32
    }
}

/// What `effect` does to particle `i` of `pool`, `p` being the trigger's probability per
/// reference tick (1 for contacts); `None` for a detect-only effect.
fn effect_of(
    effect: &ResolvedEffect,
    pool: &ParticlePool,
    i: u32,
    p: f32,
) -> Option<ReactionEffect> {
    if effect.kill {
        return Some(ReactionEffect::Kill { into: effect.into });
    }
    let loss = effect.lose?;
    let lifetime = pool.lifetimes()[i as usize];
    let amount = match loss {
        LifeLoss::Seconds(s) => s,
        LifeLoss::FractionOfLifetime(f) => f * lifetime,
        LifeLoss::ProbabilityTimesLifetime => p * lifetime,
    };
    Some(ReactionEffect::LoseLife {
        amount,
        into: effect.into,
    })
}
