//! [`FieldRelease`]: what a reaction gives the fields (or takes from them) where it happens —
//! fire that rain puts out cools the air, steam that condenses warms it.

use bevy::prelude::*;

use super::reaction::ReactionRule;
use crate::error::{IpsError, at_most, finite};
use crate::fields::{Fields, MAX_FIELD_RATE};

/// An amount (the field's value × world units², negative to absorb) that each reaction of a
/// rule adds to field `field` at the reacting particle's place, spread to the four nearest
/// cells at the next field step.
#[derive(Debug, Clone, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
pub struct FieldRelease {
    /// The field's name.
    pub field: String,
    /// The amount each reaction adds.
    pub amount: f32,
}

impl FieldRelease {
    /// Checks the amount: finite and at most [`MAX_FIELD_RATE`] either way.
    pub fn validate(&self) -> Result<(), IpsError> {
        finite("FieldRelease::amount", self.amount as f64)?;
        at_most(
            "FieldRelease::amount",
            self.amount.abs() as f64,
            MAX_FIELD_RATE as f64,
        )
    }
}

impl ReactionRule {
    /// Each reaction adds `amount` to field `field` where it happens (builder style; negative
    /// absorbs).
    pub fn releasing(mut self, field: impl Into<String>, amount: f32) -> Self {
        self.releases.push(FieldRelease {
            field: field.into(),
            amount,
        });
        self
    }
}

/// Adds `releases` at `at` into `fields` (a field that does not exist takes nothing; an amount
/// written directly out of range is skipped). The fields sum deposits in fixed point, so the
/// order reactions come in does not change a bit.
pub(super) fn release(fields: &mut Fields, releases: &[FieldRelease], at: Vec2) {
    for r in releases {
        if r.validate().is_err() {
            warn_once!(
                "bevy_ips: a FieldRelease into '{}' is out of range; skipped",
                r.field
            );
            continue;
        }
        if let Some(field) = fields.get_mut(&r.field) {
            field.deposit(at, r.amount);
        }
    }
}
