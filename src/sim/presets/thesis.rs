//! The thesis's particle systems with the exact parameters of its code, in its units (a world of
//! x in ±16/9, y in ±1: use them with [`IpsConfig::thesis`](crate::IpsConfig::thesis)).

use bevy::prelude::*;

use super::{Preset, emitter, top_edge};
use crate::sim::emitter::{Emitter, EmitterShape};
use crate::sim::look::ParticleTexture;
use crate::sim::over_life::ColorOverLife;
use crate::sim::system::{Acceleration, Drag, EdgeBehavior};
use crate::sim::template::{ColorDist, ParticleTemplate, UniformF32};

/// The thesis's fire colour, `(1, 0.8·(1 − t), 0)` in sRGB at age fraction `t`, as a gradient
/// of 17 stops (a linear-light gradient between them: within 0.01 of the formula).
pub fn thesis_fire_colors() -> ColorOverLife {
    ColorOverLife::from_fn(17, |t| Color::srgb(1.0, 0.8 * (1.0 - t), 0.0).into())
        .expect("finite stops in 0..=1")
}

/// Fire: pool 5000, 400/s at (0, −0.8), spread ±(0.1, 0.03); velocity x `U(−0.2, 0.2)`, y
/// `U(0.05, 0.1)`; size `U(0.01, 0.03)`; lifetime `U(3, 10)` s; drag `dv.x = −v.x (3 − f) dt`;
/// colour (1, 0.8·f, 0) with `f = remaining/lifetime`; no gravity.
pub fn fire() -> Preset {
    let mut p = Preset::new("fire", 5000);
    p.template = ParticleTemplate {
        velocity_x: UniformF32::new(-0.2, 0.2),
        velocity_y: UniformF32::new(0.05, 0.1),
        size: UniformF32::new(0.01, 0.03),
        lifetime: UniformF32::new(3.0, 10.0),
        color: ColorDist::Fixed(Color::srgb(1.0, 0.8, 0.0)),
    };
    p.drag = Some(Drag {
        young: Vec2::new(2.0, 0.0),
        old: Vec2::new(3.0, 0.0),
    });
    p.color_over_life = Some(thesis_fire_colors());
    p.system.draw_order = 2;
    p.emitter = Some((
        emitter(
            EmitterShape::Point {
                spread: Vec2::new(0.1, 0.03),
            },
            400.0,
        ),
        Vec2::new(0.0, -0.8),
    ));
    p
}

/// Rain: pool 2000, 200/s along the top edge of `bounds`; velocity x `U(−0.01, 0.01)`, y
/// `U(−1, −0.7)`; colour (0.2, 0.42, 0.65); size `U(0.005, 0.01)`; lifetime 10 s; gravity
/// (0, −0.8).
pub fn rain(bounds: Rect) -> Preset {
    let mut p = Preset::new("rain", 2000);
    p.template = ParticleTemplate {
        velocity_x: UniformF32::symmetric(0.01),
        velocity_y: UniformF32::new(-1.0, -0.7),
        size: UniformF32::new(0.005, 0.01),
        lifetime: UniformF32::constant(10.0),
        color: ColorDist::Fixed(Color::srgb(0.2, 0.42, 0.65)),
    };
    p.acceleration = Some(Acceleration(Vec2::new(0.0, -0.8)));
    p.system.draw_order = 1;
    p.emitter = Some((top_edge(bounds, 200.0), Vec2::ZERO));
    p
}

/// Snow: pool 3000, 50/s along the whole top edge of `bounds`; velocity x `U(−0.01, 0.01)`, y
/// `−U(0.1, 0.3)`; white; size `U(0.02, 0.04)`; lifetime 30 s; acceleration (0, −0.01); the
/// snowflake texture.
pub fn snow(bounds: Rect) -> Preset {
    let mut p = Preset::new("snow", 3000);
    p.template = ParticleTemplate {
        velocity_x: UniformF32::symmetric(0.01),
        velocity_y: UniformF32::new(-0.3, -0.1),
        size: UniformF32::new(0.02, 0.04),
        lifetime: UniformF32::constant(30.0),
        color: ColorDist::Fixed(Color::WHITE),
    };
    p.acceleration = Some(Acceleration(Vec2::new(0.0, -0.01)));
    p.texture = ParticleTexture::Snowflake;
    p.system.draw_order = 3;
    p.emitter = Some((top_edge(bounds, 50.0), Vec2::ZERO));
    p
}

/// Steam (spawned only by reactions): pool 500; velocity x `U(−0.05, 0.05)`, y `U(0.1, 0.2)`;
/// white; size `U(0.01, 0.03)`; lifetime `U(1, 3)` s; no emitter.
pub fn steam() -> Preset {
    let mut p = Preset::new("steam", 500);
    p.template = ParticleTemplate {
        velocity_x: UniformF32::symmetric(0.05),
        velocity_y: UniformF32::new(0.1, 0.2),
        size: UniformF32::new(0.01, 0.03),
        lifetime: UniformF32::new(1.0, 3.0),
        color: ColorDist::Fixed(Color::srgb(0.9, 0.9, 0.9)),
    };
    p.system.draw_order = 4;
    p
}

/// Random emissions: `capacity` pool, emitting `rate`/s uniformly over `bounds`; velocity
/// `U(−0.1, 0.1)²`; size `U(0.01, 0.04)`; lifetime 30 s; colour `color`.
pub fn random(
    name: &'static str,
    bounds: Rect,
    capacity: usize,
    rate: f32,
    color: Color,
) -> Preset {
    let mut p = Preset::new(name, capacity);
    p.template = ParticleTemplate {
        velocity_x: UniformF32::symmetric(0.1),
        velocity_y: UniformF32::symmetric(0.1),
        size: UniformF32::new(0.01, 0.04),
        lifetime: UniformF32::constant(30.0),
        color: ColorDist::Fixed(color),
    };
    p.emitter = Some((
        emitter(
            EmitterShape::Rect {
                half_extents: bounds.half_size(),
            },
            rate,
        ),
        bounds.center(),
    ));
    p
}

/// Particle soup: a pool of `n` filled at once uniformly over `bounds`; velocity
/// `U(−0.05, 0.05)²`; size 0.01; lifetime 1000 s; colour `color`. Soup particles bounce at the world
/// edge so the count stays constant, as the thesis intended (its code let them leave).
pub fn soup(name: &'static str, bounds: Rect, n: usize, color: Color) -> Preset {
    let mut p = Preset::new(name, n);
    p.template = ParticleTemplate {
        velocity_x: UniformF32::symmetric(0.05),
        velocity_y: UniformF32::symmetric(0.05),
        size: UniformF32::constant(0.01),
        lifetime: UniformF32::constant(1000.0),
        color: ColorDist::Fixed(color),
    };
    p.edge = EdgeBehavior::Bounce;
    p.emitter = Some((
        Emitter::prefill(EmitterShape::Rect {
            half_extents: bounds.half_size(),
        }),
        bounds.center(),
    ));
    p
}
