//! [`DetectionMethod`]: how contacts between particles are found, switchable at run time.

use bevy::prelude::*;

/// The interaction detection method, a resource the game (or the panel) may change at any tick.
///
/// Worst cases, for `N` and `M` particles in a pair of systems and `C` contacts between them:
/// naive O(N·M) always; grid and adaptive O(N + M + C), which is O(N·M) when every particle sits
/// on one spot (then `C = N·M`); probabilistic O(N·T) for `T` kernel taps
/// ([`MAX_KERNEL_TAPS`](crate::rules::MAX_KERNEL_TAPS) at most). Memory stays bounded whatever
/// the layout: marking rules keep one bit a particle, and listed contacts stop at
/// [`IpsConfig::max_listed_contacts`](crate::IpsConfig::max_listed_contacts) a tick (the rest
/// are counted, not listed).
#[derive(Resource, Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[reflect(Resource)]
pub enum DetectionMethod {
    /// All pairs of particles of the two systems: O(N·M), the reference every exact method must
    /// agree with.
    Naive,
    /// Exact, on the uniform [`ParticleGrid`](crate::detect::ParticleGrid) with the configured cell size.
    #[default]
    Grid,
    /// Exact, on grids whose rows and cells are sized by the largest contact distance of each pair
    /// of systems (not by the configured cell), with sorted copies of the particles: stays fast when
    /// a system is concentrated in a few cells of the configured grid, and leaves the pools in
    /// their order.
    Adaptive,
    /// The thesis's cell-count method: each particle reacts with a probability computed from the
    /// per-system counts around its cell. O(N); pairs are not known.
    Probabilistic,
    /// No interaction at all: no grid, no contacts, no rules (the thesis's "independent"
    /// baseline).
    Independent,
}

/// Whether a method finds pairs or probabilities.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub enum MethodKind {
    /// Finds every contacting pair.
    Exact,
    /// Uses per-cell counts; pairs are not known.
    Probabilistic,
}

impl DetectionMethod {
    /// Every method that detects interactions (not [`Independent`](Self::Independent)).
    pub const DETECTING: [DetectionMethod; 4] = [
        DetectionMethod::Naive,
        DetectionMethod::Grid,
        DetectionMethod::Adaptive,
        DetectionMethod::Probabilistic,
    ];

    /// Every method.
    pub const ALL: [DetectionMethod; 5] = [
        DetectionMethod::Naive,
        DetectionMethod::Grid,
        DetectionMethod::Adaptive,
        DetectionMethod::Probabilistic,
        DetectionMethod::Independent,
    ];

    /// The method's name, as the runner and the panel show it.
    pub fn name(self) -> &'static str {
        match self {
            DetectionMethod::Naive => "naive",
            DetectionMethod::Grid => "grid",
            DetectionMethod::Adaptive => "adaptive",
            DetectionMethod::Probabilistic => "probabilistic",
            DetectionMethod::Independent => "independent",
        }
    }

    /// Exact or probabilistic (`None` for [`Independent`](Self::Independent)).
    pub fn kind(self) -> Option<MethodKind> {
        match self {
            DetectionMethod::Probabilistic => Some(MethodKind::Probabilistic),
            DetectionMethod::Independent => None,
            _ => Some(MethodKind::Exact),
        }
    }

    /// Whether the method finds contacting pairs.
    pub fn is_exact(self) -> bool {
        self.kind() == Some(MethodKind::Exact)
    }

    /// The method called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}
