//! Rules as data: [`ReactionRule`], its [`Trigger`], [`Kernel`] and [`Outcome`].

use bevy::prelude::*;

use crate::config::MethodKind;
use crate::error::{IpsError, finite, positive};

/// Checks that `value` is finite and `>= 0`.
fn non_negative(field: &'static str, value: f32) -> Result<(), IpsError> {
    finite(field, value as f64)?;
    if value < 0.0 {
        return Err(IpsError::Negative {
            field,
            value: value as f64,
        });
    }
    Ok(())
}

/// A cell of a probabilistic kernel: an offset from the particle's cell and two weights.
#[derive(Debug, Clone, Copy, PartialEq, Reflect)]
pub struct KernelTap {
    /// Offset in cells (x right, y up).
    pub offset: IVec2,
    /// Weight of the partners' counts in this cell.
    pub partner_weight: f32,
    /// Weight of the total count (all systems) in this cell.
    pub total_weight: f32,
}

/// The cells a probabilistic trigger reads:
/// `P = Σ_taps partner_weight · Σ_partners w_p · count_p / Σ_taps total_weight · count_all`.
#[derive(Debug, Clone, PartialEq, Reflect)]
pub struct Kernel {
    /// The taps.
    pub taps: Vec<KernelTap>,
}

impl Kernel {
    /// Only the particle's own cell, both weights 1 (the thesis's `count / total`).
    pub fn own_cell() -> Self {
        Self {
            taps: vec![KernelTap {
                offset: IVec2::ZERO,
                partner_weight: 1.0,
                total_weight: 1.0,
            }],
        }
    }

    /// The thesis's snow kernel: the own cell plus the `rows` rows below and `2·half_width + 1`
    /// columns around it, partners weighted `1 / r²` for the row `r` below, totals unweighted
    /// (the thesis's fire and snow: heat rises, so fire below melts snow).
    pub fn below(rows: i32, half_width: i32) -> Self {
        let mut k = Self::own_cell();
        for r in 1..=rows {
            for s in -half_width..=half_width {
                k.taps.push(KernelTap {
                    offset: IVec2::new(s, -r),
                    partner_weight: 1.0 / (r * r) as f32,
                    total_weight: 1.0,
                });
            }
        }
        k
    }
}

/// When a rule fires for a particle of its subject system.
#[derive(Debug, Clone, PartialEq, Reflect)]
pub enum Trigger {
    /// Exact: the particle touches a particle of a partner system (circles of radius size/2).
    /// With `within`, the centres must also be at most that far apart (a deeper contact).
    /// Needs an exact detection method.
    Contact {
        /// Optional maximum centre distance.
        within: Option<f32>,
    },
    /// Probabilistic: fires with probability `P` from the cell counts over `kernel`
    /// (see [`Kernel`]). Works under every method (counts are always available).
    Probability {
        /// The cells read and their weights.
        kernel: Kernel,
    },
}

/// How much life a particle loses.
#[derive(Debug, Clone, Copy, PartialEq, Reflect)]
pub enum LifeLoss {
    /// A fixed number of seconds.
    Seconds(f32),
    /// A fraction of the particle's lifetime.
    FractionOfLifetime(f32),
    /// `P · lifetime`, with `P` the trigger's probability (the thesis's rain; 1 for contacts).
    ProbabilityTimesLifetime,
}

/// What happens to the subject particle when the rule fires.
#[derive(Debug, Clone, PartialEq, Reflect)]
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
#[derive(Debug, Clone, PartialEq, Reflect)]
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
    /// Run only under exact or only under probabilistic methods (`None`: always). Scenes carry
    /// an exact and a probabilistic variant of their chemistry this way.
    pub only_for: Option<MethodKind>,
    /// When false the rule is kept but does not run (the tuning panel's on/off switch).
    pub enabled: bool,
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
            only_for: None,
            enabled: true,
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
            trigger: Trigger::Probability { kernel },
            outcome,
            only_for: None,
            enabled: true,
        }
    }

    /// Restricts the rule to one kind of method (builder style).
    pub fn only_for(mut self, kind: MethodKind) -> Self {
        self.only_for = Some(kind);
        self
    }

    /// Both `a` and `b` die when they touch: two rules sharing one contact search.
    pub fn annihilate(a: &str, b: &str) -> [ReactionRule; 2] {
        [
            Self::on_contact(format!("{a}+{b}:{a}"), a, &[b], Outcome::Die),
            Self::on_contact(format!("{a}+{b}:{b}"), b, &[a], Outcome::Die),
        ]
    }

    /// The probabilistic counterpart of [`annihilate`](Self::annihilate): each dies with
    /// probability `other / total` in its own cell.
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
    /// `>= 0`, `within` finite and `> 0`. System names are checked when the rules are resolved
    /// against the registry.
    pub fn validate(&self) -> Result<(), IpsError> {
        for (_, w) in &self.partners {
            non_negative("ReactionRule::partners weight", *w)?;
        }
        match &self.trigger {
            Trigger::Contact { within: Some(w) } => {
                positive("Trigger::Contact::within", *w as f64)?
            }
            Trigger::Contact { within: None } => {}
            Trigger::Probability { kernel } => {
                for tap in &kernel.taps {
                    non_negative("KernelTap::partner_weight", tap.partner_weight)?;
                    non_negative("KernelTap::total_weight", tap.total_weight)?;
                }
            }
        }
        if let Outcome::LoseLife { amount, .. } = &self.outcome {
            match *amount {
                LifeLoss::Seconds(s) => non_negative("LifeLoss::Seconds", s)?,
                LifeLoss::FractionOfLifetime(f) => non_negative("LifeLoss::FractionOfLifetime", f)?,
                LifeLoss::ProbabilityTimesLifetime => {}
            }
        }
        Ok(())
    }

    /// The system this rule's outcome turns particles into, if any.
    pub fn target(&self) -> Option<&str> {
        match &self.outcome {
            Outcome::TurnInto(x) => Some(x.as_str()),
            Outcome::LoseLife { then: Some(x), .. } => Some(x.as_str()),
            _ => None,
        }
    }

    /// Every system name the rule uses.
    pub fn system_names(&self) -> impl Iterator<Item = &str> {
        core::iter::once(self.subject.as_str())
            .chain(self.partners.iter().map(|(p, _)| p.as_str()))
            .chain(self.target())
    }
}
