//! [`IpsPlugin`], its [`IpsConfig`] and the [`IpsSystems`] sets that order one simulation tick.

use bevy::app::FixedUpdate;
use bevy::ecs::schedule::{InternedScheduleLabel, ScheduleLabel};
use bevy::prelude::*;

use crate::detect::{DetectPlugin, DetectionMethod};
use crate::error::{IpsError, positive};
use crate::rules::RulesPlugin;
use crate::sim::SimPlugin;
use crate::stats::StatsPlugin;

/// The thesis world: x in `±16/9`, y in `±1` (a 1280×720 window at 360 px a unit).
pub const THESIS_BOUNDS: Rect = Rect {
    min: Vec2::new(-16.0 / 9.0, -1.0),
    max: Vec2::new(16.0 / 9.0, 1.0),
};

/// The thesis grid cell: 15 px = 1/24 unit (86 × 48 cells over the thesis world).
pub const THESIS_CELL_SIZE: f32 = 1.0 / 24.0;

/// The default fixed timestep: 60 Hz.
pub const DEFAULT_TIMESTEP: f64 = 1.0 / 60.0;

/// The simulation's settings, validated when the plugin is built and kept as a resource (the
/// panel edits it at run time; the grid reads the cell size and bounds every tick).
#[derive(Resource, Debug, Clone, PartialEq, Reflect)]
pub struct IpsConfig {
    /// The seed every random stream is derived from.
    pub seed: u64,
    /// The world rectangle: particles of `Die` systems that leave it die; the grid covers it.
    pub bounds: Rect,
    /// Side of a grid cell in world units.
    pub cell_size: f32,
    /// The fixed timestep in seconds that the plugin sets on `Time<Fixed>`, or `None` to leave
    /// Bevy's (or the game's) setting alone.
    pub timestep: Option<f64>,
    /// The interaction detection method at start-up (the [`DetectionMethod`] resource holds the
    /// live choice).
    pub method: DetectionMethod,
}

impl Default for IpsConfig {
    fn default() -> Self {
        Self {
            seed: 0,
            bounds: THESIS_BOUNDS,
            cell_size: THESIS_CELL_SIZE,
            timestep: Some(DEFAULT_TIMESTEP),
            method: DetectionMethod::default(),
        }
    }
}

impl IpsConfig {
    /// Checks every field; the error names the field and the value.
    pub fn validate(&self) -> Result<(), IpsError> {
        positive("IpsConfig::cell_size", self.cell_size as f64)?;
        if let Some(ts) = self.timestep {
            positive("IpsConfig::timestep", ts)?;
        }
        let b = self.bounds;
        if !(b.min.is_finite() && b.max.is_finite() && b.min.x < b.max.x && b.min.y < b.max.y) {
            return Err(IpsError::EmptyBounds);
        }
        if crate::sim::CellGeometry::try_new(b, self.cell_size).is_none() {
            return Err(IpsError::TooManyCells {
                cell_size: self.cell_size,
                bounds: b.size(),
            });
        }
        Ok(())
    }
}

/// The stages of one simulation tick, chained in this order in the plugin's schedule.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum IpsSystems {
    /// Emitters add particles to their pools (and the system registry is refreshed).
    Emit,
    /// Ageing, forces, drag, motion; deaths by age, bounds and invalid state.
    Integrate,
    /// The [`ParticleGrid`](crate::detect::ParticleGrid) is rebuilt from every pool.
    BuildGrid,
    /// Built-in and user rules read the grid and pools and write the
    /// [`ReactionBuffer`](crate::rules::ReactionBuffer). Nothing is killed or spawned here, so
    /// every rule sees the same state.
    Interact,
    /// Kills and spawns from the buffer are applied; counters and statistics are updated.
    Apply,
}

impl IpsSystems {
    /// Every set, in order.
    pub const ALL: [IpsSystems; 5] = [
        IpsSystems::Emit,
        IpsSystems::Integrate,
        IpsSystems::BuildGrid,
        IpsSystems::Interact,
        IpsSystems::Apply,
    ];

    /// A short lower-case name, used in JSON output and diagnostics.
    pub fn name(self) -> &'static str {
        match self {
            IpsSystems::Emit => "emit",
            IpsSystems::Integrate => "integrate",
            IpsSystems::BuildGrid => "build_grid",
            IpsSystems::Interact => "interact",
            IpsSystems::Apply => "apply",
        }
    }
}

/// Simulation ticks completed so far (the counter that per-tick random draws are keyed on).
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq, Reflect)]
pub struct IpsTick(pub u64);

/// The schedule the simulation runs in, kept so that other plugins of this crate (the renderer,
/// the panel) can find it.
#[derive(Resource, Debug, Clone, Copy)]
pub struct IpsSchedule(pub InternedScheduleLabel);

/// Interdependent particle systems.
///
/// Adds, in the chosen schedule (default [`FixedUpdate`]), the [`IpsSystems`] sets chained
/// `Emit → Integrate → BuildGrid → Interact → Apply`, and these systems:
///
/// | set | system | what it does |
/// |---|---|---|
/// | (before `Emit`) | `stamp` | starts the per-set clock |
/// | `Emit` | `update_registry` | refreshes [`SystemRegistry`](crate::sim::SystemRegistry) |
/// | `Emit` | `emit_particles` | every [`Emitter`](crate::sim::Emitter) emits into its pool |
/// | `Integrate` | `integrate_particles` | motion, ageing, deaths by age / bounds / invalid |
/// | `BuildGrid` | `build_grid` | rebuilds [`ParticleGrid`](crate::detect::ParticleGrid) (skipped under `Independent`) |
/// | `BuildGrid` | `prepare_rules` | resolves [`ReactionRules`](crate::rules::ReactionRules) against the registry, asks for the contact pairs they need |
/// | `Interact` | `detect_contacts` | fills [`ContactSet`](crate::detect::ContactSet) with the current exact [`DetectionMethod`] |
/// | `Interact` ([`RuleSystems`](crate::rules::RuleSystems)) | `run_builtin_rules` | the built-in rules write the [`ReactionBuffer`](crate::rules::ReactionBuffer); your own rule systems go here too |
/// | `Apply` | `apply_reactions` | applies the [`ReactionBuffer`](crate::rules::ReactionBuffer) |
/// | `Apply` | `update_stats` | refreshes [`IpsStats`](crate::stats::IpsStats) and the diagnostics |
/// | (after `Apply`) | `stamp` | records the time per set and advances [`IpsTick`] |
///
/// With the `render` feature it adds [`IpsRenderPlugin`](crate::render::IpsRenderPlugin), whose
/// systems run in the render world (`ExtractSchedule`: `extract_particles`; `Render`:
/// `prepare_particle_buffer`, `prepare_particle_bind_groups`, `queue_particles`) and only when the
/// app has a renderer. It also sets `Time<Fixed>` to the config's timestep, and adds Bevy's
/// `TransformPlugin` if the app has none (emitters under a parent read its `GlobalTransform`).
///
/// # Panics
/// When built with an invalid [`IpsConfig`]: the message names the field and the value.
#[derive(Debug, Clone)]
pub struct IpsPlugin {
    schedule: InternedScheduleLabel,
    /// The configuration inserted as the [`IpsConfig`] resource.
    pub config: IpsConfig,
}

impl Default for IpsPlugin {
    fn default() -> Self {
        Self::new(FixedUpdate)
    }
}

impl IpsPlugin {
    /// The plugin, running in `schedule` with the default configuration.
    pub fn new(schedule: impl ScheduleLabel) -> Self {
        Self {
            schedule: schedule.intern(),
            config: IpsConfig::default(),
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

    /// Sets the fixed timestep in seconds (`None`: leave `Time<Fixed>` alone).
    pub fn with_timestep(mut self, timestep: Option<f64>) -> Self {
        self.config.timestep = timestep;
        self
    }

    /// Sets the detection method at start-up.
    pub fn with_method(mut self, method: DetectionMethod) -> Self {
        self.config.method = method;
        self
    }

    /// The schedule the simulation runs in.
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
        let schedule = self.schedule;
        app.insert_resource(self.config.clone())
            .insert_resource(self.config.method)
            .insert_resource(IpsSchedule(schedule))
            .init_resource::<IpsTick>()
            .register_type::<IpsConfig>()
            .configure_sets(
                schedule,
                (
                    IpsSystems::Emit,
                    IpsSystems::Integrate,
                    IpsSystems::BuildGrid,
                    IpsSystems::Interact,
                    IpsSystems::Apply,
                )
                    .chain(),
            )
            .add_plugins((
                SimPlugin { schedule },
                DetectPlugin { schedule },
                RulesPlugin { schedule },
                StatsPlugin { schedule },
            ));
        #[cfg(feature = "render")]
        app.add_plugins(crate::render::IpsRenderPlugin);
    }
}
