//! [`EmitterShape`]: where an emitter's particles appear around it.

use bevy::prelude::*;
use rand::RngExt;

/// Where, relative to the emitter's position (its `Transform`, under its parent's
/// `GlobalTransform` if it has one), new particles appear.
#[derive(Debug, Clone, Copy, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub enum EmitterShape {
    /// At the emitter, offset by `U(-spread, spread)` per axis.
    Point {
        /// Half-extent of the rectangular spread per axis.
        spread: Vec2,
    },
    /// Uniformly along the segment from `start` to `end` (offsets from the emitter).
    Line {
        /// One end.
        start: Vec2,
        /// The other end.
        end: Vec2,
    },
    /// Uniformly inside the rectangle `±half_extents` around the emitter.
    Rect {
        /// Half-extents.
        half_extents: Vec2,
    },
}

impl EmitterShape {
    /// Draws an offset from the emitter's position.
    pub fn sample(&self, rng: &mut impl rand::Rng) -> Vec2 {
        let sym = |rng: &mut dyn FnMut() -> f32, h: f32| (2.0 * rng() - 1.0) * h;
        let mut u = || rng.random::<f32>();
        match *self {
            EmitterShape::Point { spread } => {
                Vec2::new(sym(&mut u, spread.x), sym(&mut u, spread.y))
            }
            EmitterShape::Rect { half_extents } => {
                Vec2::new(sym(&mut u, half_extents.x), sym(&mut u, half_extents.y))
            }
            EmitterShape::Line { start, end } => start.lerp(end, u()),
        }
    }
}
