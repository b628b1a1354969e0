//! Helpers shared by the test binaries.
#![allow(dead_code)]

#[cfg(feature = "effects")]
pub use assets::*;
use core::time::Duration;

use bevy::prelude::*;
use bevy_ips::DEFAULT_TIMESTEP;
use bevy_ips::Execution;
use bevy_ips::effects::EffectSpec;
use bevy_ips::prelude::*;
use bevy_ips::scenes::SceneParams;
use bevy_ips::sim::state_hash;
use bevy_ips::testing::{headless_app, run_ticks};

// The crate's names the tests use beside its prelude (a game's first day); each test binary
// uses a part of them.
#[allow(unused_imports)]
pub use bevy_ips::IpsTick;
#[allow(unused_imports)]
pub use bevy_ips::config::BoundsFollow;
#[cfg(feature = "effects")]
#[allow(unused_imports)]
pub use bevy_ips::effects::IpsEffectAsset;
#[allow(unused_imports)]
pub use bevy_ips::fields::{AirSpec, FieldSource, FieldSpec, Fields};
#[allow(unused_imports)]
pub use bevy_ips::rules::IpsReactionEvent;
#[allow(unused_imports)]
pub use bevy_ips::rules::colliders::{ColliderOutcome, ColliderRules};
#[allow(unused_imports)]
pub use bevy_ips::sim::*;

/// A headless app at 60 Hz (one tick per update) with `config`.
pub fn app_with(config: IpsConfig) -> App {
    headless_app(config, Duration::from_secs_f64(DEFAULT_TIMESTEP))
}

/// A headless app with the default config and `seed`.
pub fn app(seed: u64) -> App {
    app_with(IpsConfig {
        seed,
        ..IpsConfig::thesis()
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
    run_scene_hash(
        bevy_ips::scenes::scene(name, params).unwrap(),
        method,
        seed,
        ticks,
    )
}

/// Runs `scene` for `ticks` and returns its state hash.
#[allow(dead_code)]
pub fn run_scene_hash(scene: EffectSpec, method: DetectionMethod, seed: u64, ticks: u64) -> u64 {
    run_scene_hash_with(scene, method, seed, ticks, Execution::default())
}

/// [`run_scene_hash`] with the hot loops run as `exec` says.
pub fn run_scene_hash_with(
    scene: EffectSpec,
    method: DetectionMethod,
    seed: u64,
    ticks: u64,
    exec: Execution,
) -> u64 {
    let mut app = app_with(scene.config(IpsConfig {
        seed,
        method,
        ..IpsConfig::thesis()
    }));
    app.insert_resource(exec);
    scene.spawn_in(app.world_mut());
    tick(&mut app, ticks);
    state_hash(app.world_mut())
}

/// The paths an exact run must give the same state on beside the grid on every thread, each
/// with its name for a failure: naive, adaptive, the grid on one thread, the grid with the
/// baseline (no SIMD) loops.
pub fn other_paths() -> [(DetectionMethod, Execution, &'static str); 4] {
    let serial = Execution {
        serial: true,
        ..default()
    };
    let baseline = Execution {
        baseline_simd: true,
        ..default()
    };
    [
        (DetectionMethod::Naive, Execution::default(), "naive"),
        (DetectionMethod::Adaptive, Execution::default(), "adaptive"),
        (DetectionMethod::Grid, serial, "one thread"),
        (DetectionMethod::Grid, baseline, "no SIMD"),
    ]
}

/// The pool of the system called `name`.
pub fn pool<'a>(app: &'a App, name: &str) -> &'a ParticlePool {
    let reg = app.world().resource::<ParticleSystemRegistry>();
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

/// Apps with an asset server, for effect files.
#[cfg(feature = "effects")]
mod assets {
    use core::time::Duration;
    use std::path::{Path, PathBuf};

    use bevy::asset::AssetPlugin;
    use bevy::asset::io::AssetSourceBuilder;
    use bevy::prelude::*;
    use bevy::time::TimeUpdateStrategy;
    use bevy_ips::DEFAULT_TIMESTEP;
    use bevy_ips::effects::{EffectState, IpsEffectAsset};
    use bevy_ips::prelude::*;

    /// A windowless app with an asset server reading the crate's `assets/` (and, if given, the
    /// folder `extra` as the asset source `"tmp"`), whose clock stands still until [`go`].
    pub fn asset_app(config: IpsConfig, extra: Option<&Path>) -> App {
        asset_app_watching(config, extra, false)
    }

    /// [`asset_app`], with Bevy's file watcher on when `watch` is (the crate's `file_watcher`
    /// feature, which the tests have through the dev-dependency).
    pub fn asset_app_watching(config: IpsConfig, extra: Option<&Path>, watch: bool) -> App {
        let mut app = App::new();
        if let Some(dir) = extra {
            app.register_asset_source(
                "tmp",
                AssetSourceBuilder::platform_default(&dir.to_string_lossy(), None),
            );
        }
        app.add_plugins((
            bevy::app::TaskPoolPlugin::default(),
            bevy::time::TimePlugin,
            AssetPlugin {
                file_path: concat!(env!("CARGO_MANIFEST_DIR"), "/assets").into(),
                watch_for_changes_override: Some(watch),
                ..default()
            },
        ))
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::ZERO))
        .insert_resource(Time::<Fixed>::from_seconds(DEFAULT_TIMESTEP))
        .add_plugins(IpsPlugin::default().with_config(config));
        app.finish();
        app.cleanup();
        app
    }

    /// Lets the clock run: one tick per update from now on.
    pub fn go(app: &mut App) {
        app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
            DEFAULT_TIMESTEP,
        )));
    }

    /// Updates (with the clock stopped) until `effect` runs its asset.
    pub fn wait_applied(app: &mut App, effect: Entity) {
        for _ in 0..2000 {
            app.update();
            if app
                .world()
                .get::<EffectState>(effect)
                .is_some_and(|s| s.applied().is_some())
            {
                return;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        panic!("the effect never loaded");
    }

    /// Spawns `scene` as an effect (setting the world) from an asset added in code, and waits
    /// until it runs; returns the effect and its handle.
    pub fn spawn_added(
        app: &mut App,
        scene: bevy_ips::effects::EffectSpec,
    ) -> (Entity, Handle<IpsEffectAsset>) {
        let handle = app
            .world_mut()
            .resource_mut::<Assets<IpsEffectAsset>>()
            .add(IpsEffectAsset(scene));
        let effect = app
            .world_mut()
            .spawn(IpsEffect::new(handle.clone()).with_world())
            .id();
        wait_applied(app, effect);
        (effect, handle)
    }

    /// A temporary folder of its own for one test.
    pub fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("bevy_ips_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }
}
