//! [`FieldDeposits`]: what a particle system's particles add to the fields as they live.

use bevy::prelude::*;

use super::pool::ParticlePool;
use crate::error::{IpsError, at_most, finite};
use crate::fields::{Fields, MAX_FIELD_RATE};

/// One field a particle system deposits into: each live particle adds `per_second` (the field's
/// value × world units², so the same heat whatever the cell size) every second at its position,
/// spread to the four nearest cells. Negative absorbs.
#[derive(Debug, Clone, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
pub struct FieldDeposit {
    /// The field's name.
    pub field: String,
    /// Per particle per second.
    pub per_second: f32,
}

impl FieldDeposit {
    /// `per_second` into the field `field`.
    pub fn new(field: impl Into<String>, per_second: f32) -> Self {
        Self {
            field: field.into(),
            per_second,
        }
    }

    /// Checks the amount: finite and at most [`MAX_FIELD_RATE`] either way.
    pub fn validate(&self) -> Result<(), IpsError> {
        finite("FieldDeposit::per_second", self.per_second as f64)?;
        at_most(
            "FieldDeposit::per_second",
            self.per_second.abs() as f64,
            MAX_FIELD_RATE as f64,
        )
    }
}

/// The fields a particle system deposits into (on the system's entity, beside its pool).
#[derive(Component, Debug, Clone, Default, PartialEq, Reflect)]
#[reflect(Component)]
pub struct FieldDeposits(pub Vec<FieldDeposit>);

/// `FieldSystems::Deposit`: every system's particles add to their fields. The fields sum in
/// fixed point, so the order of pools and particles does not change a bit.
pub(crate) fn deposit_into_fields(
    time: Res<Time>,
    fields: Option<ResMut<Fields>>,
    systems: Query<(&ParticlePool, &FieldDeposits)>,
) {
    let Some(mut fields) = fields else {
        return;
    };
    let dt = time.delta_secs();
    for (pool, deposits) in &systems {
        for d in &deposits.0 {
            if d.validate().is_err() {
                warn_once!(
                    "bevy_ips: a FieldDeposit into '{}' is not finite or too large; skipped",
                    d.field
                );
                continue;
            }
            let Some(field) = fields.get_mut(&d.field) else {
                continue;
            };
            let amount = d.per_second * dt;
            for &p in pool.positions() {
                field.deposit(p, amount);
            }
        }
    }
}
