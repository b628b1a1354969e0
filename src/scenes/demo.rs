//! The demo's scene: a campfire to keep alive under a storm, a torch the player carries.

use bevy::prelude::*;

use super::{EffectSpec, SceneParams, fire_and_snow_chemistry, world};
use crate::sim::{EmitterShape, ParticleBlend, UniformF32, presets};

impl EffectSpec {
    /// The demo's systems and chemistry: the campfire (6000), a torch drawn as light (1500 at
    /// 600/s, short-lived), rain and snow falling from the middle of the top edge (4000 each),
    /// steam (1500), and the thesis's fire-and-snow chemistry with the torch as a second heat
    /// source that rain and snow cannot put out.
    pub fn demo(params: SceneParams) -> EffectSpec {
        let b = world(&params);
        let campfire = presets::fire()
            .at(Vec2::new(0.0, b.min.y + 0.2))
            .with_capacity(6000);
        let mut torch = presets::fire()
            .named("torch")
            .with_capacity(1500)
            .with_draw_order(5)
            .with_blend(ParticleBlend::Additive);
        torch.template.lifetime = UniformF32::new(0.4, 1.2);
        torch.template.velocity_y = UniformF32::new(0.1, 0.3);
        torch.template.size = UniformF32::new(0.015, 0.035);
        torch = torch.with_rate(600.0).at(Vec2::new(0.6, -0.2));
        if let Some((e, _)) = &mut torch.emitter {
            e.shape = EmitterShape::Point {
                spread: Vec2::splat(0.02),
            };
        }
        let mut rain = presets::rain(b).with_capacity(4000);
        let mut snow = presets::snow(b).with_capacity(4000);
        for (p, half) in [(&mut rain, 0.45), (&mut snow, 0.6)] {
            if let Some((e, pos)) = &mut p.emitter {
                e.shape = EmitterShape::Line {
                    start: Vec2::new(-half, 0.0),
                    end: Vec2::new(half, 0.0),
                };
                *pos = Vec2::new(0.0, b.max.y);
            }
        }
        let steam = presets::steam().with_capacity(1500);
        EffectSpec {
            name: "demo".into(),
            bounds: b,
            systems: vec![campfire, torch, rain, snow, steam],
            rules: fire_and_snow_chemistry(&["torch"]),
            ..default()
        }
    }
}
