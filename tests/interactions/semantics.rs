//! What results may depend on: only the seed. Exact methods give one state, the thread count and
//! the SIMD paths change nothing, consuming reactions are one-to-one, probabilities are per
//! second, and a system that loses its pool or entity mid-tick breaks nothing.

use super::*;
use bevy_ips::Execution;
use bevy_ips::config::MethodKind;
use bevy_ips::sim::{ColorDist, ParticleTemplate, UniformF32, state_hash};

const EXACT: [DetectionMethod; 3] = [
    DetectionMethod::Naive,
    DetectionMethod::Grid,
    DetectionMethod::Adaptive,
];

#[test]
fn every_exact_method_gives_the_same_state_on_every_scene() {
    for name in scene_names() {
        let params = SceneParams {
            n: 400,
            ..default()
        };
        let scene = bevy_ips::scenes::scene(name, params).unwrap();
        if scene.supports(DetectionMethod::Grid).is_err() {
            continue;
        }
        let hashes: Vec<u64> = EXACT
            .iter()
            .map(|&m| scene_hash(name, params, m, 5, 150))
            .collect();
        assert!(
            hashes.iter().all(|h| *h == hashes[0]),
            "{name}: naive, grid, adaptive gave {hashes:x?}"
        );
    }
}

/// Two prefilled soups of `n` that annihilate one-to-one (exact) or by cell counts
/// (probabilistic), run for `ticks`; the state hash.
fn annihilating_soup(n: usize, method: DetectionMethod, ticks: u64, exec: Execution) -> u64 {
    let scene = bevy_ips::scenes::scene(
        "soup2",
        SceneParams {
            n,
            world_scale: 2.0,
            ..default()
        },
    )
    .unwrap();
    let mut app = app_with(scene.config(IpsConfig {
        seed: 9,
        method,
        ..IpsConfig::thesis()
    }));
    app.insert_resource(exec);
    scene.spawn_in(app.world_mut());
    let mut rules = app.world_mut().resource_mut::<ReactionRules>();
    rules.add(ReactionRule::annihilate("red", "yellow").only_for(MethodKind::Exact));
    rules.extend(
        ReactionRule::annihilate_probabilistic("red", "yellow")
            .map(|r| r.only_for(MethodKind::Probabilistic)),
    );
    tick(&mut app, ticks);
    state_hash(app.world_mut())
}

#[test]
fn the_thread_count_and_the_simd_paths_change_nothing() {
    // 2 × 40,000 particles: above the size where contacts, draws, integration and the grid
    // build split over the compute pool.
    for method in [
        DetectionMethod::Grid,
        DetectionMethod::Adaptive,
        DetectionMethod::Probabilistic,
    ] {
        let parallel = annihilating_soup(40_000, method, 12, Execution::default());
        let serial = Execution {
            serial: true,
            ..default()
        };
        let serial = annihilating_soup(40_000, method, 12, serial);
        let baseline = Execution {
            baseline_simd: true,
            ..default()
        };
        let baseline = annihilating_soup(40_000, method, 12, baseline);
        assert_eq!(parallel, serial, "{method:?}: one thread differs");
        assert_eq!(parallel, baseline, "{method:?}: the baseline loops differ");
    }
    assert_eq!(
        annihilating_soup(40_000, DetectionMethod::Grid, 12, Execution::default()),
        annihilating_soup(40_000, DetectionMethod::Adaptive, 12, Execution::default()),
        "grid and adaptive differ on the parallel paths"
    );
}

#[test]
fn consuming_reactions_are_one_to_one_every_tick() {
    for method in [DetectionMethod::Grid, DetectionMethod::Adaptive] {
        let scene = bevy_ips::scenes::scene("fire_and_rain", SceneParams::default()).unwrap();
        let mut app = app_with(scene.config(IpsConfig {
            seed: 3,
            method,
            ..IpsConfig::thesis()
        }));
        scene.spawn_in(app.world_mut());
        tick(&mut app, 1);
        let deaths = |app: &App| {
            let s = app.world().resource::<IpsStats>();
            let d = |n| s.system(n).unwrap().died(DeathCause::Reaction);
            (d("fire"), d("rain"))
        };
        let mut reacted = 0;
        for t in 0..400 {
            let before = deaths(&app);
            tick(&mut app, 1);
            let after = deaths(&app);
            let (fire, rain) = (after.0 - before.0, after.1 - before.1);
            assert_eq!(fire, rain, "{method:?}, tick {t}: {fire} fire, {rain} rain");
            reacted += fire;
        }
        assert!(reacted > 50, "{method:?}: the scene reacts ({reacted})");
    }
}

/// A still template: particles stay where they appear.
fn still_template() -> ParticleTemplate {
    ParticleTemplate {
        velocity_x: UniformF32::constant(0.0),
        velocity_y: UniformF32::constant(0.0),
        size: UniformF32::constant(0.001),
        lifetime: UniformF32::constant(1000.0),
        color: ColorDist::Fixed(Color::WHITE),
    }
}

/// `a` turns into `c` with `P = b / (a + b + c) = 1/2` per 60 Hz tick (one cell, `a + c` and `b`
/// constant), run at `hz` for `seconds`; the `a` left.
fn survivors_at(hz: f64, seconds: f64, n: usize) -> usize {
    let mut app = headless_app(
        IpsConfig {
            seed: 21,
            method: DetectionMethod::Probabilistic,
            timestep: Some(1.0 / hz),
            ..IpsConfig::thesis()
        },
        core::time::Duration::from_secs_f64(1.0 / hz),
    );
    let centre = Vec2::new(0.02, 0.02);
    for name in ["a", "b", "c"] {
        let mut preset = Preset::new(name, n);
        preset.template = still_template();
        let e = preset.spawn_in(app.world_mut());
        if name != "c" {
            let mut pool = app.world_mut().get_mut::<ParticlePool>(e).unwrap();
            for k in 0..n {
                pool.spawn(still(centre + Vec2::splat(k as f32 * 1e-7), 0.001));
            }
        }
    }
    app.world_mut()
        .resource_mut::<ReactionRules>()
        .add(ReactionRule::probabilistic(
            "a to c",
            "a",
            &[("b", 1.0)],
            Kernel::own_cell(),
            Outcome::TurnInto("c".into()),
        ));
    tick(&mut app, (hz * seconds).round() as u64);
    pool(&app, "a").len()
}

#[test]
fn probabilities_are_per_second_whatever_the_tick_rate() {
    // After 1/30 s: (1 − 1/2)² of `a` is left at any rate (1, 2, 4 or 8 ticks).
    let n = 20_000;
    let expected = n as f64 * 0.25;
    let sd = (n as f64 * 0.25 * 0.75).sqrt();
    for hz in [30.0, 60.0, 120.0, 240.0] {
        let left = survivors_at(hz, 1.0 / 30.0, n) as f64;
        assert!(
            (left - expected).abs() < 4.5 * sd,
            "{hz} Hz: {left} left, expected {expected} ± {sd:.0}"
        );
    }
}

#[test]
fn a_system_losing_its_pool_or_entity_mid_tick_breaks_nothing() {
    /// In `Interact`: the rain loses its pool at tick 40, the fire's entity is despawned at 80.
    fn vandal(
        tick: Res<IpsTick>,
        registry: Res<ParticleSystemRegistry>,
        mut commands: Commands,
        mut buffer: ResMut<ReactionBuffer>,
    ) {
        let rule = buffer.rule("vandal");
        for e in registry.entries() {
            // Reactions naming indices that may be gone by `Apply`.
            buffer.kill(registry.index_of(&e.name).unwrap(), 0, rule);
            if tick.0 == 40 && e.name == "rain" {
                commands.entity(e.entity).remove::<ParticlePool>();
            }
            if tick.0 == 80 && e.name == "fire" {
                commands.entity(e.entity).despawn();
            }
        }
    }
    for method in [
        DetectionMethod::Grid,
        DetectionMethod::Adaptive,
        DetectionMethod::Probabilistic,
    ] {
        let scene = bevy_ips::scenes::scene("fire_and_rain", SceneParams::default()).unwrap();
        let mut app = app_with(scene.config(IpsConfig {
            method,
            ..IpsConfig::thesis()
        }));
        scene.spawn_in(app.world_mut());
        app.add_systems(IpsSchedule, vandal.in_set(RuleSystems));
        tick(&mut app, 120);
        let grid = app.world().resource::<ParticleGrid>();
        let registry = app.world().resource::<ParticleSystemRegistry>();
        assert_eq!(grid.systems(), registry.len(), "{method:?}");
    }
}
