//! The thesis scenes as library constructors, shared by the examples, the tests and the benchmark.
//!
//! Each scene is built from [`SceneParams`]: `n` particles per system (soup, random emissions),
//! a scale factor `scale` that multiplies pool capacities and emission rates, and `world_scale`
//! that multiplies both half-extents of the world.

use bevy::prelude::*;

use crate::config::{DetectionMethod, IpsConfig, MethodKind, THESIS_BOUNDS};
use crate::rules::{Kernel, LifeLoss, Outcome, ReactionRule, ReactionRules};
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
    /// The reaction rules: an exact and a probabilistic variant of the scene's chemistry, each
    /// marked with [`ReactionRule::only_for`].
    pub rules: Vec<ReactionRule>,
}

/// The names [`Scene::by_name`] knows.
pub const SCENE_NAMES: &[&str] = &[
    "fire",
    "rain",
    "snow",
    "soup2",
    "soup3",
    "random_emissions",
    "random_emissions3",
    "fire_and_rain",
    "fire_and_snow",
];

/// Random-emission colours: red, yellow, cyan.
pub const RANDOM_COLORS: [(&str, Vec3); 3] = [
    ("red", Vec3::new(1.0, 0.0, 0.0)),
    ("yellow", Vec3::new(1.0, 1.0, 0.0)),
    ("cyan", Vec3::new(0.0, 1.0, 1.0)),
];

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
            "random_emissions" => Ok(Self::random_emissions(2, params)),
            "random_emissions3" => Ok(Self::random_emissions(3, params)),
            "fire_and_rain" => Ok(Self::fire_and_rain(params)),
            "fire_and_snow" => Ok(Self::fire_and_snow(params)),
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
            rules: Vec::new(),
        }
    }

    /// Rain at thesis parameters (pool 2000 at 200/s) along the top edge.
    pub fn rain(params: SceneParams) -> Scene {
        let bounds = world(&params);
        Scene {
            name: "rain",
            bounds,
            systems: vec![Self::scale(presets::rain(bounds), params.scale)],
            rules: Vec::new(),
        }
    }

    /// Snow at thesis parameters (pool 3000 at 50/s) along the top edge.
    pub fn snow(params: SceneParams) -> Scene {
        let bounds = world(&params);
        Scene {
            name: "snow",
            bounds,
            systems: vec![Self::scale(presets::snow(bounds), params.scale)],
            rules: Vec::new(),
        }
    }

    /// The thesis soup with `systems` (2 or 3) systems of `n` particles each.
    pub fn soup(systems: usize, params: SceneParams) -> Scene {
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
        Scene {
            name: if systems == 2 { "soup2" } else { "soup3" },
            bounds,
            systems: SOUP_COLORS
                .iter()
                .take(systems)
                .map(|(name, c)| presets::soup(name, bounds, n, *c))
                .collect(),
            rules,
        }
    }

    /// The thesis's random emissions (table 3.3): `systems` (2 or 3) systems, pools of `n`
    /// emitting `n / 10` per second uniformly over the world; particles of different systems that
    /// touch both die; particles that leave the world die.
    pub fn random_emissions(systems: usize, params: SceneParams) -> Scene {
        let bounds = world(&params);
        let n = scaled(params.n, params.scale);
        let names: Vec<&str> = RANDOM_COLORS
            .iter()
            .take(systems)
            .map(|(n, _)| *n)
            .collect();
        Scene {
            name: if systems == 2 {
                "random_emissions"
            } else {
                "random_emissions3"
            },
            bounds,
            systems: RANDOM_COLORS
                .iter()
                .take(systems)
                .map(|(name, c)| presets::random(name, bounds, n, n as f32 / 10.0, *c))
                .collect(),
            rules: annihilate_all(&names),
        }
    }

    /// Fire (pool 5000 at 400/s, bottom centre) and rain (pool 2000 at 200/s over the top edge)
    /// that annihilate on contact. The fire is concentrated in a small area.
    pub fn fire_and_rain(params: SceneParams) -> Scene {
        let bounds = world(&params);
        let fire = presets::fire().at(Vec2::new(0.0, bounds.min.y + 0.2));
        Scene {
            name: "fire_and_rain",
            bounds,
            systems: vec![
                Self::scale(fire, params.scale),
                Self::scale(presets::rain(bounds), params.scale),
            ],
            rules: annihilate_all(&["fire", "rain"]),
        }
    }

    /// Fire and snow (THESIS.md §4): fire 5000 at 400/s, rain 1000 (made only by reactions),
    /// steam 500, snow 3000 at 50/s; the thesis's four probabilistic rules, plus an exact-contact
    /// variant of the same chemistry for the exact methods.
    pub fn fire_and_snow(params: SceneParams) -> Scene {
        let bounds = world(&params);
        let fire = presets::fire().at(Vec2::new(0.0, bounds.min.y + 0.2));
        let mut rain = presets::rain(bounds).with_capacity(1000);
        rain.emitter = None;
        let systems = vec![
            Self::scale(fire, params.scale),
            Self::scale(rain, params.scale),
            Self::scale(presets::steam(), params.scale),
            Self::scale(presets::snow(bounds), params.scale),
        ];
        Scene {
            name: "fire_and_snow",
            bounds,
            systems,
            rules: fire_and_snow_rules(),
        }
    }

    /// Whether `method` makes sense for this scene (a scene without rules only runs
    /// `independent`).
    pub fn supports(&self, method: DetectionMethod) -> Result<(), String> {
        if self.rules.is_empty() && method != DetectionMethod::Independent {
            return Err(format!(
                "scene '{}' has no interactions; only method 'independent' applies",
                self.name
            ));
        }
        Ok(())
    }

    /// The method a scene runs with when none is asked for: `grid`, or `independent` for a scene
    /// without interactions.
    pub fn default_method(&self) -> DetectionMethod {
        if self.rules.is_empty() {
            DetectionMethod::Independent
        } else {
            DetectionMethod::Grid
        }
    }

    /// `base` with this scene's bounds.
    pub fn config(&self, base: IpsConfig) -> IpsConfig {
        IpsConfig {
            bounds: self.bounds,
            ..base
        }
    }

    /// Spawns every system of the scene and adds its rules to [`ReactionRules`] (which the
    /// command adds if the app has none).
    pub fn spawn(self, commands: &mut Commands) -> Vec<Entity> {
        let rules = self.rules;
        commands.queue(move |world: &mut World| {
            world.get_resource_or_init::<ReactionRules>().extend(rules);
        });
        self.systems
            .into_iter()
            .map(|p| p.spawn(commands))
            .collect()
    }

    /// Spawns every system of the scene into `world` and adds its rules.
    pub fn spawn_in(self, world: &mut World) -> Vec<Entity> {
        world
            .get_resource_or_init::<ReactionRules>()
            .extend(self.rules);
        self.systems
            .into_iter()
            .map(|p| p.spawn_in(world))
            .collect()
    }
}

/// Every pair of different systems in `names` annihilates: exact (contact) and probabilistic
/// (`P = others / total` in the own cell) variants, one rule per system.
fn annihilate_all(names: &[&str]) -> Vec<ReactionRule> {
    let mut rules = Vec::new();
    for a in names {
        let others: Vec<&str> = names.iter().filter(|o| *o != a).copied().collect();
        let weighted: Vec<(&str, f32)> = others.iter().map(|o| (*o, 1.0)).collect();
        rules.push(
            ReactionRule::on_contact(format!("{a} dies"), *a, &others, Outcome::Die)
                .only_for(MethodKind::Exact),
        );
        rules.push(
            ReactionRule::probabilistic(
                format!("{a} dies"),
                *a,
                &weighted,
                Kernel::own_cell(),
                Outcome::Die,
            )
            .only_for(MethodKind::Probabilistic),
        );
    }
    rules
}

/// The chemistry of fire and snow (THESIS.md §4). Probabilistic, with own-cell counts `F, R, St,
/// Sn` and `T = F + R + St + Sn`:
/// - fire dies with `P = (R + Sn) / T`;
/// - rain, with `P = F / T`, loses `P · lifetime` of life and turns into steam at 0;
/// - steam turns into rain with `P = Sn / T`;
/// - snow turns into rain with `P = eff / effT` over the own cell and the 4 × 9 cells below
///   (fire weighted `1/r²`, steam `1/(2r²)`).
///
/// Exact: fire dies on touching rain or snow; rain touching fire loses half its lifetime and turns
/// into steam at 0; steam touching snow turns into rain; snow touching fire or steam turns into
/// rain.
pub fn fire_and_snow_rules() -> Vec<ReactionRule> {
    fire_and_snow_chemistry(&[])
}

/// [`fire_and_snow_rules`] with more heat sources: the systems in `heat` boil rain and melt snow
/// like fire does (weight 1) but are not put out themselves (the demo's torch).
pub fn fire_and_snow_chemistry(heat: &[&str]) -> Vec<ReactionRule> {
    use MethodKind::{Exact, Probabilistic};
    let hot: Vec<&str> = core::iter::once("fire")
        .chain(heat.iter().copied())
        .collect();
    let weighted = |extra: &[(&'static str, f32)]| -> Vec<(&str, f32)> {
        hot.iter()
            .map(|h| (*h, 1.0))
            .chain(extra.iter().copied())
            .collect()
    };
    let melts_snow: Vec<&str> = hot.iter().copied().chain(["steam"]).collect();
    let own = Kernel::own_cell;
    let to = |s: &str| Outcome::TurnInto(s.to_string());
    let boil = |amount| Outcome::LoseLife {
        amount,
        then: Some("steam".into()),
    };
    vec![
        ReactionRule::probabilistic(
            "fire dies",
            "fire",
            &[("rain", 1.0), ("snow", 1.0)],
            own(),
            Outcome::Die,
        )
        .only_for(Probabilistic),
        ReactionRule::probabilistic(
            "rain evaporates",
            "rain",
            &weighted(&[]),
            own(),
            boil(LifeLoss::ProbabilityTimesLifetime),
        )
        .only_for(Probabilistic),
        ReactionRule::probabilistic(
            "steam condenses",
            "steam",
            &[("snow", 1.0)],
            own(),
            to("rain"),
        )
        .only_for(Probabilistic),
        ReactionRule::probabilistic(
            "snow melts",
            "snow",
            &weighted(&[("steam", 0.5)]),
            Kernel::below(4, 4),
            to("rain"),
        )
        .only_for(Probabilistic),
        ReactionRule::on_contact("fire dies", "fire", &["rain", "snow"], Outcome::Die)
            .only_for(Exact),
        ReactionRule::on_contact(
            "rain evaporates",
            "rain",
            &hot,
            boil(LifeLoss::FractionOfLifetime(0.5)),
        )
        .only_for(Exact),
        ReactionRule::on_contact("steam condenses", "steam", &["snow"], to("rain")).only_for(Exact),
        ReactionRule::on_contact("snow melts", "snow", &melts_snow, to("rain")).only_for(Exact),
    ]
}

/// The scene an app is running, kept so that it can be reset (the examples' `R` key and the
/// panel's reset button).
#[derive(Resource, Debug, Clone)]
pub struct ActiveScene(pub Scene);

/// Despawns every particle system and emitter, clears the rules, the statistics and the tick, and
/// spawns the [`ActiveScene`] again (with the current seed): a fresh start without restarting the
/// app.
pub fn reset_active_scene(world: &mut World) {
    let Some(scene) = world.get_resource::<ActiveScene>().map(|s| s.0.clone()) else {
        return;
    };
    let doomed: Vec<Entity> = world
        .query_filtered::<Entity, Or<(With<crate::sim::ParticleSystem>, With<crate::sim::Emitter>)>>()
        .iter(world)
        .collect();
    for e in doomed {
        world.despawn(e);
    }
    world.resource_mut::<ReactionRules>().clear();
    if let Some(mut stats) = world.get_resource_mut::<crate::stats::IpsStats>() {
        *stats = default();
    }
    if let Some(mut counts) = world.get_resource_mut::<crate::rules::ReactionCounts>() {
        *counts = default();
    }
    if let Some(mut contacts) = world.get_resource_mut::<crate::detect::ContactSet>() {
        contacts.reset_count();
    }
    world.resource_mut::<crate::schedule::IpsTick>().0 = 0;
    scene.spawn_in(world);
}
