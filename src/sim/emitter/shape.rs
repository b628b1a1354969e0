//! [`EmitterShape`]: where an emitter's particles appear around it.

use core::f32::consts::TAU;

use bevy::prelude::*;
use rand::RngExt;

use crate::error::{IpsError, finite, non_negative, positive};

/// Where, relative to the emitter's position (its `Transform`, under its parent's
/// `GlobalTransform` if it has one), new particles appear. The emitter's rotation turns the
/// shape (its scale does not size it).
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
    /// Uniformly inside the disk of `radius` around the emitter.
    Circle {
        /// The disk's radius.
        radius: f32,
    },
    /// Uniformly on the circle of `radius` around the emitter (its edge only).
    Ring {
        /// The circle's radius.
        radius: f32,
    },
    /// Uniformly on an arc of the circle of `radius`: from `start` radians (counter-clockwise
    /// from the emitter's +x) through `sweep` radians (negative: clockwise).
    Arc {
        /// The circle's radius.
        radius: f32,
        /// Where the arc begins, radians.
        start: f32,
        /// How far it goes, radians (at most a turn either way).
        sweep: f32,
    },
    /// Uniformly along the edge of the rectangle `±half_extents` around the emitter.
    RectEdge {
        /// Half-extents.
        half_extents: Vec2,
    },
}

/// Which way an emitter's new particles move. Every mode is turned by the emitter's rotation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
pub enum EmitDirection {
    /// The template's velocity, as drawn.
    #[default]
    Template,
    /// The template velocity's speed, away from the shape's centre (a burst from a ring; a
    /// particle at the centre goes along the emitter's up).
    Outward,
    /// The template velocity's speed along the emitter's up (+y turned by its rotation): a
    /// torch's flame, a jet's exhaust.
    Along,
}

impl EmitDirection {
    /// Every mode, for pickers.
    pub const ALL: [EmitDirection; 3] = [
        EmitDirection::Template,
        EmitDirection::Outward,
        EmitDirection::Along,
    ];

    /// Whether it is the default, [`Template`](Self::Template).
    pub fn is_template(&self) -> bool {
        *self == EmitDirection::Template
    }

    /// A short lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            EmitDirection::Template => "template",
            EmitDirection::Outward => "outward",
            EmitDirection::Along => "along",
        }
    }

    /// The unturned velocity of a particle at `offset` whose template drew `drawn`.
    pub fn velocity(self, drawn: Vec2, offset: Vec2) -> Vec2 {
        match self {
            EmitDirection::Template => drawn,
            EmitDirection::Outward => offset.try_normalize().unwrap_or(Vec2::Y) * drawn.length(),
            EmitDirection::Along => Vec2::Y * drawn.length(),
        }
    }
}

impl EmitterShape {
    /// Checks the shape's numbers; the error names the field.
    pub fn validate(&self) -> Result<(), IpsError> {
        let vec = |field, v: Vec2| {
            finite(field, v.x as f64)?;
            finite(field, v.y as f64)
        };
        match *self {
            EmitterShape::Point { spread } => vec("EmitterShape::Point::spread", spread),
            EmitterShape::Rect { half_extents } => {
                vec("EmitterShape::Rect::half_extents", half_extents)
            }
            EmitterShape::Line { start, end } => {
                vec("EmitterShape::Line::start", start)?;
                vec("EmitterShape::Line::end", end)
            }
            EmitterShape::Lattice { columns, spacing } => {
                positive("EmitterShape::Lattice::columns", columns as f64)?;
                positive("EmitterShape::Lattice::spacing", spacing as f64)
            }
            EmitterShape::Circle { radius } => non_negative("EmitterShape::Circle::radius", radius),
            EmitterShape::Ring { radius } => non_negative("EmitterShape::Ring::radius", radius),
            EmitterShape::Arc {
                radius,
                start,
                sweep,
            } => {
                non_negative("EmitterShape::Arc::radius", radius)?;
                finite("EmitterShape::Arc::start", start as f64)?;
                crate::error::at_most("EmitterShape::Arc::sweep", sweep.abs() as f64, TAU as f64)
            }
            EmitterShape::RectEdge { half_extents } => {
                non_negative("EmitterShape::RectEdge::half_extents", half_extents.x)?;
                non_negative("EmitterShape::RectEdge::half_extents", half_extents.y)
            }
        }
    }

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
            // Uniform over the disk: the radius as the square root of a uniform draw.
            EmitterShape::Circle { radius } => {
                let r = radius * u().sqrt();
                Vec2::from_angle(TAU * u()) * r
            }
            EmitterShape::Ring { radius } => Vec2::from_angle(TAU * u()) * radius,
            EmitterShape::Arc {
                radius,
                start,
                sweep,
            } => Vec2::from_angle(start + sweep * u()) * radius,
            EmitterShape::RectEdge { half_extents } => on_rect_edge(half_extents, u()),
        }
    }
}

/// The point a share `t` (`0..1`) of the way round the edge of the rectangle `±h`,
/// counter-clockwise from its lower-left corner.
fn on_rect_edge(h: Vec2, t: f32) -> Vec2 {
    let (w, ht) = (2.0 * h.x, 2.0 * h.y);
    let mut d = t * 2.0 * (w + ht);
    if d < w {
        return Vec2::new(-h.x + d, -h.y);
    }
    d -= w;
    if d < ht {
        return Vec2::new(h.x, -h.y + d);
    }
    d -= ht;
    if d < w {
        return Vec2::new(h.x - d, h.y);
    }
    Vec2::new(-h.x, h.y - (d - w).min(ht))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn draws(shape: EmitterShape) -> Vec<Vec2> {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(7);
        (0..4000).map(|_| shape.sample(&mut rng)).collect()
    }

    #[test]
    fn circles_rings_and_arcs_put_their_particles_where_they_say() {
        let disk = draws(EmitterShape::Circle { radius: 10.0 });
        assert!(disk.iter().all(|p| p.length() <= 10.0 + 1e-4));
        // Uniform over the area: a quarter of the draws within half the radius (se 0.007).
        let inner = disk.iter().filter(|p| p.length() < 5.0).count() as f32 / 4000.0;
        assert!((inner - 0.25).abs() < 0.03, "{inner}");
        let ring = draws(EmitterShape::Ring { radius: 10.0 });
        assert!(ring.iter().all(|p| (p.length() - 10.0).abs() < 1e-4));
        let mean = ring.iter().copied().sum::<Vec2>() / 4000.0;
        assert!(mean.length() < 0.5, "{mean}");
        let arc = draws(EmitterShape::Arc {
            radius: 5.0,
            start: 0.0,
            sweep: core::f32::consts::FRAC_PI_2,
        });
        assert!(arc.iter().all(|p| p.x >= -1e-4 && p.y >= -1e-4));
        assert!(arc.iter().all(|p| (p.length() - 5.0).abs() < 1e-4));
    }

    #[test]
    fn the_edge_of_a_rectangle_is_covered_evenly() {
        let h = Vec2::new(4.0, 1.0);
        let edge = draws(EmitterShape::RectEdge { half_extents: h });
        let on_edge = |p: &Vec2| {
            ((p.x.abs() - 4.0).abs() < 1e-4 && p.y.abs() <= 1.0 + 1e-4)
                || ((p.y.abs() - 1.0).abs() < 1e-4 && p.x.abs() <= 4.0 + 1e-4)
        };
        assert!(edge.iter().all(on_edge));
        // The long sides are 16 of the perimeter's 20: 78% of the draws have |x| < 3.9
        // (se 0.007).
        let long = edge.iter().filter(|p| p.x.abs() < 3.9).count() as f32 / 4000.0;
        assert!((long - 0.78).abs() < 0.03, "{long}");
    }

    #[test]
    fn outward_points_away_from_the_centre_at_the_template_speed() {
        let v = EmitDirection::Outward.velocity(Vec2::new(3.0, 4.0), Vec2::new(0.0, -2.0));
        assert!((v - Vec2::new(0.0, -5.0)).length() < 1e-6);
        assert_eq!(
            EmitDirection::Along.velocity(Vec2::new(3.0, 4.0), Vec2::X),
            Vec2::Y * 5.0
        );
        assert_eq!(
            EmitDirection::Outward.velocity(Vec2::X, Vec2::ZERO),
            Vec2::Y
        );
    }
}
