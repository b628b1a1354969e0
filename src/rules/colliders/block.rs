//! Colliders that block fields ([`FieldSpec::blocked_by`](crate::fields::FieldSpec)): each
//! tick, each such field's wall cells are those its groups' shapes cover.

use bevy::prelude::*;

use super::shape::{IpsCollider, Placed};
use crate::fields::Fields;

/// `FieldSystems::Block`: marks the cells each blocking collider covers in the fields that name
/// its group (after the fields have followed the bounds, before deposits and the step).
pub(crate) fn block_fields(
    colliders: Query<(&IpsCollider, &GlobalTransform)>,
    fields: Option<ResMut<Fields>>,
) {
    let Some(mut fields) = fields else {
        return;
    };
    if fields
        .iter()
        .all(|f| f.spec().blocked_by.is_empty() && f.walls().is_empty())
    {
        return;
    }
    for k in 0..fields.len() {
        let Some(field) = fields.at_mut(k) else {
            continue;
        };
        if field.spec().blocked_by.is_empty() {
            field.clear_walls();
            continue;
        }
        field.open_walls();
        for (c, t) in &colliders {
            if !field.spec().blocked_by.iter().any(|g| *g == c.group) {
                continue;
            }
            if let Some(placed) = Placed::new(c.shape, t) {
                field.wall_in(placed.aabb(), |p, reach| placed.touches(p, reach));
            }
        }
    }
}
