//! [`FieldAgings`]: the fields a particle system's particles wear away in (snow in heat, a flame
//! in smoke): life lost every second in proportion to how far the field is above a value.

use bevy::prelude::*;

use super::pool::ParticlePool;
use crate::error::{IpsError, at_most, finite, non_negative};
use crate::fields::{Fields, MAX_FIELD_RATE};

/// One field a particle system ages faster in: where the field's value `v` is above `above`, a
/// particle loses `per_unit · (v − above)` seconds of life every second on top of the clock's
/// (and dies by age when its life runs out).
#[derive(Debug, Clone, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
pub struct FieldAging {
    /// The field's name.
    pub field: String,
    /// Below this value the field takes nothing.
    pub above: f32,
    /// Seconds of life lost a second per unit of the field above `above`.
    pub per_unit: f32,
}

impl FieldAging {
    /// Ages `per_unit` seconds a second for each unit of field `field` above `above`.
    pub fn new(field: impl Into<String>, above: f32, per_unit: f32) -> Self {
        Self {
            field: field.into(),
            above,
            per_unit,
        }
    }

    /// Checks the threshold (finite) and the rate (`0..=`[`MAX_FIELD_RATE`]).
    pub fn validate(&self) -> Result<(), IpsError> {
        finite("FieldAging::above", self.above as f64)?;
        non_negative("FieldAging::per_unit", self.per_unit)?;
        at_most(
            "FieldAging::per_unit",
            self.per_unit as f64,
            MAX_FIELD_RATE as f64,
        )
    }
}

/// The fields a particle system ages in (on the system's entity, beside its pool).
#[derive(Component, Debug, Clone, Default, PartialEq, Reflect)]
#[reflect(Component)]
pub struct FieldAgings(pub Vec<FieldAging>);

/// `Integrate`, before the particles move: each system's particles lose the life their fields
/// take (last tick's fields, where the particles are). A bad entry (written directly) is
/// skipped, warned once; a field that does not exist takes nothing.
pub(crate) fn age_in_fields(
    time: Res<Time>,
    fields: Option<Res<Fields>>,
    mut systems: Query<(&mut ParticlePool, &FieldAgings)>,
) {
    let Some(fields) = fields else {
        return;
    };
    let dt = time.delta_secs();
    for (mut pool, agings) in &mut systems {
        for a in &agings.0 {
            if a.validate().is_err() {
                warn_once!(
                    "bevy_ips: a FieldAging in '{}' is not valid; skipped",
                    a.field
                );
                continue;
            }
            let Some(field) = fields.get(&a.field) else {
                continue;
            };
            let n = pool.len();
            let pool = &mut *pool;
            let (positions, lives) = (&pool.position[..n], &mut pool.life[..n]);
            let rate = a.per_unit * dt;
            for (p, l) in positions.iter().zip(lives) {
                *l -= rate * (field.sample(*p) - a.above).max(0.0);
            }
        }
    }
}
