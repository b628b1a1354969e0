//! [`FieldSource`]: a game entity that adds to a field where it stands (a heater, a torch, a fan
//! of smoke).

use bevy::prelude::*;

use super::Fields;
use super::spec::MAX_FIELD_RATE;

/// Adds `per_second` (the field's value × world units², negative to absorb) to field `field`
/// every second at the entity's `GlobalTransform`, spread to the four nearest cells.
#[derive(Component, Debug, Clone, PartialEq, Reflect)]
#[reflect(Component)]
#[require(Transform)]
pub struct FieldSource {
    /// The field's name.
    pub field: String,
    /// The amount a second.
    pub per_second: f32,
}

impl FieldSource {
    /// `per_second` into field `field`.
    pub fn new(field: impl Into<String>, per_second: f32) -> Self {
        Self {
            field: field.into(),
            per_second,
        }
    }
}

/// `FieldSystems::Deposit`: every [`FieldSource`] adds its tick's amount. A source whose
/// amount is not finite or beyond [`MAX_FIELD_RATE`], or whose field does not exist, adds
/// nothing (warned once).
pub(crate) fn deposit_sources(
    time: Res<Time>,
    mut fields: ResMut<Fields>,
    sources: Query<(&FieldSource, &GlobalTransform)>,
) {
    let dt = time.delta_secs();
    for (s, at) in &sources {
        let ok = s.per_second.is_finite() && s.per_second.abs() <= MAX_FIELD_RATE;
        match fields.get_mut(&s.field) {
            Some(field) if ok => field.deposit(at.translation().truncate(), s.per_second * dt),
            _ => warn_once!(
                "bevy_ips: a FieldSource into '{}' at {} a second adds nothing (no such field, \
                 or not finite or above {MAX_FIELD_RATE})",
                s.field,
                s.per_second
            ),
        }
    }
}
