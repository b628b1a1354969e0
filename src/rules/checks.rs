//! The checks of a rule's parts that need more than a line: outcomes and field triggers.

use super::reaction::{LifeLoss, Outcome, ReactionRule};
use crate::error::{IpsError, at_most, non_negative};
use crate::fields::MAX_FIELD_RATE;

/// Checks an outcome's life loss.
pub(super) fn validate_outcome(outcome: &Outcome) -> Result<(), IpsError> {
    if let Outcome::LoseLife { amount, .. } = outcome {
        match *amount {
            LifeLoss::Seconds(s) => non_negative("LifeLoss::Seconds", s)?,
            LifeLoss::FractionOfLifetime(f) => non_negative("LifeLoss::FractionOfLifetime", f)?,
            LifeLoss::ProbabilityTimesLifetime => {}
        }
    }
    Ok(())
}

/// Checks a field trigger: a field named, finite thresholds, a rate `>= 0` and at most
/// [`MAX_FIELD_RATE`], no partner outcome.
pub(super) fn validate_field_trigger(
    field: &str,
    above: Option<f32>,
    below: Option<f32>,
    per_second: f32,
    rule: &ReactionRule,
) -> Result<(), IpsError> {
    if field.is_empty() {
        return Err(IpsError::Unsupported {
            field: "Trigger::Field::field",
            reason: "is empty (it names the field the rule reads)",
        });
    }
    for (name, v) in [
        ("Trigger::Field::above", above),
        ("Trigger::Field::below", below),
    ] {
        if let Some(v) = v {
            crate::error::finite(name, v as f64)?;
        }
    }
    non_negative("Trigger::Field::per_second", per_second)?;
    at_most(
        "Trigger::Field::per_second",
        per_second as f64,
        MAX_FIELD_RATE as f64,
    )?;
    if rule.partner_outcome.is_some() {
        return Err(IpsError::Unsupported {
            field: "ReactionRule::partner_outcome",
            reason: "needs a contact trigger (a field trigger has no partner particle)",
        });
    }
    Ok(())
}
