//! Rules as data: [`ReactionRule`] and its [`Outcome`] (the trigger is in `trigger.rs`).

use bevy::prelude::*;

use super::checks::{validate_field_trigger, validate_outcome};
use super::trigger::{Kernel, MAX_PARTNERS, MAX_REFERENCE_HZ, THESIS_HZ, Trigger};
use crate::config::MethodKind;
use crate::error::{IpsError, at_most, non_negative, positive};

/// How much life a particle loses.
#[derive(Debug, Clone, Copy, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub enum LifeLoss {
    /// A fixed number of seconds.
    Seconds(f32),
    /// A fraction of the particle's lifetime.
    FractionOfLifetime(f32),
    /// `P · lifetime`, with `P` the trigger's probability per reference tick (the thesis's rain;
    /// 1 for contacts). At another fixed rate the particle fires more or less often
    /// ([`Trigger::Probability`]) but loses the same `P · lifetime` each time, so its expected
    /// loss per second keeps the thesis's pace.
    ProbabilityTimesLifetime,
}

/// What happens to the subject particle when the rule fires.
#[derive(Debug, Clone, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub enum Outcome {
    /// Nothing: the rule only detects (contacts and triggers are counted; the soup scenes).
    Detect,
    /// The particle dies.
    Die,
    /// The particle dies and a particle of the named system appears at its position, drawn from
    /// that system's [`ParticleTemplate`](crate::sim::ParticleTemplate).
    TurnInto(String),
    /// The particle loses life; when its life reaches 0 it dies and, if `then` names a system,
    /// turns into it.
    LoseLife {
        /// How much.
        amount: LifeLoss,
        /// The system it turns into at 0 life (`None`: it just dies).
        then: Option<String>,
    },
}

/// A reaction rule: when `trigger` fires for a particle of `subject` (against `partners`),
/// `outcome` happens to it. Rules are data kept in [`ReactionRules`](super::ReactionRules).
///
/// # One-sided and consuming rules
/// - A **one-sided** rule (`partner_outcome: None`) changes only its subject: *every* subject
///   particle the trigger fires for reacts, however many partners it touches or how many subjects
///   one partner touches (snow melts near fire; the fire is not used up).
/// - A **consuming** rule (a contact rule with a `partner_outcome`) changes both particles of a
///   contact (annihilation; `a → x` and `b → y`), so each particle takes part in **at most one**
///   of its reactions per tick. The tick's contact pairs are put in a canonical order — partner
///   systems in the rule's order; against each, by the subject's spawn order, then the partner's
///   — and matched greedily: a pair reacts when neither particle has reacted yet. The order uses only particle
///   identities, so the matching is the same under every exact method, pool order and thread
///   count. One raindrop touching three fire particles puts out one of them (the oldest).
///
/// # Precedence
/// A particle reacts to **one** rule per tick: the first in rank order (the order of
/// [`ReactionRules`](super::ReactionRules), then user rules by name) that fires for it, whatever
/// the outcomes of later rules. Detect-only rules only count and never take a particle.
#[derive(Debug, Clone, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub struct ReactionRule {
    /// Unique name, used in statistics.
    pub name: String,
    /// The system whose particles react.
    pub subject: String,
    /// The systems that make them react, each with a weight (used by probabilistic triggers).
    pub partners: Vec<(String, f32)>,
    /// When it fires.
    pub trigger: Trigger,
    /// What happens.
    pub outcome: Outcome,
    /// What happens to the partner particle of the contact; `Some` makes the rule consuming
    /// (matched one-to-one, see [above](Self#one-sided-and-consuming-rules)). Contact triggers only.
    #[cfg_attr(feature = "effects", serde(default))]
    pub partner_outcome: Option<Outcome>,
    /// Run only under exact or only under probabilistic methods (`None`: always). Scenes carry
    /// an exact and a probabilistic variant of their chemistry this way.
    #[cfg_attr(feature = "effects", serde(default))]
    pub only_for: Option<MethodKind>,
    /// When false the rule is kept but does not run (the tuning panel's on/off switch).
    #[cfg_attr(feature = "effects", serde(default = "enabled_by_default"))]
    pub enabled: bool,
    /// Whether each reaction of the rule is told to the game: an
    /// [`IpsReaction`](super::IpsReaction) message and an
    /// [`IpsReactionEvent`](super::IpsReactionEvent) on the system's entity. Off by default: a
    /// rule that does not notify costs nothing extra.
    #[cfg_attr(feature = "effects", serde(default))]
    pub notify: bool,
    /// What each reaction of the rule releases into the fields where its particle reacted
    /// (fire put out by rain cools the air); see [`ReactionRule::releasing`].
    #[cfg_attr(
        feature = "effects",
        serde(default, skip_serializing_if = "Vec::is_empty")
    )]
    pub releases: Vec<super::release::FieldRelease>,
}

/// A rule read from a file without `enabled` runs.
#[cfg(feature = "effects")]
fn enabled_by_default() -> bool {
    true
}

impl ReactionRule {
    /// A rule that fires when a `subject` particle touches a particle of any of `partners`.
    pub fn on_contact(
        name: impl Into<String>,
        subject: impl Into<String>,
        partners: &[&str],
        outcome: Outcome,
    ) -> Self {
        Self {
            name: name.into(),
            subject: subject.into(),
            partners: partners.iter().map(|p| (p.to_string(), 1.0)).collect(),
            trigger: Trigger::Contact { within: None },
            outcome,
            partner_outcome: None,
            only_for: None,
            enabled: true,
            notify: false,
            releases: Vec::new(),
        }
    }

    /// A consuming contact rule: when a `subject` particle touches a particle of `partners`,
    /// `outcome` happens to the subject and `partner_outcome` to the partner, each particle in at
    /// most one such reaction per tick.
    pub fn on_contact_pair(
        name: impl Into<String>,
        subject: impl Into<String>,
        partners: &[&str],
        outcome: Outcome,
        partner_outcome: Outcome,
    ) -> Self {
        Self {
            partner_outcome: Some(partner_outcome),
            ..Self::on_contact(name, subject, partners, outcome)
        }
    }

    /// A rule that fires with probability `Σ w·partners / total` over `kernel`.
    pub fn probabilistic(
        name: impl Into<String>,
        subject: impl Into<String>,
        partners: &[(&str, f32)],
        kernel: Kernel,
        outcome: Outcome,
    ) -> Self {
        Self {
            name: name.into(),
            subject: subject.into(),
            partners: partners.iter().map(|(p, w)| (p.to_string(), *w)).collect(),
            trigger: Trigger::Probability {
                kernel,
                reference_hz: THESIS_HZ,
            },
            outcome,
            partner_outcome: None,
            only_for: None,
            enabled: true,
            notify: false,
            releases: Vec::new(),
        }
    }

    /// A rule that fires for `subject` particles where `field` is above `threshold`, at
    /// `per_second` (see [`Trigger::Field`]).
    pub fn when_field_above(
        name: impl Into<String>,
        subject: impl Into<String>,
        field: impl Into<String>,
        threshold: f32,
        per_second: f32,
        outcome: Outcome,
    ) -> Self {
        let trigger = Trigger::Field {
            field: field.into(),
            above: Some(threshold),
            below: None,
            per_second,
            by_value: None,
        };
        Self {
            trigger,
            partners: Vec::new(),
            ..Self::on_contact(name, subject, &[], outcome)
        }
    }

    /// For a field trigger: its rate is `per_second` times `curve` at the field's value (see
    /// [`RateCurve`](super::RateCurve)); other triggers are left as they are.
    pub fn with_rate_by_value(mut self, curve: super::RateCurve) -> Self {
        if let Trigger::Field { by_value, .. } = &mut self.trigger {
            *by_value = Some(curve);
        }
        self
    }

    /// A rule that fires for `subject` particles where `field` is below `threshold`, at
    /// `per_second`.
    pub fn when_field_below(
        name: impl Into<String>,
        subject: impl Into<String>,
        field: impl Into<String>,
        threshold: f32,
        per_second: f32,
        outcome: Outcome,
    ) -> Self {
        let mut rule = Self::when_field_above(name, subject, field, 0.0, per_second, outcome);
        if let Trigger::Field { above, below, .. } = &mut rule.trigger {
            (*above, *below) = (None, Some(threshold));
        }
        rule
    }

    /// Tells the game about every reaction of the rule (builder style): see
    /// [`notify`](Self#structfield.notify).
    pub fn notify(mut self) -> Self {
        self.notify = true;
        self
    }

    /// The rule in units `k` times smaller: a contact's `within` distance times `k` (kernels
    /// count cells and life losses are seconds, so they stay). See
    /// [`Preset::scaled`](crate::sim::Preset::scaled).
    pub fn scaled(mut self, k: f32) -> Self {
        if let Trigger::Contact {
            within: Some(w), ..
        } = &mut self.trigger
        {
            *w *= k;
        }
        // An amount over an area: k² times as much in units k times smaller.
        for r in &mut self.releases {
            r.amount *= k * k;
        }
        self
    }

    /// Restricts the rule to one kind of method (builder style).
    pub fn only_for(mut self, kind: MethodKind) -> Self {
        self.only_for = Some(kind);
        self
    }

    /// A particle of `a` and a particle of `b` that touch both die, one-to-one: a consuming rule
    /// named `"{a}+{b}"` (each particle is used up by at most one partner per tick).
    pub fn annihilate(a: &str, b: &str) -> ReactionRule {
        Self::on_contact_pair(format!("{a}+{b}"), a, &[b], Outcome::Die, Outcome::Die)
    }

    /// Whether the rule is consuming: it changes the partner too, so it is matched one-to-one.
    pub fn is_consuming(&self) -> bool {
        self.partner_outcome
            .as_ref()
            .is_some_and(|o| *o != Outcome::Detect)
    }

    /// The probabilistic counterpart of [`annihilate`](Self::annihilate): each dies with
    /// probability `other / total` in its own cell (two one-sided rules: cells have counts, not
    /// pairs).
    pub fn annihilate_probabilistic(a: &str, b: &str) -> [ReactionRule; 2] {
        [
            Self::probabilistic(
                format!("{a}+{b}:{a}"),
                a,
                &[(b, 1.0)],
                Kernel::own_cell(),
                Outcome::Die,
            ),
            Self::probabilistic(
                format!("{a}+{b}:{b}"),
                b,
                &[(a, 1.0)],
                Kernel::own_cell(),
                Outcome::Die,
            ),
        ]
    }

    /// Checks the rule's numbers: partner weights, kernel weights and life losses finite and
    /// `>= 0`, `within` finite and `> 0`, `reference_hz` finite and in `(0, 10⁶]`, a partner
    /// outcome only on a contact trigger. System names are checked when the rules are resolved
    /// against the registry.
    pub fn validate(&self) -> Result<(), IpsError> {
        let partners = self.partners.len() as f64;
        at_most("ReactionRule::partners", partners, MAX_PARTNERS as f64)?;
        for (_, w) in &self.partners {
            non_negative("ReactionRule::partners weight", *w)?;
        }
        match &self.trigger {
            Trigger::Contact { within: Some(w) } => {
                positive("Trigger::Contact::within", *w as f64)?
            }
            Trigger::Contact { within: None } => {}
            Trigger::Field {
                field,
                above,
                below,
                per_second,
                ..
            } => validate_field_trigger(field, *above, *below, *per_second, self)?,
            Trigger::Probability {
                kernel,
                reference_hz,
            } => {
                positive("Trigger::Probability::reference_hz", *reference_hz as f64)?;
                at_most(
                    "Trigger::Probability::reference_hz",
                    *reference_hz as f64,
                    MAX_REFERENCE_HZ,
                )?;
                kernel.validate()?;
                if self.partner_outcome.is_some() {
                    return Err(IpsError::Unsupported {
                        field: "ReactionRule::partner_outcome",
                        reason: "needs a contact trigger (a probabilistic trigger has no partner \
                                 particle)",
                    });
                }
            }
        }
        validate_outcome(&self.outcome)?;
        if let Some(o) = &self.partner_outcome {
            validate_outcome(o)?;
        }
        self.releases.iter().try_for_each(|r| r.validate())
    }

    /// The systems this rule's outcomes turn particles into: the subject's, then the partner's.
    pub fn targets(&self) -> impl Iterator<Item = &str> {
        outcome_target(&self.outcome)
            .into_iter()
            .chain(self.partner_outcome.as_ref().and_then(outcome_target))
    }

    /// The system this rule's outcome turns its subject particles into, if any.
    pub fn target(&self) -> Option<&str> {
        outcome_target(&self.outcome)
    }

    /// Every system name the rule uses.
    pub fn system_names(&self) -> impl Iterator<Item = &str> {
        core::iter::once(self.subject.as_str())
            .chain(self.partners.iter().map(|(p, _)| p.as_str()))
            .chain(self.targets())
    }
}

/// The system `outcome` turns particles into, if any.
fn outcome_target(outcome: &Outcome) -> Option<&str> {
    match outcome {
        Outcome::TurnInto(x) => Some(x.as_str()),
        Outcome::LoseLife { then: Some(x), .. } => Some(x.as_str()),
        _ => None,
    }
}
