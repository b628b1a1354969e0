//! [`ParticleTemplate`]: the distributions a system's new particles are drawn from.

use bevy::prelude::*;
use rand::{Rng, RngExt};

use crate::error::IpsError;

/// A uniform distribution over `min..=max` (equal bounds give a constant).
#[derive(Debug, Clone, Copy, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub struct UniformF32 {
    /// Lower bound.
    pub min: f32,
    /// Upper bound.
    pub max: f32,
}

impl UniformF32 {
    /// `U(min, max)`.
    pub const fn new(min: f32, max: f32) -> Self {
        Self { min, max }
    }

    /// The constant `v`.
    pub const fn constant(v: f32) -> Self {
        Self { min: v, max: v }
    }

    /// The symmetric range `U(-half, half)`.
    pub const fn symmetric(half: f32) -> Self {
        Self {
            min: -half,
            max: half,
        }
    }

    /// The mean, `(min + max) / 2`.
    pub fn mean(&self) -> f32 {
        0.5 * (self.min + self.max)
    }

    /// Draws one value.
    #[inline]
    pub fn sample(&self, rng: &mut impl Rng) -> f32 {
        if self.min == self.max {
            return self.min;
        }
        let u: f32 = rng.random();
        self.min + (self.max - self.min) * u
    }

    pub(crate) fn validate(&self, field: &'static str) -> Result<(), IpsError> {
        if self.min.is_finite() && self.max.is_finite() && self.min <= self.max {
            Ok(())
        } else {
            Err(IpsError::EmptyRange {
                field,
                min: self.min as f64,
                max: self.max as f64,
            })
        }
    }
}

/// How a new particle's own colour is chosen (kept per particle as 8-bit sRGB with alpha).
#[derive(Debug, Clone, Copy, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub enum ColorDist {
    /// Always this colour.
    Fixed(Color),
    /// A uniform mix of `a` and `b` with one `u ~ U(0, 1)` for all channels, in sRGB (the
    /// thesis's mix; a [`ColorOverLife`](crate::sim::ColorOverLife) gradient mixes in linear).
    Mix(Color, Color),
}

impl ColorDist {
    /// Draws a colour as 8-bit sRGB with alpha.
    pub fn sample(&self, rng: &mut impl Rng) -> [u8; 4] {
        let c = match *self {
            ColorDist::Fixed(c) => c.to_srgba(),
            ColorDist::Mix(a, b) => a.to_srgba().mix(&b.to_srgba(), rng.random::<f32>()),
        };
        to_rgba8(c)
    }

    /// Checks that every channel is finite (a NaN colour would draw nothing, silently).
    pub fn validate(&self) -> Result<(), IpsError> {
        let (a, b) = match *self {
            ColorDist::Fixed(c) => (c, c),
            ColorDist::Mix(a, b) => (a, b),
        };
        [a.to_srgba(), b.to_srgba()]
            .iter()
            .flat_map(|c| c.to_f32_array())
            .try_for_each(|v| crate::error::finite("ParticleTemplate::color", v as f64))
    }
}

/// An sRGB colour as 8-bit channels (each clamped to `0..=1`, rounded).
pub fn to_rgba8(c: Srgba) -> [u8; 4] {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    [q(c.red), q(c.green), q(c.blue), q(c.alpha)]
}

/// 8-bit sRGB channels back as a colour.
pub fn from_rgba8(c: [u8; 4]) -> Srgba {
    Srgba::rgba_u8(c[0], c[1], c[2], c[3])
}

/// The distributions of a system's new particles: velocity per axis, size, lifetime and colour.
/// Emitters use it (unless they carry their own) and so do reactions that turn a particle into this
/// system.
#[derive(Component, Debug, Clone, Copy, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields, default))]
#[reflect(Component)]
pub struct ParticleTemplate {
    /// Horizontal velocity, world units per second.
    pub velocity_x: UniformF32,
    /// Vertical velocity, world units per second.
    pub velocity_y: UniformF32,
    /// Square side, world units.
    pub size: UniformF32,
    /// Lifetime, seconds.
    pub lifetime: UniformF32,
    /// Base colour.
    pub color: ColorDist,
}

impl Default for ParticleTemplate {
    fn default() -> Self {
        Self {
            velocity_x: UniformF32::constant(0.0),
            velocity_y: UniformF32::constant(0.0),
            size: UniformF32::constant(0.01),
            lifetime: UniformF32::constant(1.0),
            color: ColorDist::Fixed(Color::WHITE),
        }
    }
}

impl ParticleTemplate {
    /// Checks every range: finite, `min <= max`, sizes non-negative, lifetimes positive.
    pub fn validate(&self) -> Result<(), IpsError> {
        self.velocity_x.validate("ParticleTemplate::velocity_x")?;
        self.velocity_y.validate("ParticleTemplate::velocity_y")?;
        self.size.validate("ParticleTemplate::size")?;
        self.lifetime.validate("ParticleTemplate::lifetime")?;
        if self.size.min < 0.0 {
            return Err(IpsError::EmptyRange {
                field: "ParticleTemplate::size (must be >= 0)",
                min: self.size.min as f64,
                max: self.size.max as f64,
            });
        }
        crate::error::positive("ParticleTemplate::lifetime.min", self.lifetime.min as f64)?;
        self.color.validate()
    }

    /// Draws a new particle at `position`.
    pub fn sample(&self, position: Vec2, rng: &mut impl Rng) -> super::Particle {
        let velocity = Vec2::new(self.velocity_x.sample(rng), self.velocity_y.sample(rng));
        let size = self.size.sample(rng);
        let lifetime = self.lifetime.sample(rng);
        let color = self.color.sample(rng);
        super::Particle {
            position,
            velocity,
            size,
            life: lifetime,
            lifetime,
            color,
        }
    }
}
