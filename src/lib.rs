//! # bevy_ips — interdependent particle systems for Bevy
//!
//! Several particle systems — fire, rain, snow, steam, anything a game defines — that affect one
//! another: they collide, destroy each other, turn into each other. A Rust implementation of the
//! 2022 thesis *Interdependent particle systems* (FER Zagreb), with its faults fixed.
//!
//! - A particle system is one entity with a [`ParticleSystem`](sim::ParticleSystem) and a pooled,
//!   structure-of-arrays [`ParticlePool`](sim::ParticlePool); particles are not entities.
//! - [`Emitter`](sim::Emitter)s are entities with a `Transform`, tied to the system they feed by
//!   the [`EmitsInto`](sim::EmitsInto) relationship.
//! - One tick runs the [`IpsSystems`] sets `Emit → Integrate → BuildGrid → Interact → Apply` in
//!   the schedule of your choice (default `FixedUpdate`), seeded and deterministic.
//! - [`IpsStats`](stats::IpsStats) accounts for every particle (spawned = alive + died, by cause).
//! - Interactions are found by a [`DetectionMethod`](config::DetectionMethod) switchable at run
//!   time (`naive`, `grid`, `adaptive` exact; `probabilistic`), and applied by
//!   [`ReactionRule`](rules::ReactionRule)s (data) or by your own systems writing the
//!   [`ReactionBuffer`](rules::ReactionBuffer).
//! - The hot loops are vectorised, with AVX2 and AVX-512 versions picked at run time on x86-64
//!   (the baseline loops everywhere else, or when [`Execution`] asks); the state is bit-identical
//!   either way. `cargo run --release --example bench` measures every method.
//! - Bad input — from code, files, live edits or a command line — is refused with the field and
//!   the value, never a panic inside a tick; a refused effect reload changes nothing.
//!
//! ## Features
//! | feature | default | what it adds |
//! |---|---|---|
//! | `render` | yes | [`render::IpsRenderPlugin`]: every particle of every system in one instanced draw call per view (added by `IpsPlugin`; inert without a renderer) |
//! | `egui` | no | [`ui::IpsEguiPlugin`]: the tuning panel (used by the examples) |
//! | `effects` | yes | effect files: serde on the crate's types, `*.ips.ron` ([`effects::parse_effect`]), the [`effects::IpsEffect`] asset and its loader, the panel's Save and Revert |
//! | `file_watcher` | no | hot reload of effect files (Bevy's `file_watcher`; the examples have it) |
//! | `thesis` | no | the shipped scenes by name, read from their effect files and sized for tests (`scenes`), for the examples, tests and bench |
//! | `testing` | no | hooks for tests, benchmarks and runners (`testing`): headless apps, the shader's CPU mirror; not a game's API |
//!
//! ## Example
//! ```
//! use core::time::Duration;
//!
//! use bevy::prelude::*;
//! use bevy::time::TimeUpdateStrategy;
//! use bevy_ips::prelude::*;
//!
//! let mut app = App::new();
//! app.add_plugins((MinimalPlugins, IpsPlugin::default().with_seed(7)))
//!     // The game's fixed rate (the plugin leaves it alone) and one tick per update, whatever
//!     // the wall clock does.
//!     .insert_resource(Time::<Fixed>::from_hz(60.0))
//!     .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(1.0 / 60.0)))
//!     .add_systems(Startup, |mut commands: Commands| {
//!         presets::fire().spawn(&mut commands);
//!     });
//! for _ in 0..60 {
//!     app.update();
//! }
//! let stats = app.world().resource::<IpsStats>();
//! assert!(stats.tick >= 58, "about one tick per update");
//! assert!(stats.system("fire").unwrap().alive > 0);
//! assert!(stats.is_balanced(), "spawned = alive + died");
//! ```

#![doc = include_str!("../docs/guide.md")]
#![warn(missing_docs)]
#![deny(unsafe_code)]

/// The README's code blocks, compiled as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

pub mod config;
pub mod detect;
pub mod effects;
mod error;
pub mod fields;
mod math;
mod plugin;
#[cfg(feature = "render")]
pub mod render;
pub mod rules;
#[cfg(feature = "thesis")]
pub mod scenes;
pub mod schedule;
pub mod sim;
pub mod stats;
#[cfg(feature = "testing")]
pub mod testing;
#[cfg(feature = "egui")]
pub mod ui;

pub use config::{DEFAULT_TIMESTEP, IpsConfig};
pub use error::IpsError;
pub use math::Execution;
pub use plugin::IpsPlugin;
pub use schedule::{IpsRun, IpsSchedule, IpsSystems, IpsTick};

/// What a game needs on its first day, made to be glob-imported beside `bevy::prelude::*` (no
/// name here is one of Bevy's): the plugin and its settings, the presets and the parts of a
/// particle system, reaction rules, effect files and colliders. The rest is in the modules.
pub mod prelude {
    pub use crate::config::DetectionMethod;
    #[cfg(feature = "effects")]
    pub use crate::effects::IpsEffect;
    pub use crate::rules::colliders::{ColliderRule, IpsCollider};
    pub use crate::rules::forces::{ForceRule, ForceRules};
    pub use crate::rules::{IpsReaction, Outcome, ReactionRule, ReactionRules};
    pub use crate::sim::{
        ColorOverLife, EmitsInto, Emitter, EmitterShape, IpsCommandsExt, ParticlePool,
        ParticleSystem, ParticleTemplate, Preset, UniformF32, presets,
    };
    pub use crate::stats::IpsStats;
    pub use crate::{IpsConfig, IpsError, IpsPlugin, IpsSchedule, IpsSystems};
}
