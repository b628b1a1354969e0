//! [`IpsCollider`]: a game entity's shape that particles can hit, and the exact tests.

use std::borrow::Cow;

use bevy::prelude::*;

/// The shape of a collider, in its entity's frame: the entity's `GlobalTransform` places it
/// (translation, rotation about z, and scale on the extents).
#[derive(Debug, Clone, Copy, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub enum ColliderShape {
    /// A disc of `radius`.
    Circle {
        /// Radius in world units (times the larger of the entity's x and y scale).
        radius: f32,
    },
    /// A rectangle of `half_size`, rotated with the entity.
    Rect {
        /// Half-extents in world units (times the entity's scale).
        half_size: Vec2,
    },
}

/// Makes a game entity (a roof, a wall, the player's shield) something particles can hit.
/// [`ColliderRule`](super::ColliderRule)s name it by `group` and say what happens to a particle
/// that touches it. The entity needs a `GlobalTransform` (a `Transform` is required).
#[derive(Component, Debug, Clone, PartialEq, Reflect)]
#[reflect(Component)]
#[require(Transform)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub struct IpsCollider {
    /// The name rules know it by (several entities may share one: "walls").
    pub group: Cow<'static, str>,
    /// Its shape.
    pub shape: ColliderShape,
}

impl IpsCollider {
    /// A disc of `radius` in `group`.
    pub fn circle(group: impl Into<Cow<'static, str>>, radius: f32) -> Self {
        Self {
            group: group.into(),
            shape: ColliderShape::Circle { radius },
        }
    }

    /// The collider in units `k` times smaller: its extents times `k` (see
    /// [`Preset::scaled`](crate::sim::Preset::scaled)).
    pub fn scaled(mut self, k: f32) -> Self {
        self.shape = match self.shape {
            ColliderShape::Circle { radius } => ColliderShape::Circle { radius: radius * k },
            ColliderShape::Rect { half_size } => ColliderShape::Rect {
                half_size: half_size * k,
            },
        };
        self
    }

    /// A rectangle of `half_size` in `group`.
    pub fn rect(group: impl Into<Cow<'static, str>>, half_size: Vec2) -> Self {
        Self {
            group: group.into(),
            shape: ColliderShape::Rect { half_size },
        }
    }

    /// How many particles of `pool` have their centre inside the collider placed at
    /// `transform` (a bucket that fills, a goal a liquid reaches); 0 for a shape with an extent
    /// that is not finite and positive. A pass over the pool: ask once a tick or less.
    pub fn count_inside(
        &self,
        pool: &crate::sim::ParticlePool,
        transform: &GlobalTransform,
    ) -> usize {
        let Some(placed) = Placed::new(self.shape, transform) else {
            return 0;
        };
        pool.positions()
            .iter()
            .filter(|p| placed.touches(**p, 0.0))
            .count()
    }
}

/// A collider placed in the world this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Placed {
    pub centre: Vec2,
    /// Unit x axis of the rectangle's frame (`(1, 0)` unrotated).
    pub axis: Vec2,
    pub kind: Kind,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Kind {
    Circle(f32),
    Rect(Vec2),
}

/// Where a particle touches a collider: the outward normal of the surface and how deep it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Touch {
    pub normal: Vec2,
    pub depth: f32,
}

impl Placed {
    /// `shape` at `transform` (`None` if an extent is not finite and positive).
    pub fn new(shape: ColliderShape, transform: &GlobalTransform) -> Option<Self> {
        let (scale, rotation, translation) = transform.to_scale_rotation_translation();
        let axis = (rotation * Vec3::X).truncate().normalize_or(Vec2::X);
        let kind = match shape {
            ColliderShape::Circle { radius } => {
                Kind::Circle(radius * scale.x.abs().max(scale.y.abs()))
            }
            ColliderShape::Rect { half_size } => Kind::Rect(half_size * scale.truncate().abs()),
        };
        let ok = match kind {
            Kind::Circle(r) => r.is_finite() && r > 0.0,
            Kind::Rect(h) => h.is_finite() && h.x > 0.0 && h.y > 0.0,
        };
        let centre = translation.truncate();
        (ok && centre.is_finite()).then_some(Self { centre, axis, kind })
    }

    /// The world-aligned box around it.
    pub fn aabb(&self) -> Rect {
        let half = match self.kind {
            Kind::Circle(r) => Vec2::splat(r),
            Kind::Rect(h) => {
                let (a, b) = (self.axis, self.axis.perp());
                (a * h.x).abs() + (b * h.y).abs()
            }
        };
        Rect::from_center_half_size(self.centre, half)
    }

    /// Whether a particle at `p` of radius `r` touches it (distance from the surface at most
    /// `r`, or inside): exact, the reference for every search.
    #[inline]
    pub fn touches(&self, p: Vec2, r: f32) -> bool {
        match self.kind {
            Kind::Circle(radius) => {
                let s = radius + r;
                (p - self.centre).length_squared() <= s * s
            }
            Kind::Rect(h) => {
                let d = self.local(p);
                let outside = (d.abs() - h).max(Vec2::ZERO);
                outside.length_squared() <= r * r
            }
        }
    }

    /// The particle's position in the rectangle's frame.
    #[inline]
    fn local(&self, p: Vec2) -> Vec2 {
        let d = p - self.centre;
        Vec2::new(d.dot(self.axis), d.dot(self.axis.perp()))
    }

    /// The outward normal and the depth of a touching particle moving at `v`: at the closest
    /// surface point from outside; from inside (a fast particle went deeper than its radius in
    /// one tick), out through the side it came in by, the one its velocity crossed last.
    pub fn touch(&self, p: Vec2, r: f32, v: Vec2) -> Touch {
        match self.kind {
            Kind::Circle(radius) => {
                let d = p - self.centre;
                let len = d.length();
                let normal = if len > 0.0 {
                    d / len
                } else {
                    -v.normalize_or(Vec2::NEG_Y)
                };
                Touch {
                    normal,
                    depth: radius + r - len,
                }
            }
            Kind::Rect(h) => {
                let l = self.local(p);
                let outside = (l.abs() - h).max(Vec2::ZERO);
                let (normal_local, depth) = if outside != Vec2::ZERO {
                    let len = outside.length();
                    (outside * l.signum() / len, r - len)
                } else {
                    entry_side(l, h, self.local_dir(v), r)
                };
                let normal = self.axis * normal_local.x + self.axis.perp() * normal_local.y;
                Touch { normal, depth }
            }
        }
    }

    /// A direction in the rectangle's frame.
    #[inline]
    fn local_dir(&self, v: Vec2) -> Vec2 {
        Vec2::new(v.dot(self.axis), v.dot(self.axis.perp()))
    }
}

/// For a point `l` inside a rectangle of half-size `h` (its frame), moving at `v`: the side it
/// came in by (outward normal) and the depth to push it out by (to radius `r` outside). Each
/// axis's entry side is the one behind the motion; the axis whose side was crossed last (the
/// shorter way back along `v`) wins. At rest, the nearest side.
fn entry_side(l: Vec2, h: Vec2, v: Vec2, r: f32) -> (Vec2, f32) {
    let side = |l: f32, v: f32| if v != 0.0 { -v.signum() } else { l.signum() };
    let (sx, sy) = (side(l.x, v.x), side(l.y, v.y));
    // Distance back to each entry side, and the time it took.
    let (dx, dy) = (h.x - sx * l.x, h.y - sy * l.y);
    let back = |d: f32, v: f32| if v != 0.0 { d / v.abs() } else { f32::INFINITY };
    let (tx, ty) = (back(dx, v.x), back(dy, v.y));
    let x_wins = if tx.is_finite() || ty.is_finite() {
        tx < ty
    } else {
        dx < dy
    };
    if x_wins {
        (Vec2::new(sx, 0.0), dx + r)
    } else {
        (Vec2::new(0.0, sy), dy + r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rotated_rectangle_is_tested_in_its_frame() {
        let t = GlobalTransform::from(
            Transform::from_xyz(1.0, 0.0, 0.0).with_rotation(Quat::from_rotation_z(0.5)),
        );
        let c = Placed::new(
            ColliderShape::Rect {
                half_size: Vec2::new(0.4, 0.1),
            },
            &t,
        )
        .unwrap();
        let along = c.centre + c.axis * 0.39;
        assert!(c.touches(along, 0.0));
        assert!(!c.touches(c.centre + c.axis.perp() * 0.2, 0.05));
        assert!(c.touches(c.centre + c.axis.perp() * 0.14, 0.05));
        let aabb = c.aabb();
        for k in 0..100 {
            let a = k as f32 / 100.0 * core::f32::consts::TAU;
            let p = c.centre + Vec2::new(a.cos(), a.sin()) * 0.45;
            if c.touches(p, 0.0) {
                assert!(aabb.contains(p));
            }
        }
        let touch = c.touch(c.centre + c.axis.perp() * 0.12, 0.05, Vec2::ZERO);
        assert!((touch.normal - c.axis.perp()).length() < 1e-5);
        assert!((touch.depth - 0.03).abs() < 1e-5);
    }

    #[test]
    fn a_fast_particle_inside_goes_back_out_the_way_it_came() {
        let t = GlobalTransform::IDENTITY;
        let c = Placed::new(
            ColliderShape::Rect {
                half_size: Vec2::new(0.5, 0.02),
            },
            &t,
        )
        .unwrap();
        // Fell through the top past the middle: out through the top, not the nearer bottom.
        let touch = c.touch(Vec2::new(0.1, -0.01), 0.005, Vec2::new(0.0, -1.0));
        assert_eq!(touch.normal, Vec2::Y);
        assert!((touch.depth - 0.035).abs() < 1e-6);
        // Moving right into the left end: out through the left.
        let touch = c.touch(Vec2::new(-0.49, 0.0), 0.0, Vec2::new(1.0, -0.01));
        assert_eq!(touch.normal, Vec2::NEG_X);
    }

    #[test]
    fn scale_applies_and_bad_extents_are_none() {
        let t = GlobalTransform::from(Transform::from_scale(Vec3::splat(2.0)));
        let c = Placed::new(ColliderShape::Circle { radius: 1.0 }, &t).unwrap();
        assert!(c.touches(Vec2::new(1.9, 0.0), 0.0));
        let z = Placed::new(
            ColliderShape::Rect {
                half_size: Vec2::new(0.0, 1.0),
            },
            &t,
        );
        assert!(z.is_none());
    }
}
