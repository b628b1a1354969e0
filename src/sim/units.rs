//! The game's units: every length of a preset scaled together, so that an effect made in the
//! thesis world (x in ±16/9, y in ±1) looks the same in a pixel-unit `Camera2d` game.
//!
//! A length scales by `k` (sizes, spreads, positions, extents), a speed by `k` (velocities), an
//! acceleration by `k`; times (lifetimes, drag coefficients, rates) do not change. With `k` a
//! power of two every product is exact, so a scaled effect runs exactly the unscaled one, `k`
//! times larger.

use bevy::prelude::*;

use super::emitter::{Emitter, EmitterShape};
use super::presets::Preset;
use super::system::Acceleration;
use super::template::{ParticleTemplate, UniformF32};
use crate::error::{IpsError, positive};

/// Checks a scale factor: finite and `> 0`.
pub fn check_scale(field: &'static str, k: f32) -> Result<(), IpsError> {
    positive(field, k as f64)
}

impl UniformF32 {
    /// Both bounds times `k`.
    pub fn scaled(self, k: f32) -> Self {
        Self {
            min: self.min * k,
            max: self.max * k,
        }
    }
}

impl ParticleTemplate {
    /// Velocities and sizes times `k`; lifetimes and colours as they are.
    pub fn scaled(self, k: f32) -> Self {
        Self {
            velocity_x: self.velocity_x.scaled(k),
            velocity_y: self.velocity_y.scaled(k),
            size: self.size.scaled(k),
            ..self
        }
    }
}

impl EmitterShape {
    /// Every extent times `k`.
    pub fn scaled(self, k: f32) -> Self {
        match self {
            EmitterShape::Point { spread } => EmitterShape::Point { spread: spread * k },
            EmitterShape::Line { start, end } => EmitterShape::Line {
                start: start * k,
                end: end * k,
            },
            EmitterShape::Rect { half_extents } => EmitterShape::Rect {
                half_extents: half_extents * k,
            },
            EmitterShape::Lattice { columns, spacing } => EmitterShape::Lattice {
                columns,
                spacing: spacing * k,
            },
            EmitterShape::Circle { radius } => EmitterShape::Circle { radius: radius * k },
            EmitterShape::Ring { radius } => EmitterShape::Ring { radius: radius * k },
            EmitterShape::Arc {
                radius,
                start,
                sweep,
            } => EmitterShape::Arc {
                radius: radius * k,
                start,
                sweep,
            },
            EmitterShape::RectEdge { half_extents } => EmitterShape::RectEdge {
                half_extents: half_extents * k,
            },
        }
    }
}

impl Emitter {
    /// Its shape, template override and inherited velocity times `k`, its rate by distance
    /// divided by it (the rate as it is).
    pub fn scaled(mut self, k: f32) -> Self {
        self.shape = self.shape.scaled(k);
        self.template = self.template.map(|t| t.scaled(k));
        self.velocity *= k;
        self.per_distance /= k;
        self
    }
}

impl Preset {
    /// The preset in units `k` times smaller (`k` pixels per thesis unit: every length, speed
    /// and acceleration times `k`), e.g. `presets::fire().scaled(360.0)` for a 1280×720 window
    /// showing the thesis world.
    ///
    /// # Panics
    /// If `k` is not finite and positive (the message names it); see [`check_scale`].
    pub fn scaled(mut self, k: f32) -> Self {
        if let Err(e) = check_scale("Preset::scaled", k) {
            panic!("{e}");
        }
        self.template = self.template.scaled(k);
        self.acceleration = self.acceleration.map(|a| Acceleration(a.0 * k));
        self.emitter = self.emitter.map(|(e, at)| (e.scaled(k), at * k));
        // A deposit is an amount over an area: k² times as much in units k times smaller.
        for d in &mut self.deposits {
            d.per_second *= k * k;
        }
        // The same values over lengths k times longer: the gradient is k times weaker, and the
        // push it gives must be k times stronger.
        for p in &mut self.pushed_by {
            p.strength *= k * k;
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use crate::sim::presets;

    #[test]
    fn lengths_scale_and_times_stay() {
        let fire = presets::fire();
        let big = fire.clone().scaled(4.0);
        assert_eq!(big.template.size.max, 4.0 * fire.template.size.max);
        assert_eq!(
            big.template.velocity_y.min,
            4.0 * fire.template.velocity_y.min
        );
        assert_eq!(big.template.lifetime, fire.template.lifetime);
        assert_eq!(big.drag, fire.drag);
        let (e, at) = big.emitter.unwrap();
        let (e0, at0) = fire.emitter.unwrap();
        assert_eq!(at, 4.0 * at0);
        assert_eq!(e.rate, e0.rate);
        assert_eq!(e.shape, e0.shape.scaled(4.0));
    }

    #[test]
    #[should_panic(expected = "Preset::scaled must be finite and greater than zero, got 0")]
    fn a_zero_scale_is_refused_by_name() {
        let _ = presets::fire().scaled(0.0);
    }
}
