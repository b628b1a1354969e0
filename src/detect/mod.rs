//! Interaction detection: the [`ParticleGrid`] and the detection methods.

mod method;

pub use method::DetectionMethod;

use bevy::ecs::schedule::InternedScheduleLabel;
use bevy::prelude::*;

/// Registers detection: the grid resource and its rebuild in `BuildGrid`.
pub struct DetectPlugin {
    /// The schedule the simulation runs in.
    pub schedule: InternedScheduleLabel,
}

impl Plugin for DetectPlugin {
    fn build(&self, _app: &mut App) {}
}
