//! [`IpsPlugin`]: the builder and the composition of the crate's sub-plugins. Nothing imports it.

use bevy::app::FixedUpdate;
use bevy::ecs::schedule::{InternedScheduleLabel, ScheduleLabel};
use bevy::prelude::*;

#[cfg(any(test, feature = "testing"))]
pub(crate) mod headless;

use crate::config::{DetectionMethod, IpsConfig};
use crate::detect::DetectPlugin;
use crate::fields::FieldsPlugin;
use crate::rules::RulesPlugin;
use crate::schedule::{IpsSchedule, SchedulePlugin};
use crate::sim::SimPlugin;
use crate::stats::StatsPlugin;

/// Interdependent particle systems.
///
/// Adds [`IpsSchedule`](crate::schedule::IpsSchedule), run once per step of the chosen
/// schedule (default [`FixedUpdate`]) from its [`IpsRun`](crate::schedule::IpsRun) set, on one
/// thread (the heavy passes split themselves over the compute task pool); in it the
/// [`IpsSystems`](crate::schedule::IpsSystems) sets chained
/// `Emit → Integrate → BuildGrid → Interact → Apply` (then
/// [`TickSystems`](crate::schedule::TickSystems)), and these systems:
///
/// | set | system | what it does |
/// |---|---|---|
/// | `Emit` | `update_registry` | refreshes [`ParticleSystemRegistry`](crate::sim::ParticleSystemRegistry) |
/// | `Emit` | `emit_particles` | every [`Emitter`](crate::sim::Emitter) emits into its pool |
/// | `Integrate` | `integrate_particles` | motion, ageing, deaths by age / bounds / invalid |
/// | `BuildGrid` | `build_grid` | rebuilds [`ParticleGrid`](crate::detect::ParticleGrid) (skipped under `Independent`; its counts wait for a reader except under `Grid` and `Probabilistic`) |
/// | `BuildGrid` | `prepare_rules` | resolves [`ReactionRules`](crate::rules::ReactionRules) against the registry, asks for the contact pairs they need |
/// | `Interact` | `detect_contacts` | fills [`ContactSet`](crate::detect::ContactSet) with the current exact [`DetectionMethod`] |
/// | `Interact` ([`RuleSystems`](crate::schedule::RuleSystems)) | `run_builtin_rules` | the built-in rules write the [`ReactionBuffer`](crate::rules::ReactionBuffer); your own rule systems go here too |
/// | `Apply` ([`ApplySystems::Reactions`](crate::schedule::ApplySystems)) | `apply_reactions` | applies the [`ReactionBuffer`](crate::rules::ReactionBuffer), counts [`ReactionCounts`](crate::rules::ReactionCounts) |
/// | `Apply` ([`ApplySystems::Record`](crate::schedule::ApplySystems)) | `update_stats` | copies the pools', detection's and the rules' counters into [`IpsStats`](crate::stats::IpsStats) |
/// | `TickSystems` | `advance_tick` | advances [`IpsTick`](crate::schedule::IpsTick) |
/// | (after `TickSystems`) | `finish_tick` | records the time per set and publishes the diagnostics |
/// | (before each set) | `stamp` | the per-set clock |
///
/// With the `render` feature it adds [`IpsRenderPlugin`](crate::render::IpsRenderPlugin), whose
/// systems run in the render world (`ExtractSchedule`: `extract_particles`; `Render`:
/// `prepare_particle_buffer`, `prepare_particle_bind_groups`, `queue_particles`) and only when the
/// app has a renderer. It adds Bevy's `TransformPlugin` if the app has none (emitters under a
/// parent read its `GlobalTransform`).
///
/// # The game's clock
/// The plugin leaves `Time<Fixed>` alone: the simulation ticks at the game's fixed rate (Bevy's
/// default is 64 Hz; the examples set 60 Hz, the thesis's), and every probability is per second,
/// so the chemistry does not depend on it. [`with_timestep`](Self::with_timestep) asks the
/// plugin to set the rate. At most
/// [`IpsConfig::max_ticks_per_frame`](crate::IpsConfig::max_ticks_per_frame) ticks run in one
/// frame; the steps past that are skipped by the simulation (not by the rest of the game's
/// `FixedUpdate`) and counted in [`TickBudget`](crate::schedule::TickBudget).
///
/// # Panics
/// When built with an invalid [`IpsConfig`]: the message names the field and the value.
#[derive(Debug, Clone)]
pub struct IpsPlugin {
    schedule: InternedScheduleLabel,
    /// The configuration inserted as the [`IpsConfig`] resource.
    pub config: IpsConfig,
    stats: bool,
}

impl Default for IpsPlugin {
    fn default() -> Self {
        Self::new(FixedUpdate)
    }
}

impl IpsPlugin {
    /// The plugin, its tick run once per step of `schedule`, with the default configuration.
    pub fn new(schedule: impl ScheduleLabel) -> Self {
        Self {
            schedule: schedule.intern(),
            config: IpsConfig::default(),
            stats: true,
        }
    }

    /// Uses `config` as a whole.
    pub fn with_config(mut self, config: IpsConfig) -> Self {
        self.config = config;
        self
    }

    /// Sets the seed.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.config.seed = seed;
        self
    }

    /// Sets the world bounds.
    pub fn with_bounds(mut self, bounds: Rect) -> Self {
        self.config.bounds = bounds;
        self
    }

    /// Sets the grid cell size in world units.
    pub fn with_cell_size(mut self, cell_size: f32) -> Self {
        self.config.cell_size = cell_size;
        self
    }

    /// Sets `Time<Fixed>` to this timestep in seconds when the plugin is added (`None`, the
    /// default: leave the game's rate alone).
    pub fn with_timestep(mut self, timestep: Option<f64>) -> Self {
        self.config.timestep = timestep;
        self
    }

    /// Sets the detection method at start-up.
    pub fn with_method(mut self, method: DetectionMethod) -> Self {
        self.config.method = method;
        self
    }

    /// At most `ticks` simulation ticks in one frame (at least 1; default
    /// [`DEFAULT_MAX_TICKS_PER_FRAME`](crate::config::DEFAULT_MAX_TICKS_PER_FRAME)).
    pub fn with_max_ticks_per_frame(mut self, ticks: u32) -> Self {
        self.config.max_ticks_per_frame = ticks;
        self
    }

    /// Whether to keep [`IpsStats`](crate::stats::IpsStats), the per-set clock and the
    /// diagnostics (default on). The simulation never reads them: without them it gives the same
    /// state, a little cheaper.
    pub fn with_stats(mut self, stats: bool) -> Self {
        self.stats = stats;
        self
    }

    /// The game's schedule that runs the simulation's ([`IpsSchedule`]) once a step.
    pub fn schedule(&self) -> InternedScheduleLabel {
        self.schedule
    }
}

impl Plugin for IpsPlugin {
    fn build(&self, app: &mut App) {
        if let Err(e) = self.config.validate() {
            panic!("{e}");
        }
        if !app.is_plugin_added::<bevy::transform::TransformPlugin>() {
            app.add_plugins(bevy::transform::TransformPlugin);
        }
        if let Some(ts) = self.config.timestep {
            app.insert_resource(Time::<Fixed>::from_seconds(ts));
        }
        // Every system of the crate runs in its own schedule, which `self.schedule` runs.
        let schedule = IpsSchedule.intern();
        app.insert_resource(self.config.clone())
            .insert_resource(self.config.method)
            .register_type::<IpsConfig>()
            .add_plugins((
                SchedulePlugin {
                    runner: self.schedule,
                },
                FieldsPlugin { schedule },
                SimPlugin { schedule },
                DetectPlugin { schedule },
                RulesPlugin { schedule },
            ));
        if self.stats {
            app.add_plugins(StatsPlugin { schedule });
        }
        #[cfg(feature = "render")]
        {
            use crate::render::ParticleRenderSettings;
            if !app.world().contains_resource::<ParticleRenderSettings>() {
                // Ticks in another schedule are frames: nothing to interpolate between.
                let interpolate = self.schedule == FixedUpdate.intern();
                app.insert_resource(ParticleRenderSettings {
                    interpolate,
                    ..default()
                });
            }
            app.add_plugins(crate::render::IpsRenderPlugin);
        }
    }

    #[cfg_attr(not(feature = "effects"), allow(unused_variables))]
    fn finish(&self, app: &mut App) {
        // Effect assets need the asset server, which the game's plugins may add after this one.
        #[cfg(feature = "effects")]
        if app.world().contains_resource::<bevy::asset::AssetServer>() {
            crate::effects::IpsEffectsPlugin.build(app);
        } else {
            app.add_systems(PreUpdate, crate::effects::warn_without_assets);
        }
    }
}
