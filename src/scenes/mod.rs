//! The shipped scenes (feature `thesis`): the thesis's, and the demo's, the shelter's and the
//! smoke's, read from their effect files under `assets/effects/` — the one source of each — and
//! sized for the tests and the benchmark by [`SceneParams`].
//!
//! [`SceneParams`] changes a scene as the benchmark needs it: `n` particles a system for the
//! soups and the random emissions (their pools, and the emissions' rate of `n / 10` a second),
//! `scale` times the pools and the rates of every system, and `world_scale` times the world's
//! half-extents, with the emitters that span the world (the soups' and emissions' rectangles,
//! the top edge the rain and snow fall from) and the places kept at their height above the
//! ground. At the defaults a scene is its file exactly.

use bevy::prelude::*;

use crate::effects::{EffectSpec, parse_effect};
use crate::sim::{EmitterShape, Preset};

/// Inputs of a scene: its size for a test or the benchmark.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneParams {
    /// Particles per system (soups and random emissions).
    pub n: usize,
    /// Multiplies pool capacities and emission rates.
    pub scale: f32,
    /// Multiplies both half-extents of the world.
    pub world_scale: f32,
}

impl Default for SceneParams {
    /// The scene as its file has it: 1000 particles a system, scale 1, the file's world.
    fn default() -> Self {
        Self {
            n: 1000,
            scale: 1.0,
            world_scale: 1.0,
        }
    }
}

/// Every scene and its file, in the order the runner lists them.
const SCENES: &[(&str, &str)] = &[
    (
        "dam_break",
        include_str!("../../assets/effects/dam_break.ips.ron"),
    ),
    (
        "sandpile",
        include_str!("../../assets/effects/sandpile.ips.ron"),
    ),
    (
        "lava_and_water",
        include_str!("../../assets/effects/lava_and_water.ips.ron"),
    ),
    (
        "fireworks",
        include_str!("../../assets/effects/fireworks.ips.ron"),
    ),
    ("fire", include_str!("../../assets/effects/fire.ips.ron")),
    ("rain", include_str!("../../assets/effects/rain.ips.ron")),
    ("snow", include_str!("../../assets/effects/snow.ips.ron")),
    ("soup2", include_str!("../../assets/effects/soup2.ips.ron")),
    ("soup3", include_str!("../../assets/effects/soup3.ips.ron")),
    (
        "random_emissions",
        include_str!("../../assets/effects/random_emissions.ips.ron"),
    ),
    (
        "random_emissions3",
        include_str!("../../assets/effects/random_emissions3.ips.ron"),
    ),
    (
        "fire_and_rain",
        include_str!("../../assets/effects/fire_and_rain.ips.ron"),
    ),
    (
        "fire_and_snow",
        include_str!("../../assets/effects/fire_and_snow.ips.ron"),
    ),
    (
        "fire_and_snow_heat",
        include_str!("../../assets/effects/fire_and_snow_heat.ips.ron"),
    ),
    (
        "smoke_in_wind",
        include_str!("../../assets/effects/smoke_in_wind.ips.ron"),
    ),
    (
        "shelter",
        include_str!("../../assets/effects/shelter.ips.ron"),
    ),
    ("demo", include_str!("../../assets/effects/demo.ips.ron")),
];

/// The names [`scene`] knows, in the runner's order.
pub fn scene_names() -> impl Iterator<Item = &'static str> {
    SCENES.iter().map(|(name, _)| *name)
}

/// The scene called `name` at `params`, or an error listing the known names (or the file's
/// error, which a test of the shipped files would have caught).
pub fn scene(name: &str, params: SceneParams) -> Result<EffectSpec, String> {
    let Some((_, text)) = SCENES.iter().find(|(n, _)| *n == name) else {
        let known: Vec<&str> = scene_names().collect();
        return Err(format!(
            "unknown scene '{name}' (known: {})",
            known.join(", ")
        ));
    };
    let mut spec = parse_effect(&format!("{name}.ips.ron"), text).map_err(|e| e.to_string())?;
    params.apply(name, &mut spec);
    Ok(spec)
}

impl SceneParams {
    /// Sizes `spec`, the scene `name`, as these parameters say.
    fn apply(&self, name: &str, spec: &mut EffectSpec) {
        let per_system = name.starts_with("soup") || name.starts_with("random_emissions");
        for p in &mut spec.systems {
            if per_system {
                let n = scaled(self.n, self.scale);
                p.capacity = n;
                if name.starts_with("random_emissions") {
                    set_rate(p, n as f32 / 10.0);
                }
            } else {
                p.capacity = scaled(p.capacity, self.scale);
                if let Some((e, _)) = &p.emitter {
                    let rate = e.rate * self.scale;
                    set_rate(p, rate);
                }
            }
        }
        if self.world_scale != 1.0 {
            self.grow_world(spec);
        }
    }

    /// The world's half-extents times `world_scale`, with the emitters that span it, and every
    /// other emitter kept at its height above the ground.
    fn grow_world(&self, spec: &mut EffectSpec) {
        let (old, k) = (spec.bounds, self.world_scale);
        spec.bounds = Rect {
            min: old.min * k,
            max: old.max * k,
        };
        let lift = spec.bounds.min.y - old.min.y;
        for p in &mut spec.systems {
            let Some((e, at)) = &mut p.emitter else {
                continue;
            };
            match &mut e.shape {
                EmitterShape::Rect { half_extents } if *half_extents == old.half_size() => {
                    *half_extents *= k;
                    *at *= k;
                }
                EmitterShape::Line { start, end } if start.y == old.max.y => {
                    *start *= k;
                    *end *= k;
                }
                _ => at.y += lift,
            }
        }
    }
}

/// `n` times `scale`, rounded, at least 1.
fn scaled(n: usize, scale: f32) -> usize {
    ((n as f64 * scale as f64).round() as usize).max(1)
}

fn set_rate(p: &mut Preset, rate: f32) {
    if let Some((e, _)) = &mut p.emitter {
        e.rate = rate;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_scene_reads_and_is_valid() {
        for name in scene_names() {
            let spec = scene(name, SceneParams::default()).unwrap();
            spec.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        assert!(
            scene("nope", SceneParams::default())
                .unwrap_err()
                .contains("soup2")
        );
    }

    #[test]
    fn params_size_the_pools_rates_and_world() {
        let big = SceneParams {
            n: 500,
            scale: 2.0,
            world_scale: 2.0,
        };
        let soup = scene("soup2", big).unwrap();
        assert!(soup.systems.iter().all(|p| p.capacity == 1000));
        let (e, _) = soup.systems[0].emitter.clone().unwrap();
        assert_eq!(
            e.shape,
            EmitterShape::Rect {
                half_extents: soup.bounds.half_size()
            }
        );
        let base = scene("random_emissions", SceneParams::default()).unwrap();
        let emissions = scene(
            "random_emissions",
            SceneParams {
                n: 4000,
                ..default()
            },
        )
        .unwrap();
        let rate = |s: &EffectSpec| s.systems[0].emitter.as_ref().unwrap().0.rate;
        assert_eq!((rate(&base), rate(&emissions)), (100.0, 400.0));
        let fire = scene("fire", big).unwrap();
        let fire0 = scene("fire", SceneParams::default()).unwrap();
        let (f, f0) = (&fire.systems[0], &fire0.systems[0]);
        assert_eq!(f.capacity, 2 * f0.capacity);
        let above_ground =
            |s: &EffectSpec, p: &Preset| p.emitter.as_ref().unwrap().1.y - s.bounds.min.y;
        assert!((above_ground(&fire, f) - above_ground(&fire0, f0)).abs() < 1e-6);
    }
}
