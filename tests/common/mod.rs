//! Helpers shared by the test binaries.
#![allow(dead_code)]

use core::time::Duration;

use bevy::prelude::*;
use bevy_ips::DEFAULT_TIMESTEP;
use bevy_ips::prelude::*;
use bevy_ips::scenes::{Scene, SceneParams};
use bevy_ips::sim::state_hash;
use bevy_ips::{headless_app, run_ticks};

/// A headless app at 60 Hz (one tick per update) with `config`.
pub fn app_with(config: IpsConfig) -> App {
    headless_app(config, Duration::from_secs_f64(DEFAULT_TIMESTEP))
}

/// A headless app with the default config and `seed`.
pub fn app(seed: u64) -> App {
    app_with(IpsConfig {
        seed,
        ..Default::default()
    })
}

/// Runs `ticks` more ticks.
pub fn tick(app: &mut App, ticks: u64) {
    let now = app.world().resource::<IpsTick>().0;
    run_ticks(app, now + ticks, |_| {});
}

/// Runs a named scene for `ticks` and returns its state hash.
pub fn scene_hash(
    name: &str,
    params: SceneParams,
    method: DetectionMethod,
    seed: u64,
    ticks: u64,
) -> u64 {
    run_scene_hash(Scene::by_name(name, params).unwrap(), method, seed, ticks)
}

/// Runs `scene` for `ticks` and returns its state hash.
#[allow(dead_code)]
pub fn run_scene_hash(scene: Scene, method: DetectionMethod, seed: u64, ticks: u64) -> u64 {
    let mut app = app_with(scene.config(IpsConfig {
        seed,
        method,
        ..Default::default()
    }));
    scene.spawn_in(app.world_mut());
    tick(&mut app, ticks);
    state_hash(app.world_mut())
}

/// The pool of the system called `name`.
pub fn pool<'a>(app: &'a App, name: &str) -> &'a ParticlePool {
    let reg = app.world().resource::<SystemRegistry>();
    let e = reg.entity(reg.index_of(name).unwrap());
    app.world().get::<ParticlePool>(e).unwrap()
}

/// A still particle.
pub fn still(position: Vec2, size: f32) -> Particle {
    Particle {
        position,
        velocity: Vec2::ZERO,
        size,
        life: 1000.0,
        lifetime: 1000.0,
        color: [255; 4],
    }
}
