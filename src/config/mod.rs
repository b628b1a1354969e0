//! The simulation's settings: [`IpsConfig`] with its validation, the thesis constants, and the
//! [`DetectionMethod`] a config names. Every layer above reads it; it imports only the crate's error type and the maths.

mod follow;
mod method;

pub use follow::BoundsFollow;
pub(crate) use follow::follow_bounds;
pub use method::{DetectionMethod, MethodKind};

/// The most cells a grid may have, in all and along one side: a world and cell that need more
/// are refused ([`IpsError::TooManyCells`]).
pub use crate::math::{MAX_AXIS_CELLS, MAX_CELLS};

use bevy::prelude::*;

use crate::error::{IpsError, positive};

/// The default world: a 1280 × 720 window in pixels, centred on the origin (what Bevy's default
/// `Camera2d` shows in such a window).
pub const DEFAULT_BOUNDS: Rect = Rect {
    min: Vec2::new(-640.0, -360.0),
    max: Vec2::new(640.0, 360.0),
};

/// The default grid cell: 15 px (86 × 48 cells over [`DEFAULT_BOUNDS`]), about the size of the
/// presets' particles; the thesis's cell in pixels.
pub const DEFAULT_CELL_SIZE: f32 = 15.0;

/// The thesis world: x in `±16/9`, y in `±1` (a 1280×720 window at 360 px a unit).
pub const THESIS_BOUNDS: Rect = Rect {
    min: Vec2::new(-16.0 / 9.0, -1.0),
    max: Vec2::new(16.0 / 9.0, 1.0),
};

/// The thesis grid cell: 15 px = 1/24 unit (86 × 48 cells over the thesis world).
pub const THESIS_CELL_SIZE: f32 = 1.0 / 24.0;

/// The fixed timestep the examples and the headless app run at: 60 Hz, the thesis's.
pub const DEFAULT_TIMESTEP: f64 = 1.0 / 60.0;

/// The default [`IpsConfig::max_listed_contacts`]: 16M contacts (128 MiB of lists).
pub const DEFAULT_MAX_LISTED_CONTACTS: usize = 1 << 24;

/// The shortest fixed timestep the config takes, in seconds (a million ticks a second).
pub const MIN_TIMESTEP: f64 = 1e-6;

/// The longest fixed timestep the config takes, in seconds.
pub const MAX_TIMESTEP: f64 = 1e6;

/// The default bound on simulation ticks in one frame ([`IpsConfig::max_ticks_per_frame`]).
pub const DEFAULT_MAX_TICKS_PER_FRAME: u32 = 4;

/// The simulation's settings, validated when the plugin is built and kept as a resource (the
/// panel edits it at run time; the grid reads the cell size and bounds every tick).
#[derive(Resource, Debug, Clone, PartialEq, Reflect)]
#[reflect(Resource)]
pub struct IpsConfig {
    /// The seed every random stream is derived from.
    pub seed: u64,
    /// The world rectangle: particles of `Die` systems that leave it die; the grid covers it.
    pub bounds: Rect,
    /// Side of a grid cell in world units.
    pub cell_size: f32,
    /// A fixed timestep in seconds for the plugin to set on `Time<Fixed>`, or `None` (the
    /// default) to leave the game's rate alone: the simulation then ticks at whatever rate the
    /// game's `FixedUpdate` runs, and probabilities are per second whatever it is.
    pub timestep: Option<f64>,
    /// At most this many simulation ticks in one frame (at least 1). When a frame owes more
    /// (a slow frame, a hitch), the rest are skipped and counted
    /// ([`TickBudget`](crate::schedule::TickBudget), [`IpsStats`](crate::stats::IpsStats)), so a
    /// tick that runs long never makes the game fall further and further behind. The rest of
    /// the game's `FixedUpdate` is not affected.
    pub max_ticks_per_frame: u32,
    /// The interaction detection method at start-up (the [`DetectionMethod`] resource holds the
    /// live choice).
    pub method: DetectionMethod,
    /// At most this many contacts are listed in a tick, over all pairs of systems (the exact
    /// methods' lists for consuming rules, `within` and the game's requests; 8 bytes each), so
    /// that a pathological layout (every particle of a system on one spot: n²/2 contacts) costs
    /// time but never an allocation without bound. The budget is spent pair of systems by pair
    /// in request order, all or nothing: a pair with more contacts than the budget has left
    /// lists none that tick, and they are counted
    /// ([`ContactSet::overflow`](crate::detect::ContactSet::overflow)) and not seen by its
    /// rules. So the contacts kept are the same under naive, grid and adaptive, serial or
    /// parallel. Rules that only mark which particles touch keep a bit a particle and are not
    /// limited by it.
    pub max_listed_contacts: usize,
}

impl Default for IpsConfig {
    fn default() -> Self {
        Self {
            seed: 0,
            bounds: DEFAULT_BOUNDS,
            cell_size: DEFAULT_CELL_SIZE,
            timestep: None,
            max_ticks_per_frame: DEFAULT_MAX_TICKS_PER_FRAME,
            method: DetectionMethod::default(),
            max_listed_contacts: DEFAULT_MAX_LISTED_CONTACTS,
        }
    }
}

impl IpsConfig {
    /// The thesis's setup: its world (x in ±16/9, y in ±1, [`THESIS_BOUNDS`]) and cell (1/24,
    /// [`THESIS_CELL_SIZE`]), for the thesis's own presets
    /// ([`presets::thesis`](crate::sim::presets::thesis)) and scenes; everything else as
    /// [`default`](Self::default).
    pub fn thesis() -> Self {
        Self {
            bounds: THESIS_BOUNDS,
            cell_size: THESIS_CELL_SIZE,
            ..Self::default()
        }
    }

    /// The config in units `k` times smaller: bounds and cell size times `k` (the seed, rates
    /// and method as they are).
    pub fn scaled(self, k: f32) -> Self {
        Self {
            bounds: Rect {
                min: self.bounds.min * k,
                max: self.bounds.max * k,
            },
            cell_size: self.cell_size * k,
            ..self
        }
    }

    /// Checks every field; the error names the field and the value.
    pub fn validate(&self) -> Result<(), IpsError> {
        positive("IpsConfig::cell_size", self.cell_size as f64)?;
        if let Some(ts) = self.timestep {
            positive("IpsConfig::timestep", ts)?;
            // Bevy's fixed clock holds a `Duration`: a timestep it rounds to zero, or one too
            // long for it, would panic there.
            crate::error::at_most("IpsConfig::timestep", ts, MAX_TIMESTEP)?;
            if ts < MIN_TIMESTEP {
                return Err(IpsError::Unsupported {
                    field: "IpsConfig::timestep",
                    reason: "is shorter than a microsecond (MIN_TIMESTEP)",
                });
            }
        }
        positive(
            "IpsConfig::max_ticks_per_frame",
            self.max_ticks_per_frame as f64,
        )?;
        positive(
            "IpsConfig::max_listed_contacts",
            self.max_listed_contacts as f64,
        )?;
        let b = self.bounds;
        if !(b.min.is_finite() && b.max.is_finite() && b.min.x < b.max.x && b.min.y < b.max.y) {
            return Err(IpsError::EmptyBounds);
        }
        if crate::math::CellGeometry::try_new(b, self.cell_size).is_none() {
            return Err(IpsError::TooManyCells {
                cell_size: self.cell_size,
                bounds: b.size(),
            });
        }
        Ok(())
    }
}

/// The last configuration that passed [`IpsConfig::validate`].
#[derive(Resource, Debug, Clone)]
pub(crate) struct LastGoodConfig(pub IpsConfig);

/// First in every tick: a changed [`IpsConfig`] (the panel or the game writes it at run time) is
/// validated; a bad one is refused with a logged error naming the field and the value, and the
/// last good configuration is put back whole, so nothing runs on half an edit.
pub(crate) fn guard_config(mut config: ResMut<IpsConfig>, mut last: ResMut<LastGoodConfig>) {
    if !config.is_changed() || *config == last.0 {
        return;
    }
    match config.validate() {
        Ok(()) => last.0 = config.clone(),
        Err(e) => {
            error!("{e} (the edit of IpsConfig is refused; the last valid one stays)");
            *config.bypass_change_detection() = last.0.clone();
        }
    }
}
