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
    /// On a square lattice: the `k`-th particle of a batch (a prefill, a burst, a tick's
    /// emission) at column `k % columns` and row `k / columns`, `spacing` apart, the rows
    /// centred on the emitter and stacked upward from it. A block of liquid at rest, a wall of
    /// sand.
    Lattice {
        /// Particles in a row (at least 1).
        columns: u32,
        /// The distance between neighbours in a row and between rows.
        spacing: f32,
    },
}

impl EmitterShape {
    /// The offset of the `k`-th particle of a batch: drawn from `rng`, or for a
    /// [`Lattice`](Self::Lattice) its place.
    pub fn offset(&self, k: u32, rng: &mut impl rand::Rng) -> Vec2 {
        match *self {
            EmitterShape::Lattice { columns, spacing } => {
                let columns = columns.max(1);
                let (col, row) = ((k % columns) as f32, (k / columns) as f32);
                let centre = (columns - 1) as f32 * 0.5;
                Vec2::new((col - centre) * spacing, row * spacing)
            }
            _ => self.sample(rng),
        }
    }

    /// Draws an offset from the emitter's position (a [`Lattice`](Self::Lattice) gives its
    /// first place: see [`offset`](Self::offset)).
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
            EmitterShape::Lattice { columns, spacing } => {
                Vec2::new(-((columns.max(1) - 1) as f32) * 0.5 * spacing, 0.0)
            }
        }
    }
}
