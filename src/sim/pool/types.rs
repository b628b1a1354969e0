//! The plain data around a pool: [`Particle`], why particles die, what a full pool does, the
//! counters and the outcome of a spawn.

use bevy::prelude::*;

/// Why a particle died. Every death is counted by cause in [`PoolCounters`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
pub enum DeathCause {
    /// Its remaining life reached zero.
    Age,
    /// It left the world bounds of a system whose edge behaviour is [`EdgeBehavior::Die`](crate::sim::EdgeBehavior::Die).
    Bounds,
    /// A reaction rule killed it (or turned it into another system).
    Reaction,
    /// The pool was full and the [`OverflowPolicy::ReplaceOldest`] policy overwrote it.
    Replaced,
    /// Its state became non-finite (NaN or infinite position or velocity); it is removed before it
    /// can reach the grid.
    Invalid,
}

impl DeathCause {
    /// Every cause, in the order of [`PoolCounters::died`].
    pub const ALL: [DeathCause; 5] = [
        DeathCause::Age,
        DeathCause::Bounds,
        DeathCause::Reaction,
        DeathCause::Replaced,
        DeathCause::Invalid,
    ];

    /// A short lower-case name, used in JSON output and diagnostics.
    pub fn name(self) -> &'static str {
        match self {
            DeathCause::Age => "age",
            DeathCause::Bounds => "bounds",
            DeathCause::Reaction => "reaction",
            DeathCause::Replaced => "replaced",
            DeathCause::Invalid => "invalid",
        }
    }

    pub(super) fn index(self) -> usize {
        self as usize
    }
}

/// What a full pool does with a new particle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub enum OverflowPolicy {
    /// Drop the new particle; counted in [`PoolCounters::dropped`]. The default: live particles are
    /// never overwritten behind the game's back (the seed program's ring buffer did that).
    #[default]
    DropNew,
    /// Replace the oldest live particle (largest age); the victim is counted as a death by
    /// [`DeathCause::Replaced`]. Finding the oldest scans the pool, O(alive) per replaced spawn.
    ReplaceOldest,
}

impl OverflowPolicy {
    /// Every policy, for pickers.
    pub const ALL: [OverflowPolicy; 2] = [OverflowPolicy::DropNew, OverflowPolicy::ReplaceOldest];

    /// A short lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            OverflowPolicy::DropNew => "drop new",
            OverflowPolicy::ReplaceOldest => "replace oldest",
        }
    }
}

/// Running totals of one pool. `spawned == alive + died.sum()` holds at all times.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Reflect)]
pub struct PoolCounters {
    /// Particles that entered the pool (including those that replaced another).
    pub spawned: u64,
    /// Deaths by cause, indexed as [`DeathCause::ALL`].
    pub died: [u64; 5],
    /// Spawns refused because the pool was full under [`OverflowPolicy::DropNew`].
    pub dropped: u64,
    /// Spawns refused because the particle was invalid (non-finite position or velocity,
    /// non-positive lifetime).
    pub rejected: u64,
}

impl PoolCounters {
    /// Deaths of one cause.
    pub fn died_of(&self, cause: DeathCause) -> u64 {
        self.died[cause.index()]
    }

    /// All deaths.
    pub fn died_total(&self) -> u64 {
        self.died.iter().sum()
    }
}

/// One particle's state, used to spawn into a pool and to read one back.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Particle {
    /// Centre, in world units.
    pub position: Vec2,
    /// World units per second.
    pub velocity: Vec2,
    /// Side of the particle's square (its contact circle has radius `size / 2`).
    pub size: f32,
    /// Seconds of life left.
    pub life: f32,
    /// Total lifetime in seconds; `life / lifetime` is the opacity and the colour-over-life factor.
    pub lifetime: f32,
    /// Base colour, sRGB with alpha, 8 bits a channel.
    pub color: [u8; 4],
}

/// The outcome of [`ParticlePool::spawn`](super::ParticlePool::spawn).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpawnResult {
    /// Written at this index.
    Spawned(usize),
    /// The pool was full; the oldest particle at this index was replaced.
    Replaced(usize),
    /// The pool was full; the new particle was dropped.
    Dropped,
    /// The particle was invalid and was not spawned.
    Rejected,
}
