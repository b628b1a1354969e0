//! The core: pools, emitters, integration, bounds, determinism, accounting, config errors.

#[path = "../common/mod.rs"]
mod common;

mod accounting;
/// Spawning from gameplay.
mod bursts;
/// The game's clock.
mod clock;
mod config;
/// What the defaults give a game.
mod defaults;
mod determinism;
mod emitter_motion;
mod emitters;
/// Bounds that follow the game.
mod follow;
mod integration;
/// The modules of `src/` stay in layers.
mod layers;
/// Particles that move with their emitter.
mod local_space;
/// The tuning panel, driven by synthetic input.
#[cfg(all(feature = "egui", feature = "effects"))]
mod panel;
mod pools;
/// Reflection for inspectors.
mod reflect;
/// The renderer's files import one way.
#[cfg(feature = "render")]
mod render_imports;
/// What a game sees of the crate.
mod surface;

use core::time::Duration;

use bevy::prelude::*;
use bevy_ips::DEFAULT_TIMESTEP;
use bevy_ips::config::THESIS_BOUNDS;
use bevy_ips::detect::ParticleGrid;
use bevy_ips::prelude::*;
use bevy_ips::scenes::SceneParams;
use bevy_ips::sim::{SpawnResult, state_hash};
use bevy_ips::testing::{headless_app, run_ticks};
use common::*;
