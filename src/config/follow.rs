//! Bounds that follow the game: [`BoundsFollow`] on a camera or any entity moves
//! [`IpsConfig::bounds`](super::IpsConfig::bounds) with it, so a scrolling level keeps its
//! particles alive around the view.

use bevy::prelude::*;

use super::IpsConfig;

/// Put on one entity with a `GlobalTransform` (the camera, the player): every tick the world
/// bounds become the rectangle of `half_size` around it (plus `offset`). The grid covers that
/// region; particles of `Die` systems that end outside it die, as at a fixed edge, and
/// [`EdgeBehavior::Keep`](crate::sim::EdgeBehavior::Keep) systems live on outside it.
///
/// Cost: the grid and its per-tick arrays are sized by the region, whatever it follows, so
/// nothing changes per tick but the rectangle (a cheap validation of the moved config). With
/// several such entities the first in entity order is followed, and a warning is logged once.
#[derive(Component, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Component)]
#[require(Transform)]
pub struct BoundsFollow {
    /// Half the region's size, in world units.
    pub half_size: Vec2,
    /// The region's centre relative to the entity.
    pub offset: Vec2,
}

impl BoundsFollow {
    /// A region of `half_size` centred on the entity.
    pub fn new(half_size: Vec2) -> Self {
        Self {
            half_size,
            offset: Vec2::ZERO,
        }
    }
}

/// `Emit`, first: the bounds around the followed entity (as of its last transform propagation).
pub(crate) fn follow_bounds(
    follow: Query<(Entity, &BoundsFollow, &GlobalTransform)>,
    mut config: ResMut<IpsConfig>,
    mut warned: Local<bool>,
) {
    let mut found = follow.iter().min_by_key(|(e, ..)| *e);
    if follow.iter().nth(1).is_some() && !*warned {
        *warned = true;
        warn!("bevy_ips: several BoundsFollow entities; the bounds follow the first");
    }
    // (`warned` is one flag for both warnings: each is worth saying once.)
    let Some((_, f, at)) = found.take() else {
        return;
    };
    let centre = at.translation().truncate() + f.offset;
    let bounds = Rect::from_center_half_size(centre, f.half_size);
    if config.bounds == bounds {
        return;
    }
    // A region the config cannot take (no area, too many cells) is refused here, once, rather
    // than refused again every tick by the config's guard.
    let moved = IpsConfig {
        bounds,
        ..config.clone()
    };
    match moved.validate() {
        Ok(()) => config.bounds = bounds,
        Err(e) if !*warned => {
            *warned = true;
            error!("{e} (BoundsFollow's region is refused; the bounds stay)");
        }
        Err(_) => {}
    }
}
