//! The thesis scenes as library constructors, shared by the examples, the tests and the benchmark.
//!
//! Each scene is built from [`SceneParams`]: `n` particles per system (soup, random emissions),
//! a scale factor `scale` that multiplies pool capacities and emission rates, and `world_scale`
//! that multiplies both half-extents of the world.

mod app;

pub use app::{headless_app, run_ticks};

use bevy::prelude::*;

use crate::plugin::{IpsConfig, THESIS_BOUNDS};
use crate::sim::{Preset, presets};

/// Inputs of a scene constructor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneParams {
    /// Particles per system (soup and random emissions).
    pub n: usize,
    /// Multiplies pool capacities and emission rates.
    pub scale: f32,
    /// Multiplies both half-extents of the world.
    pub world_scale: f32,
}

impl Default for SceneParams {
    fn default() -> Self {
        Self {
            n: 1000,
            scale: 1.0,
            world_scale: 1.0,
        }
    }
}

/// A scene: the world it needs and the particle systems it spawns.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The scene's name, as the runner takes it.
    pub name: &'static str,
    /// The world bounds the scene is laid out in (put them in [`IpsConfig::bounds`]).
    pub bounds: Rect,
    /// The systems, with their emitters.
    pub systems: Vec<Preset>,
}

/// The names [`Scene::by_name`] knows.
pub const SCENE_NAMES: &[&str] = &["fire", "rain", "snow", "soup2", "soup3"];

/// Soup colours: red, yellow, magenta (the thesis's).
pub const SOUP_COLORS: [(&str, Vec3); 3] = [
    ("red", Vec3::new(1.0, 0.0, 0.0)),
    ("yellow", Vec3::new(1.0, 1.0, 0.0)),
    ("magenta", Vec3::new(1.0, 0.0, 1.0)),
];

fn scaled(n: usize, scale: f32) -> usize {
    ((n as f64 * scale as f64).round() as usize).max(1)
}

fn world(params: &SceneParams) -> Rect {
    Rect {
        min: THESIS_BOUNDS.min * params.world_scale,
        max: THESIS_BOUNDS.max * params.world_scale,
    }
}

impl Scene {
    /// The scene called `name`, or an error listing the known names.
    pub fn by_name(name: &str, params: SceneParams) -> Result<Scene, String> {
        match name {
            "fire" => Ok(Self::fire(params)),
            "rain" => Ok(Self::rain(params)),
            "snow" => Ok(Self::snow(params)),
            "soup2" => Ok(Self::soup(2, params)),
            "soup3" => Ok(Self::soup(3, params)),
            _ => Err(format!(
                "unknown scene '{name}' (known: {})",
                SCENE_NAMES.join(", ")
            )),
        }
    }

    /// Scales a preset's capacity and rate by `scale`.
    fn scale(p: Preset, scale: f32) -> Preset {
        let cap = scaled(p.capacity, scale);
        let rate = p.emitter.as_ref().map(|(e, _)| e.rate * scale);
        let p = p.with_capacity(cap);
        match rate {
            Some(r) => p.with_rate(r),
            None => p,
        }
    }

    /// One fire at thesis parameters (pool 5000 at 400/s), near the bottom centre.
    pub fn fire(params: SceneParams) -> Scene {
        let bounds = world(&params);
        let fire = presets::fire().at(Vec2::new(0.0, bounds.min.y + 0.2));
        Scene {
            name: "fire",
            bounds,
            systems: vec![Self::scale(fire, params.scale)],
        }
    }

    /// Rain at thesis parameters (pool 2000 at 200/s) along the top edge.
    pub fn rain(params: SceneParams) -> Scene {
        let bounds = world(&params);
        Scene {
            name: "rain",
            bounds,
            systems: vec![Self::scale(presets::rain(bounds), params.scale)],
        }
    }

    /// Snow at thesis parameters (pool 3000 at 50/s) along the top edge.
    pub fn snow(params: SceneParams) -> Scene {
        let bounds = world(&params);
        Scene {
            name: "snow",
            bounds,
            systems: vec![Self::scale(presets::snow(bounds), params.scale)],
        }
    }

    /// The thesis soup with `systems` (2 or 3) systems of `n` particles each.
    pub fn soup(systems: usize, params: SceneParams) -> Scene {
        let bounds = world(&params);
        let n = scaled(params.n, params.scale);
        Scene {
            name: if systems == 2 { "soup2" } else { "soup3" },
            bounds,
            systems: SOUP_COLORS
                .iter()
                .take(systems)
                .map(|(name, c)| presets::soup(name, bounds, n, *c))
                .collect(),
        }
    }

    /// `base` with this scene's bounds.
    pub fn config(&self, base: IpsConfig) -> IpsConfig {
        IpsConfig {
            bounds: self.bounds,
            ..base
        }
    }

    /// Spawns every system of the scene.
    pub fn spawn(self, commands: &mut Commands) -> Vec<Entity> {
        self.systems
            .into_iter()
            .map(|p| p.spawn(commands))
            .collect()
    }

    /// Spawns every system of the scene into `world`.
    pub fn spawn_in(self, world: &mut World) -> Vec<Entity> {
        self.systems
            .into_iter()
            .map(|p| p.spawn_in(world))
            .collect()
    }
}
