//! The content: the thesis scenes, the demo's and the shelter's chemistry, as constructors of
//! [`EffectSpec`]s (the effect format, in [`effects`](crate::effects)), shared by the examples,
//! the tests and the benchmark, and listed in [`SCENES`].
//!
//! Each scene is built from [`SceneParams`]: `n` particles per system (soup, random emissions),
//! a scale factor `scale` that multiplies pool capacities and emission rates, and `world_scale`
//! that multiplies both half-extents of the world.

mod chemistry;
mod demo;
pub mod heat;
pub mod shelter;
pub mod smoke;

use chemistry::annihilate_all;
pub use chemistry::{fire_and_snow_chemistry, fire_and_snow_rules};

use bevy::prelude::*;

use crate::config::{MethodKind, THESIS_BOUNDS, THESIS_CELL_SIZE};
use crate::effects::EffectSpec;
use crate::rules::{Kernel, Outcome, ReactionRule};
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

/// A scene constructor.
pub type SceneFn = fn(SceneParams) -> EffectSpec;

/// Every named scene and its constructor: the one list that [`EffectSpec::by_name`] and
/// [`scene_names`] (and so the runner) read.
pub const SCENES: &[(&str, SceneFn)] = &[
    ("fire", EffectSpec::fire),
    ("rain", EffectSpec::rain),
    ("snow", EffectSpec::snow),
    ("soup2", |p| EffectSpec::soup(2, p)),
    ("soup3", |p| EffectSpec::soup(3, p)),
    ("random_emissions", |p| EffectSpec::random_emissions(2, p)),
    ("random_emissions3", |p| EffectSpec::random_emissions(3, p)),
    ("fire_and_rain", EffectSpec::fire_and_rain),
    ("fire_and_snow", EffectSpec::fire_and_snow),
    ("fire_and_snow_heat", EffectSpec::fire_and_snow_heat),
    ("smoke_in_wind", EffectSpec::smoke_in_wind),
    ("shelter", EffectSpec::shelter),
    ("demo", EffectSpec::demo),
];

/// The names [`EffectSpec::by_name`] knows, in [`SCENES`] order.
pub fn scene_names() -> impl Iterator<Item = &'static str> {
    SCENES.iter().map(|(name, _)| *name)
}

/// Random-emission colours: red, yellow, cyan.
pub const RANDOM_COLORS: [(&str, Color); 3] = [
    ("red", Color::srgb(1.0, 0.0, 0.0)),
    ("yellow", Color::srgb(1.0, 1.0, 0.0)),
    ("cyan", Color::srgb(0.0, 1.0, 1.0)),
];

/// Soup colours: red, yellow, magenta (the thesis's).
pub const SOUP_COLORS: [(&str, Color); 3] = [
    ("red", Color::srgb(1.0, 0.0, 0.0)),
    ("yellow", Color::srgb(1.0, 1.0, 0.0)),
    ("magenta", Color::srgb(1.0, 0.0, 1.0)),
];

fn scaled(n: usize, scale: f32) -> usize {
    ((n as f64 * scale as f64).round() as usize).max(1)
}

/// An empty spec on the thesis's grid cell: every thesis scene carries its own world (bounds and
/// cell), so it runs as the thesis has it under any [`IpsConfig`](crate::IpsConfig).
fn thesis_spec() -> EffectSpec {
    EffectSpec {
        cell_size: Some(THESIS_CELL_SIZE),
        ..default()
    }
}

fn world(params: &SceneParams) -> Rect {
    Rect {
        min: THESIS_BOUNDS.min * params.world_scale,
        max: THESIS_BOUNDS.max * params.world_scale,
    }
}

impl EffectSpec {
    /// The scene called `name`, or an error listing the known names.
    pub fn by_name(name: &str, params: SceneParams) -> Result<EffectSpec, String> {
        match SCENES.iter().find(|(n, _)| *n == name) {
            Some((_, build)) => Ok(build(params)),
            None => {
                let known: Vec<&str> = scene_names().collect();
                Err(format!(
                    "unknown scene '{name}' (known: {})",
                    known.join(", ")
                ))
            }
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
    pub fn fire(params: SceneParams) -> EffectSpec {
        let bounds = world(&params);
        let fire = presets::thesis::fire().at(Vec2::new(0.0, bounds.min.y + 0.2));
        EffectSpec {
            name: "fire".into(),
            bounds,
            systems: vec![Self::scale(fire, params.scale)],
            rules: Vec::new(),
            ..thesis_spec()
        }
    }

    /// Rain at thesis parameters (pool 2000 at 200/s) along the top edge.
    pub fn rain(params: SceneParams) -> EffectSpec {
        let bounds = world(&params);
        EffectSpec {
            name: "rain".into(),
            bounds,
            systems: vec![Self::scale(presets::thesis::rain(bounds), params.scale)],
            rules: Vec::new(),
            ..thesis_spec()
        }
    }

    /// Snow at thesis parameters (pool 3000 at 50/s) along the top edge.
    pub fn snow(params: SceneParams) -> EffectSpec {
        let bounds = world(&params);
        EffectSpec {
            name: "snow".into(),
            bounds,
            systems: vec![Self::scale(presets::thesis::snow(bounds), params.scale)],
            rules: Vec::new(),
            ..thesis_spec()
        }
    }

    /// The thesis soup with `systems` (2 or 3) systems of `n` particles each.
    pub fn soup(systems: usize, params: SceneParams) -> EffectSpec {
        let bounds = world(&params);
        let n = scaled(params.n, params.scale);
        let names: Vec<&str> = SOUP_COLORS.iter().take(systems).map(|(n, _)| *n).collect();
        let mut rules = Vec::new();
        // Detect only: every pair of different systems once (exact); each system's probability
        // of meeting another (probabilistic).
        for (k, a) in names.iter().enumerate() {
            let later: Vec<&str> = names[k + 1..].to_vec();
            if !later.is_empty() {
                rules.push(
                    ReactionRule::on_contact(format!("{a} meets"), *a, &later, Outcome::Detect)
                        .only_for(MethodKind::Exact),
                );
            }
            let others: Vec<(&str, f32)> = names
                .iter()
                .filter(|o| *o != a)
                .map(|o| (*o, 1.0))
                .collect();
            rules.push(
                ReactionRule::probabilistic(
                    format!("{a} meets"),
                    *a,
                    &others,
                    Kernel::own_cell(),
                    Outcome::Detect,
                )
                .only_for(MethodKind::Probabilistic),
            );
        }
        EffectSpec {
            name: if systems == 2 { "soup2" } else { "soup3" }.into(),
            bounds,
            systems: SOUP_COLORS
                .iter()
                .take(systems)
                .map(|(name, c)| presets::thesis::soup(name, bounds, n, *c))
                .collect(),
            rules,
            ..thesis_spec()
        }
    }

    /// The thesis's random emissions (table 3.3): `systems` (2 or 3) systems, pools of `n`
    /// emitting `n / 10` per second uniformly over the world; particles of different systems that
    /// touch both die; particles that leave the world die.
    pub fn random_emissions(systems: usize, params: SceneParams) -> EffectSpec {
        let bounds = world(&params);
        let n = scaled(params.n, params.scale);
        let names: Vec<&str> = RANDOM_COLORS
            .iter()
            .take(systems)
            .map(|(n, _)| *n)
            .collect();
        EffectSpec {
            name: if systems == 2 {
                "random_emissions".into()
            } else {
                "random_emissions3".into()
            },
            bounds,
            systems: RANDOM_COLORS
                .iter()
                .take(systems)
                .map(|(name, c)| presets::thesis::random(name, bounds, n, n as f32 / 10.0, *c))
                .collect(),
            rules: annihilate_all(&names),
            ..thesis_spec()
        }
    }

    /// Fire (pool 5000 at 400/s, bottom centre) and rain (pool 2000 at 200/s over the top edge)
    /// that annihilate on contact. The fire is concentrated in a small area.
    pub fn fire_and_rain(params: SceneParams) -> EffectSpec {
        let bounds = world(&params);
        let fire = presets::thesis::fire().at(Vec2::new(0.0, bounds.min.y + 0.2));
        EffectSpec {
            name: "fire_and_rain".into(),
            bounds,
            systems: vec![
                Self::scale(fire, params.scale),
                Self::scale(presets::thesis::rain(bounds), params.scale),
            ],
            rules: annihilate_all(&["fire", "rain"]),
            ..thesis_spec()
        }
    }

    /// The thesis's fire and snow: fire 5000 at 400/s, rain 1000 (made only by reactions),
    /// steam 500, snow 3000 at 50/s; the thesis's four probabilistic rules, plus an exact-contact
    /// variant of the same chemistry for the exact methods.
    pub fn fire_and_snow(params: SceneParams) -> EffectSpec {
        let bounds = world(&params);
        let fire = presets::thesis::fire().at(Vec2::new(0.0, bounds.min.y + 0.2));
        let mut rain = presets::thesis::rain(bounds).with_capacity(1000);
        rain.emitter = None;
        let systems = vec![
            Self::scale(fire, params.scale),
            Self::scale(rain, params.scale),
            Self::scale(presets::thesis::steam(), params.scale),
            Self::scale(presets::thesis::snow(bounds), params.scale),
        ];
        EffectSpec {
            name: "fire_and_snow".into(),
            bounds,
            systems,
            rules: fire_and_snow_rules(),
            ..thesis_spec()
        }
    }
}
