//! Reactions: rules as data, the reaction buffer, and applying it.

use bevy::ecs::schedule::InternedScheduleLabel;
use bevy::prelude::*;

/// Registers the reaction rules and their application.
pub struct RulesPlugin {
    /// The schedule the simulation runs in.
    pub schedule: InternedScheduleLabel,
}

impl Plugin for RulesPlugin {
    fn build(&self, _app: &mut App) {}
}
