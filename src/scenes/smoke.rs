//! `smoke_in_wind`: the thesis's fire warms the air, the warm air rises (buoyancy), and the
//! smoke the fire gives off rises with it and drifts in a wind that the panel sets.

use bevy::prelude::*;

use super::{SceneParams, thesis_spec, world};
use crate::effects::EffectSpec;
use crate::fields::{AirSpec, FieldEdges, FieldSpec};
use crate::sim::{
    ColorDist, Drag, Emitter, EmitterShape, OpacityOverLife, ParticleTemplate, Preset,
    SizeOverLife, UniformF32, presets,
};

/// The heat field's name.
pub const HEAT: &str = "heat";

/// The heat each flame gives the air, per second (degrees × world units²).
const FLAME_HEAT: f32 = 0.01;

/// The wind the scene starts with, world units a second (the panel changes it).
pub const WIND: Vec2 = Vec2::new(0.25, 0.0);

/// The heat of the smoke scene: spreads a little, cools back to 10° with a time constant of
/// about 1.5 s, and rides the air.
pub fn smoke_heat_field() -> FieldSpec {
    FieldSpec::new(HEAT)
        .with_conductivity(0.004)
        .with_relaxation(0.7)
        .with_ambient(10.0)
        .with_edges(FieldEdges::Ambient)
}

/// The air: a breeze, lifted by the heat (about 0.5 units a second above a 100°-warmer fire).
pub fn smoke_air() -> AirSpec {
    AirSpec::still().with_wind(WIND).lifted_by(HEAT, 0.006, 1.2)
}

/// Grey smoke from the fire's bed: it moves with the air (its drag pulls toward the air's
/// velocity where it is), grows and fades as it ages.
pub fn smoke(at: Vec2) -> Preset {
    let mut p = Preset::new("smoke", 4000);
    p.template = ParticleTemplate {
        velocity_x: UniformF32::symmetric(0.03),
        velocity_y: UniformF32::new(0.02, 0.06),
        size: UniformF32::new(0.02, 0.04),
        lifetime: UniformF32::new(4.0, 7.0),
        color: ColorDist::Fixed(Color::srgba(0.45, 0.45, 0.48, 0.6)),
    };
    p.drag = Some(Drag {
        young: Vec2::splat(2.0),
        old: Vec2::splat(2.0),
    });
    p.opacity_over_life = OpacityOverLife::new([(0.0, 0.0), (0.1, 1.0), (1.0, 0.0)]).ok();
    p.size_over_life = SizeOverLife::new([(0.0, 0.6), (1.0, 3.0)]).ok();
    p.system.draw_order = 1;
    let shape = EmitterShape::Point {
        spread: Vec2::new(0.06, 0.03),
    };
    p.emitter = Some((Emitter::new(shape, 120.0), at));
    p.carried_by_wind = true;
    p
}

impl EffectSpec {
    /// Smoke rising off a fire with its heat and bent by the wind.
    pub fn smoke_in_wind(params: SceneParams) -> EffectSpec {
        let bounds = world(&params);
        let at = Vec2::new(-0.8, bounds.min.y + 0.2);
        let flame = FLAME_HEAT / params.scale.max(1e-6);
        let fire = presets::thesis::fire().at(at).with_deposit(HEAT, flame);
        let smoke = smoke(at + Vec2::new(0.0, 0.1));
        EffectSpec {
            name: "smoke_in_wind".into(),
            bounds,
            systems: vec![
                Self::scale(fire, params.scale),
                Self::scale(smoke, params.scale),
            ],
            fields: vec![smoke_heat_field()],
            air: Some(smoke_air()),
            ..thesis_spec()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_smoke_scene_is_valid() {
        let scene = EffectSpec::smoke_in_wind(SceneParams::default());
        scene.validate().unwrap();
        assert_eq!(
            scene.air.as_ref().unwrap().lift_field.as_deref(),
            Some(HEAT)
        );
    }
}
