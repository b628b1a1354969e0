//! [`DetectionMethod`]: how contacts between particles are found, switchable at run time.

use bevy::prelude::*;

/// The interaction detection method, a resource the game (or the panel) may change at any tick.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Reflect)]
pub enum DetectionMethod {
    /// All pairs of particles of the two systems: O(N·M), the reference every exact method must
    /// agree with.
    Naive,
    /// Exact, on the uniform [`ParticleGrid`](super::ParticleGrid).
    #[default]
    Grid,
    /// The thesis's cell-count method: each particle reacts with a probability computed from the
    /// per-system counts around its cell. O(N), pairs are not known.
    Probabilistic,
}

impl DetectionMethod {
    /// Every method.
    pub const ALL: [DetectionMethod; 3] = [
        DetectionMethod::Naive,
        DetectionMethod::Grid,
        DetectionMethod::Probabilistic,
    ];

    /// The method's name, as the runner and the panel show it.
    pub fn name(self) -> &'static str {
        match self {
            DetectionMethod::Naive => "naive",
            DetectionMethod::Grid => "grid",
            DetectionMethod::Probabilistic => "probabilistic",
        }
    }

    /// Whether the method finds contacting pairs (as opposed to probabilities).
    pub fn is_exact(self) -> bool {
        !matches!(self, DetectionMethod::Probabilistic)
    }

    /// The method called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}
