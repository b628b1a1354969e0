//! The motion a system moves by (not the force rules): its acceleration and drag when valid,
//! else the last valid ones (an invalid edit is refused with one logged error).

use bevy::ecs::entity::{EntityHashMap, EntityHashSet};
use bevy::prelude::*;

use super::super::system::{Acceleration, Drag};

/// The acceleration and drag last seen valid on each system: an invalid edit (a NaN acceleration, a negative
/// drag) is refused with one logged error and the system keeps moving by these.
#[derive(Default)]
pub(crate) struct LastGoodMotion {
    good: EntityHashMap<(Vec2, Option<Drag>)>,
    /// Systems whose motion is bad now (logged once until they are good again).
    bad: EntityHashSet,
}

/// The system's acceleration and drag if they are valid (remembered as the last good ones);
/// otherwise the last good ones, with an error logged when the bad value first appears.
pub(super) fn motion_of(
    entity: Entity,
    acceleration: Option<&Acceleration>,
    drag: Option<&Drag>,
    last_good: &mut LastGoodMotion,
) -> (Vec2, Option<Drag>) {
    let checked = acceleration
        .map_or(Ok(()), Acceleration::validate)
        .and_then(|_| drag.map_or(Ok(()), Drag::validate));
    let now = (acceleration.map_or(Vec2::ZERO, |a| a.0), drag.copied());
    match checked {
        Ok(()) => {
            last_good.good.insert(entity, now);
            last_good.bad.remove(&entity);
            now
        }
        Err(e) => {
            if last_good.bad.insert(entity) {
                error!("{e} (particle system {entity} keeps its last valid acceleration and drag)");
            }
            let kept = last_good.good.get(&entity).copied();
            kept.unwrap_or((Vec2::ZERO, None))
        }
    }
}
