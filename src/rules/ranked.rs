//! [`ReactionRules`]: the built-in rules of the app, resolved against the system registry.

use bevy::prelude::*;

use super::owned::Owned;
use super::{LifeLoss, Outcome, ReactionRule, Trigger};
use crate::config::MethodKind;
use crate::error::IpsError;
use crate::sim::ParticleSystemRegistry;

/// An outcome with its system name turned into a registry index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ResolvedEffect {
    pub kill: bool,
    pub into: Option<usize>,
    pub lose: Option<LifeLoss>,
}

impl ResolvedEffect {
    /// Whether it changes the particle (otherwise the rule only detects).
    pub fn changes(&self) -> bool {
        self.kill || self.lose.is_some()
    }
}

/// A rule with its system names turned into registry indices.
#[derive(Debug, Clone)]
pub(crate) struct ResolvedRule {
    pub subject: usize,
    pub partners: Vec<(usize, f32)>,
    pub effect: ResolvedEffect,
    /// The partner's effect of a consuming rule.
    pub partner: Option<ResolvedEffect>,
}

/// The app's built-in reaction rules. Add rules at start-up or at any time; names are resolved
/// against the [`ParticleSystemRegistry`] whenever either changes, and a rule that names a system that
/// does not exist is reported (logged once, kept in [`errors`](Self::errors)) and skipped, never
/// run half-way.
#[derive(Resource, Debug, Default)]
pub struct ReactionRules {
    /// The rules, each with the entity (an effect) it belongs to, if any.
    rules: Owned<ReactionRule>,
    resolved: Vec<Option<ResolvedRule>>,
    errors: Vec<IpsError>,
    generation: Option<u64>,
    dirty: bool,
}

impl ReactionRules {
    /// Adds a rule.
    pub fn add(&mut self, rule: ReactionRule) -> &mut Self {
        self.extend_owned(None, [rule])
    }

    /// Adds several rules.
    pub fn extend(&mut self, rules: impl IntoIterator<Item = ReactionRule>) -> &mut Self {
        self.extend_owned(None, rules)
    }

    /// Adds rules that belong to `owner` (an effect entity): [`remove_owned`](Self::remove_owned)
    /// takes them out again, leaving every other rule in its order.
    pub fn extend_owned(
        &mut self,
        owner: Option<Entity>,
        rules: impl IntoIterator<Item = ReactionRule>,
    ) -> &mut Self {
        for rule in rules {
            self.rules.push(owner, rule);
        }
        self.dirty = true;
        self
    }

    /// Removes the rules that belong to `owner`.
    pub fn remove_owned(&mut self, owner: Entity) {
        self.rules.remove_owned(owner);
        self.dirty = true;
    }

    /// Replaces the rules of `owner` with `rules`, at the rank its first rule had (last if it
    /// had none): a reloaded effect's rules keep winning over the same rules as before.
    pub fn replace_owned(&mut self, owner: Entity, rules: impl IntoIterator<Item = ReactionRule>) {
        self.rules.replace_owned(owner, rules);
        self.dirty = true;
    }

    /// The rules that belong to `owner`, in order.
    pub fn owned(&self, owner: Entity) -> impl Iterator<Item = &ReactionRule> {
        self.rules.owned(owner)
    }

    /// Removes every rule.
    pub fn clear(&mut self) {
        self.rules.clear();
        self.dirty = true;
    }

    /// The rules, in order.
    pub fn rules(&self) -> &[ReactionRule] {
        &self.rules
    }

    /// Whether there is no rule.
    pub fn is_empty(&self) -> bool {
        self.rules.is_empty()
    }

    /// Replaces rule `index` with `rule` after checking its numbers
    /// ([`ReactionRule::validate`]); a refused rule leaves the old one in place. Its system names
    /// are resolved on the next tick like any other rule's.
    pub fn set(&mut self, index: usize, rule: ReactionRule) -> Result<(), IpsError> {
        rule.validate()?;
        let Some(slot) = self.rules.get_mut(index) else {
            return Err(IpsError::UnknownRule {
                index,
                len: self.rules.len(),
            });
        };
        *slot = rule;
        self.dirty = true;
        Ok(())
    }

    /// Problems found when the rules were last resolved.
    pub fn errors(&self) -> &[IpsError] {
        &self.errors
    }

    /// Checks every rule against `registry` without changing anything.
    pub fn validate(&self, registry: &ParticleSystemRegistry) -> Result<(), IpsError> {
        self.rules
            .iter()
            .try_for_each(|r| resolve(r, registry).map(|_| ()))
    }

    /// Re-resolves if the rules or the registry changed; returns whether it did.
    pub(crate) fn refresh(&mut self, registry: &ParticleSystemRegistry) -> bool {
        if !self.dirty && self.generation == Some(registry.generation()) {
            return false;
        }
        self.dirty = false;
        self.generation = Some(registry.generation());
        self.errors.clear();
        // Rule ids are 16 bits (and the last one means none): the rules past them are refused.
        let max = super::ReactionBuffer::MAX_RULES - 1;
        self.resolved = self
            .rules
            .iter()
            .enumerate()
            .map(
                |(k, r)| match resolve(r, registry).and_then(|x| within_ids(k, max).map(|_| x)) {
                    Ok(x) => Some(x),
                    Err(e) => {
                        if !registry.is_empty() {
                            error!("{e} (rule skipped)");
                        }
                        self.errors.push(e);
                        None
                    }
                },
            )
            .collect();
        true
    }

    pub(crate) fn resolved(&self) -> impl Iterator<Item = (usize, &ReactionRule, &ResolvedRule)> {
        self.rules
            .iter()
            .zip(&self.resolved)
            .enumerate()
            .filter(|(_, (r, _))| r.enabled)
            .filter_map(|(i, (r, x))| x.as_ref().map(|x| (i, r, x)))
    }

    /// Whether rule `rule` runs under a method of `kind`.
    pub(crate) fn runs_under(rule: &ReactionRule, kind: Option<MethodKind>) -> bool {
        let Some(kind) = kind else { return false };
        match rule.only_for {
            Some(k) => k == kind,
            // An exact trigger cannot run without pairs.
            None => {
                !(kind == MethodKind::Probabilistic
                    && matches!(rule.trigger, Trigger::Contact { .. }))
            }
        }
    }
}

/// Refuses rule `k` past the `max` rules that ids can hold.
fn within_ids(k: usize, max: usize) -> Result<(), IpsError> {
    crate::error::at_most(
        "ReactionRules (the number of rules)",
        k as f64 + 1.0,
        max as f64,
    )
}

fn resolve(
    rule: &ReactionRule,
    registry: &ParticleSystemRegistry,
) -> Result<ResolvedRule, IpsError> {
    rule.validate()?;
    let context = format!("rule '{}'", rule.name);
    let subject = registry.resolve(&rule.subject, &context)?;
    let partners = rule
        .partners
        .iter()
        .map(|(p, w)| registry.resolve(p, &context).map(|i| (i, *w)))
        .collect::<Result<Vec<_>, _>>()?;
    let effect = resolve_outcome(&rule.outcome, registry, &context)?;
    let partner = match &rule.partner_outcome {
        Some(o) if rule.is_consuming() => Some(resolve_outcome(o, registry, &context)?),
        _ => None,
    };
    Ok(ResolvedRule {
        subject,
        partners,
        effect,
        partner,
    })
}

fn resolve_outcome(
    outcome: &Outcome,
    registry: &ParticleSystemRegistry,
    context: &str,
) -> Result<ResolvedEffect, IpsError> {
    let (kill, into, lose) = match outcome {
        Outcome::Detect => (false, None, None),
        Outcome::Die => (true, None, None),
        Outcome::TurnInto(x) => (true, Some(registry.resolve(x, context)?), None),
        Outcome::LoseLife { amount, then } => {
            let into = then
                .as_ref()
                .map(|x| registry.resolve(x, context))
                .transpose()?;
            (false, into, Some(*amount))
        }
    };
    Ok(ResolvedEffect { kill, into, lose })
}
