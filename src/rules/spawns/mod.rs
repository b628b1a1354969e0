//! Spawn rules: a particle's death (or birth) makes particles of another system where it is —
//! fireworks that burst, embers that throw sparks, drops that splash.
//!
//! A pool whose system a rule reads keeps a log of its deaths (with their cause) or births
//! ([`ParticlePool`](crate::sim::ParticlePool)'s life log, nothing for a system no rule reads).
//! In `Emit`, after the emitters, each enabled rule in order reads the events logged since the
//! last tick (the last tick's deaths in `Integrate` and `Apply`, this tick's births by the
//! emitters; for a rule that fires while alive, every living particle) by spawn serial, and
//! spawns `count` particles of its target at each, drawn from the target's
//! template with a stream keyed by the seed, the rule's name and the tick, taking
//! `inherit_velocity` of the particle's velocity and, with `inherit_color`, its colour. What
//! these spawns do in turn (they die this tick, or are births another rule reads) is read the
//! next tick: a chain advances a step a tick and never loops within one. A full target pool
//! takes what it can and counts the rest as dropped. The particles made at one particle are
//! its strand: a target drawn as ribbons joins them, and them only.

mod run;

use bevy::prelude::*;

use crate::error::{IpsError, at_most, finite};
use crate::rules::owned::{CheckedRule, OwnedRules};
use crate::sim::{DeathCause, EmitDirection, EmitterShape};

pub(crate) use run::{SpawnScratch, log_for_spawn_rules, run_spawn_rules};

/// One firing of a spawn rule, sent in `Emit` of the tick its particles appeared in: read it
/// with a `MessageReader<IpsSpawned>` (a burst's sound, a score for each rocket that went off).
#[derive(Message, Debug, Clone, PartialEq)]
pub struct IpsSpawned {
    /// The rule's name (shared, cheap to clone).
    pub rule_name: std::sync::Arc<str>,
    /// The system whose particle fired it (its entity).
    pub from: Entity,
    /// The system the new particles joined.
    pub into: Entity,
    /// Where the particle was.
    pub position: Vec2,
    /// How many particles appeared (fewer than the rule's count when the pool was full).
    pub spawned: u32,
    /// The simulation tick ([`IpsTick`](crate::IpsTick) before it advanced).
    pub tick: u64,
}

/// When a [`SpawnRule`] fires.
#[derive(Debug, Clone, PartialEq, Eq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
pub enum SpawnOn {
    /// When a particle dies of one of `causes` (by age only, the default: a rocket that burns
    /// out; add `Reaction` for one that is shot down, `Bounds` for one that leaves the world).
    Death {
        /// The causes that count.
        causes: Vec<DeathCause>,
    },
    /// When a particle is born (a muzzle flash for each bullet).
    Birth,
    /// Every tick while a particle lives (a rocket's trail: drawn as ribbons, the particles
    /// each rocket leaves are joined into its own strip).
    Alive,
}

impl Default for SpawnOn {
    fn default() -> Self {
        SpawnOn::Death {
            causes: vec![DeathCause::Age],
        }
    }
}

/// When a particle of `from` dies (or is born), `count` particles of `emit` appear where it is.
#[derive(Debug, Clone, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields, default))]
pub struct SpawnRule {
    /// Unique name (its random stream, the statistics, the panel).
    pub name: String,
    /// The system whose particles fire it.
    pub from: String,
    /// When it fires.
    pub on: SpawnOn,
    /// The system the new particles join (drawn from its template).
    pub emit: String,
    /// How many each time (`0..=`[`MAX_SPAWN_COUNT`]).
    pub count: u32,
    /// The share of the particle's velocity the new ones add to their own.
    pub inherit_velocity: f32,
    /// The new particles take the particle's colour (else the template's).
    pub inherit_color: bool,
    /// Where around the particle the new ones appear (the default: at it).
    pub shape: EmitterShape,
    /// Which way they go, at the template's speed: `Outward` from a `Ring` makes a round
    /// burst.
    #[cfg_attr(
        feature = "effects",
        serde(skip_serializing_if = "EmitDirection::is_template")
    )]
    pub direction: EmitDirection,
    /// When false the rule does nothing (and no log is kept for it).
    pub enabled: bool,
}

/// The most particles one spawn rule makes per event.
pub const MAX_SPAWN_COUNT: u32 = 100_000;

impl Default for SpawnRule {
    fn default() -> Self {
        Self::on_death("spawn", "particles", "particles", 1)
    }
}

impl SpawnRule {
    /// A rule named `name`: when a particle of `from` dies of age, `count` of `emit` appear.
    pub fn on_death(
        name: impl Into<String>,
        from: impl Into<String>,
        emit: impl Into<String>,
        count: u32,
    ) -> Self {
        Self {
            name: name.into(),
            from: from.into(),
            on: SpawnOn::default(),
            emit: emit.into(),
            count,
            inherit_velocity: 0.0,
            inherit_color: false,
            shape: EmitterShape::Point { spread: Vec2::ZERO },
            direction: EmitDirection::Template,
            enabled: true,
        }
    }

    /// The new particles appear over `shape` around the particle and go `direction` (builder
    /// style).
    pub fn spread(mut self, shape: EmitterShape, direction: EmitDirection) -> Self {
        self.shape = shape;
        self.direction = direction;
        self
    }

    /// Fires on the listed death causes (builder style).
    pub fn on_causes(mut self, causes: impl IntoIterator<Item = DeathCause>) -> Self {
        self.on = SpawnOn::Death {
            causes: causes.into_iter().collect(),
        };
        self
    }

    /// Fires every tick for every living particle instead (builder style): a trail.
    pub fn while_alive(mut self) -> Self {
        self.on = SpawnOn::Alive;
        self
    }

    /// Fires when a particle is born instead (builder style).
    pub fn on_birth(mut self) -> Self {
        self.on = SpawnOn::Birth;
        self
    }

    /// The new particles take `share` of the particle's velocity and (with `color`) its colour
    /// (builder style).
    pub fn inheriting(mut self, share: f32, color: bool) -> Self {
        self.inherit_velocity = share;
        self.inherit_color = color;
        self
    }

    /// Checks the numbers; the error names the field.
    pub fn validate(&self) -> Result<(), IpsError> {
        at_most(
            "SpawnRule::count",
            self.count as f64,
            MAX_SPAWN_COUNT as f64,
        )?;
        finite("SpawnRule::inherit_velocity", self.inherit_velocity as f64)?;
        self.shape.validate()
    }

    /// Whether a death of `cause` (a birth: `None`) fires it.
    pub fn fires_on(&self, cause: Option<DeathCause>) -> bool {
        match (&self.on, cause) {
            (SpawnOn::Death { causes }, Some(c)) => causes.contains(&c),
            (SpawnOn::Birth | SpawnOn::Alive, None) => true,
            _ => false,
        }
    }
}

/// The spawn rules of the app, each with the effect it belongs to, if any.
pub type SpawnRules = OwnedRules<SpawnRule>;

impl CheckedRule for SpawnRule {
    fn check(&self) -> Result<(), IpsError> {
        self.validate()
    }
}

/// Registers the spawn rules and their pass (in `Emit`, after the emitters).
pub(crate) fn build(app: &mut App, schedule: bevy::ecs::schedule::InternedScheduleLabel) {
    app.init_resource::<SpawnRules>()
        .init_resource::<SpawnScratch>()
        .add_message::<IpsSpawned>()
        .add_systems(
            schedule,
            (
                log_for_spawn_rules
                    .after(crate::sim::update_registry)
                    .before(crate::sim::emit_particles),
                run_spawn_rules.after(crate::sim::despawn_spent),
            )
                .in_set(crate::schedule::IpsSystems::Emit),
        );
}
