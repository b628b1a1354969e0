//! [`FieldPushes`]: the fields that push a particle system's particles down their gradient
//! (sparks blown out of the hottest air, gas spreading away from where it is dense).

use bevy::prelude::*;

use super::pool::ParticlePool;
use crate::error::{IpsError, at_most, finite};
use crate::fields::{Fields, MAX_FIELD_RATE};

/// One field that pushes a particle system: an acceleration of `−strength · ∇field` (world units
/// a second², the gradient in the field's value per world unit), so a positive strength pushes
/// down the gradient, from high values to low, and a negative one pulls up it.
#[derive(Debug, Clone, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
pub struct FieldPush {
    /// The field's name.
    pub field: String,
    /// World units² a second² per unit of the field's value.
    pub strength: f32,
}

impl FieldPush {
    /// Pushed down field `field`'s gradient with `strength`.
    pub fn new(field: impl Into<String>, strength: f32) -> Self {
        Self {
            field: field.into(),
            strength,
        }
    }

    /// Checks the strength (finite, at most [`MAX_FIELD_RATE`] either way).
    pub fn validate(&self) -> Result<(), IpsError> {
        finite("FieldPush::strength", self.strength as f64)?;
        at_most(
            "FieldPush::strength",
            self.strength.abs() as f64,
            MAX_FIELD_RATE as f64,
        )
    }
}

/// The fields that push a particle system (on the system's entity, beside its pool).
#[derive(Component, Debug, Clone, Default, PartialEq, Reflect)]
#[reflect(Component)]
pub struct FieldPushes(pub Vec<FieldPush>);

/// `Integrate`, before the particles move: each system's particles accelerate down the
/// gradients of their fields (last tick's fields, where the particles are). A bad entry
/// (written directly) is skipped, warned once; a field that does not exist pushes nothing.
pub(crate) fn push_by_fields(
    time: Res<Time>,
    fields: Option<Res<Fields>>,
    mut systems: Query<(&mut ParticlePool, &FieldPushes)>,
) {
    let Some(fields) = fields else {
        return;
    };
    let dt = time.delta_secs();
    for (mut pool, pushes) in &mut systems {
        for push in &pushes.0 {
            if push.validate().is_err() {
                warn_once!(
                    "bevy_ips: a FieldPush in '{}' is not valid; skipped",
                    push.field
                );
                continue;
            }
            let Some(field) = fields.get(&push.field) else {
                continue;
            };
            let n = pool.len();
            let pool = &mut *pool;
            let (positions, velocities) = (&pool.position[..n], &mut pool.velocity[..n]);
            let k = -push.strength * dt;
            for (p, v) in positions.iter().zip(velocities) {
                let dv = field.gradient(*p) * k;
                *v = (*v + dv).clamp(Vec2::splat(-MAX_FIELD_RATE), Vec2::splat(MAX_FIELD_RATE));
            }
        }
    }
}
