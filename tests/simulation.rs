//! The core: pools, emitters, integration, bounds, determinism, accounting, config errors.

mod common;
/// The modules of `src/` stay in layers.
#[path = "simulation/layers.rs"]
mod layers;
/// The tuning panel, driven by synthetic input.
#[cfg(feature = "egui")]
#[path = "simulation/panel.rs"]
mod panel;

use core::time::Duration;

use bevy::prelude::*;
use bevy_ips::detect::ParticleGrid;
use bevy_ips::prelude::*;
use bevy_ips::scenes::{Scene, SceneParams};
use bevy_ips::sim::{SpawnResult, state_hash};
use bevy_ips::{DEFAULT_TIMESTEP, THESIS_BOUNDS, headless_app, run_ticks};
use common::*;

// ---------------------------------------------------------------- pools

#[test]
fn spawn_and_swap_remove_kill() {
    let mut pool = ParticlePool::new(4);
    for i in 0..3 {
        assert_eq!(
            pool.spawn(still(Vec2::splat(i as f32), 0.01)),
            SpawnResult::Spawned(i)
        );
    }
    pool.kill(0, DeathCause::Age);
    // The last particle moved into slot 0.
    assert_eq!(pool.len(), 2);
    assert_eq!(pool.positions()[0], Vec2::splat(2.0));
    assert_eq!(pool.positions()[1], Vec2::splat(1.0));
    assert_eq!(pool.counters().died_of(DeathCause::Age), 1);
    assert_eq!(pool.counters().spawned, 3);
}

#[test]
fn drop_new_counts_every_dropped_spawn() {
    let mut pool = ParticlePool::new(2);
    for i in 0..5 {
        pool.spawn(still(Vec2::splat(i as f32), 0.01));
    }
    assert_eq!(pool.len(), 2);
    assert_eq!(pool.counters().dropped, 3);
    assert_eq!(pool.counters().spawned, 2);
    // The first two are kept: nothing was overwritten.
    assert_eq!(pool.positions(), &[Vec2::ZERO, Vec2::ONE]);
}

#[test]
fn replace_oldest_overwrites_the_oldest_and_counts_it() {
    let mut pool = ParticlePool::try_new(3, OverflowPolicy::ReplaceOldest).unwrap();
    for (i, life) in [5.0, 1.0, 3.0].into_iter().enumerate() {
        let mut p = still(Vec2::splat(i as f32), 0.01);
        p.lifetime = 10.0;
        p.life = life;
        pool.spawn(p);
    }
    // Index 1 has the largest age (10 - 1).
    assert_eq!(
        pool.spawn(still(Vec2::splat(9.0), 0.01)),
        SpawnResult::Replaced(1)
    );
    assert_eq!(pool.positions()[1], Vec2::splat(9.0));
    let c = pool.counters();
    assert_eq!(c.died_of(DeathCause::Replaced), 1);
    assert_eq!(c.spawned, 4);
    assert_eq!(c.spawned, pool.len() as u64 + c.died_total());
}

#[test]
fn invalid_particles_are_rejected_and_counted() {
    let mut pool = ParticlePool::new(4);
    assert_eq!(
        pool.spawn(still(Vec2::new(f32::NAN, 0.0), 0.01)),
        SpawnResult::Rejected
    );
    let mut p = still(Vec2::ZERO, 0.01);
    p.lifetime = 0.0;
    assert_eq!(pool.spawn(p), SpawnResult::Rejected);
    assert_eq!(pool.len(), 0);
    assert_eq!(pool.counters().rejected, 2);
}

#[test]
fn capacity_changes_keep_live_particles() {
    let mut pool = ParticlePool::new(10);
    for i in 0..8 {
        pool.spawn(still(Vec2::splat(i as f32), 0.01));
    }
    pool.set_capacity(3).unwrap();
    assert_eq!(pool.len(), 8, "shrinking never loses live particles");
    assert_eq!(pool.spawn(still(Vec2::ZERO, 0.01)), SpawnResult::Dropped);
    pool.set_capacity(20).unwrap();
    for _ in 0..12 {
        assert!(matches!(
            pool.spawn(still(Vec2::ZERO, 0.01)),
            SpawnResult::Spawned(_)
        ));
    }
    assert_eq!(pool.len(), 20);
    assert!(pool.set_capacity(0).is_err());
}

#[test]
fn zero_capacity_is_an_error_naming_the_field() {
    let e = ParticlePool::try_new(0, OverflowPolicy::DropNew).unwrap_err();
    assert_eq!(
        e.to_string(),
        "bevy_ips: ParticlePool::capacity must be finite and greater than zero, got 0"
    );
}

// ---------------------------------------------------------------- emitters

fn emitter_app(rate: f32) -> App {
    let mut app = app(1);
    let mut p = Preset::new("e", 100_000);
    p.template.lifetime = UniformF32::constant(1000.0);
    p.emitter = Some((
        Emitter::new(
            EmitterShape::Point {
                spread: Vec2::splat(0.1),
            },
            rate,
        ),
        Vec2::ZERO,
    ));
    p.spawn_in(app.world_mut());
    app
}

#[test]
fn emission_over_ten_seconds_matches_the_rate() {
    for rate in [400.0f32, 33.3, 7.5] {
        let mut app = emitter_app(rate);
        tick(&mut app, 600);
        let spawned = pool(&app, "e").counters().spawned as f32;
        let expected = rate * 10.0;
        assert!(
            (spawned - expected).abs() <= 0.01 * expected,
            "rate {rate}: spawned {spawned}, expected {expected}"
        );
    }
}

#[test]
fn first_tick_emits_no_startup_burst() {
    // Two seconds of simulated time pass before the emitter exists: it must not catch up on
    // them, only emit for the tick it is alive in.
    let mut app = app(1);
    tick(&mut app, 120);
    let mut p = Preset::new("e", 100_000);
    p.emitter = Some((
        Emitter::new(EmitterShape::Point { spread: Vec2::ZERO }, 600.0),
        Vec2::ZERO,
    ));
    p.spawn_in(app.world_mut());
    tick(&mut app, 1);
    assert_eq!(
        pool(&app, "e").counters().spawned,
        10,
        "600/s for one 1/60 s tick"
    );
}

#[test]
fn bursts_and_prefill() {
    let mut app = app(3);
    let mut p = Preset::new("b", 50);
    p.template.lifetime = UniformF32::constant(100.0);
    p.emitter = Some((
        Emitter::new(EmitterShape::Point { spread: Vec2::ZERO }, 0.0),
        Vec2::ZERO,
    ));
    p.spawn_in(app.world_mut());
    let mut q = app.world_mut().query::<&mut Emitter>();
    q.single_mut(app.world_mut()).unwrap().burst(7);
    tick(&mut app, 3);
    assert_eq!(pool(&app, "b").len(), 7);

    let mut app = common::app(3);
    presets::soup("s", THESIS_BOUNDS, 123, Vec3::ONE).spawn_in(app.world_mut());
    tick(&mut app, 5);
    assert_eq!(pool(&app, "s").len(), 123);
}

#[test]
fn negative_rate_is_an_error() {
    let e = Emitter::try_new(EmitterShape::Point { spread: Vec2::ZERO }, -1.0).unwrap_err();
    assert!(e.to_string().contains("Emitter::rate"), "{e}");
    let e = Emitter::try_new(EmitterShape::Point { spread: Vec2::ZERO }, f32::NAN).unwrap_err();
    assert!(
        e.to_string().contains("Emitter::rate must be finite"),
        "{e}"
    );
}

#[test]
fn presets_have_the_thesis_parameters() {
    let f = presets::fire();
    assert_eq!(f.capacity, 5000);
    let (e, pos) = f.emitter.unwrap();
    assert_eq!((e.rate, pos), (400.0, Vec2::new(0.0, -0.8)));
    assert_eq!(f.template.lifetime, UniformF32::new(3.0, 10.0));
    assert_eq!(f.template.size, UniformF32::new(0.01, 0.03));
    let r = presets::rain(THESIS_BOUNDS);
    assert_eq!(r.acceleration.unwrap().0, Vec2::new(0.0, -0.8));
    assert_eq!(r.template.velocity_y, UniformF32::new(-1.0, -0.7));
    let s = presets::snow(THESIS_BOUNDS);
    assert_eq!(s.emitter.unwrap().0.rate, 50.0);
    assert_eq!(s.template.lifetime, UniformF32::constant(30.0));
    assert_eq!(
        presets::steam().template.lifetime,
        UniformF32::new(1.0, 3.0)
    );
}

// ---------------------------------------------------------------- integration

fn one_particle_app(p: Particle, edge: EdgeBehavior, accel: Vec2) -> App {
    let mut app = app(0);
    let mut preset = Preset::new("one", 4).with_edge(edge);
    preset.acceleration = Some(Acceleration(accel));
    let e = preset.spawn_in(app.world_mut());
    app.world_mut().get_mut::<ParticlePool>(e).unwrap().spawn(p);
    app
}

#[test]
fn motion_matches_the_closed_form_under_constant_acceleration() {
    let (p0, v0, a) = (
        Vec2::new(-1.0, 0.5),
        Vec2::new(0.3, 0.2),
        Vec2::new(0.05, -0.4),
    );
    let mut p = still(p0, 0.01);
    p.velocity = v0;
    let mut app = one_particle_app(p, EdgeBehavior::Die, a);
    for n in [1u64, 30, 90] {
        let done = app.world().resource::<IpsTick>().0;
        tick(&mut app, n - done);
        let t = n as f32 * DEFAULT_TIMESTEP as f32;
        let expected = p0 + v0 * t + 0.5 * a * t * t;
        let got = pool(&app, "one").positions()[0];
        assert!(
            got.distance(expected) < 1e-5,
            "tick {n}: {got} vs {expected}"
        );
        let v = pool(&app, "one").velocities()[0];
        assert!(v.distance(v0 + a * t) < 1e-5);
    }
}

#[test]
fn opacity_fades_linearly_and_particles_die_of_age() {
    let mut p = still(Vec2::ZERO, 0.01);
    p.lifetime = 1.0;
    p.life = 1.0;
    let mut app = one_particle_app(p, EdgeBehavior::Die, Vec2::ZERO);
    tick(&mut app, 15);
    let pool1 = pool(&app, "one");
    assert!(
        (pool1.opacity(0) - 0.75).abs() < 1e-4,
        "{}",
        pool1.opacity(0)
    );
    tick(&mut app, 45);
    assert_eq!(pool(&app, "one").len(), 0);
    assert_eq!(pool(&app, "one").counters().died_of(DeathCause::Age), 1);
}

#[test]
fn fire_drag_and_colour_follow_the_thesis() {
    let drag = presets::fire().drag.unwrap();
    // k = 3 - f: 2 when young, 3 when old.
    assert_eq!(drag.old.lerp(drag.young, 1.0).x, 2.0);
    assert_eq!(drag.old.lerp(drag.young, 0.0).x, 3.0);
    let col = presets::fire().color_over_life.unwrap();
    let base = Vec3::new(1.0, 0.8, 0.0);
    // green = 0.8 * remaining / lifetime
    assert!((col.at(base, 0.25).y - 0.2).abs() < 1e-6);
}

#[test]
fn edges_die_bounce_and_wrap() {
    let mut p = still(Vec2::new(1.7, 0.0), 0.01);
    p.velocity = Vec2::new(1.0, 0.0);
    let mut app = one_particle_app(p, EdgeBehavior::Die, Vec2::ZERO);
    tick(&mut app, 10);
    assert_eq!(pool(&app, "one").len(), 0);
    assert_eq!(pool(&app, "one").counters().died_of(DeathCause::Bounds), 1);

    let mut app = one_particle_app(p, EdgeBehavior::Bounce, Vec2::ZERO);
    tick(&mut app, 10);
    let q = pool(&app, "one");
    assert_eq!(q.len(), 1);
    assert!(q.positions()[0].x <= THESIS_BOUNDS.max.x);
    assert!(q.velocities()[0].x < 0.0, "bounced back");

    let mut app = one_particle_app(p, EdgeBehavior::Wrap, Vec2::ZERO);
    tick(&mut app, 10);
    let q = pool(&app, "one");
    assert_eq!(q.len(), 1);
    assert!(
        q.positions()[0].x < 0.0,
        "came in from the left: {}",
        q.positions()[0]
    );
}

#[test]
fn soup_keeps_a_constant_count() {
    let scene = Scene::soup(
        2,
        SceneParams {
            n: 500,
            ..default()
        },
    );
    let mut app = app_with(scene.config(IpsConfig::default()));
    scene.spawn_in(app.world_mut());
    run_ticks(&mut app, 600, |app| {
        assert_eq!(app.world().resource::<IpsStats>().alive(), 1000);
    });
}

#[test]
fn non_finite_state_is_removed_before_the_grid() {
    let mut app = one_particle_app(still(Vec2::ZERO, 0.01), EdgeBehavior::Bounce, Vec2::ZERO);
    tick(&mut app, 1);
    let e = app.world().resource::<SystemRegistry>().entity(0);
    app.world_mut()
        .get_mut::<ParticlePool>(e)
        .unwrap()
        .velocities_mut()[0]
        .x = f32::INFINITY;
    tick(&mut app, 1);
    assert_eq!(pool(&app, "one").counters().died_of(DeathCause::Invalid), 1);
    // The grid built in the same tick holds no particle of the system.
    let grid = app.world().resource::<ParticleGrid>();
    assert_eq!(grid.systems(), 1);
    let in_grid: u32 = (0..grid.cells()).map(|c| grid.count(0, c)).sum();
    assert_eq!(in_grid, 0, "the invalid particle reached the grid");
}

// ---------------------------------------------------------------- determinism

/// The hash after at least `ticks` ticks, and the tick it was taken at (a long frame runs several
/// ticks per update and can pass `ticks`).
fn fire_and_rain_hash(seed: u64, frame: Duration, ticks: u64) -> (u64, u64) {
    let mut app = headless_app(IpsConfig { seed, ..default() }, frame);
    presets::fire().spawn_in(app.world_mut());
    presets::rain(THESIS_BOUNDS).spawn_in(app.world_mut());
    run_ticks(&mut app, ticks, |_| {});
    let tick = app.world().resource::<IpsTick>().0;
    (state_hash(app.world_mut()), tick)
}

#[test]
fn the_statistics_change_no_simulation_result() {
    let run = |stats: bool| {
        let scene = Scene::fire_and_snow(SceneParams::default());
        let config = scene.config(IpsConfig {
            seed: 11,
            method: DetectionMethod::Grid,
            ..default()
        });
        let mut app = App::new();
        app.add_plugins((
            bevy::app::TaskPoolPlugin::default(),
            bevy::time::TimePlugin,
            IpsPlugin::default().with_config(config).with_stats(stats),
        ))
        .insert_resource(bevy::time::TimeUpdateStrategy::ManualDuration(
            Duration::from_secs_f64(DEFAULT_TIMESTEP),
        ));
        scene.spawn_in(app.world_mut());
        run_ticks(&mut app, 600, |_| {});
        assert_eq!(app.world().contains_resource::<IpsStats>(), stats);
        state_hash(app.world_mut())
    };
    assert_eq!(run(true), run(false));
}

#[test]
fn same_seed_same_hash_other_seed_other_hash() {
    let frame = Duration::from_secs_f64(DEFAULT_TIMESTEP);
    let a = fire_and_rain_hash(5, frame, 200);
    assert_eq!(a, fire_and_rain_hash(5, frame, 200));
    assert_ne!(a, fire_and_rain_hash(6, frame, 200));
}

#[test]
fn frame_rate_does_not_change_the_state() {
    for fps in [30.0, 144.0, 47.0] {
        let (h, t) = fire_and_rain_hash(9, Duration::from_secs_f64(1.0 / fps), 120);
        let (fixed, t60) = fire_and_rain_hash(9, Duration::from_secs_f64(DEFAULT_TIMESTEP), t);
        assert_eq!(t, t60);
        assert_eq!(h, fixed, "at {fps} fps, tick {t}");
    }
}

#[test]
fn unrelated_entities_and_resources_do_not_change_the_state() {
    // Emitter streams are keyed by system name and place, not by entity id: shifting every id
    // (entities and resources spawned first) leaves the simulation as it was.
    let frame = Duration::from_secs_f64(DEFAULT_TIMESTEP);
    let run = |extra: bool| {
        let mut app = headless_app(
            IpsConfig {
                seed: 4,
                ..default()
            },
            frame,
        );
        if extra {
            #[derive(Resource)]
            struct Unrelated;
            app.insert_resource(Unrelated);
            for _ in 0..37 {
                app.world_mut().spawn(Transform::default());
            }
        }
        presets::fire().spawn_in(app.world_mut());
        presets::rain(THESIS_BOUNDS).spawn_in(app.world_mut());
        run_ticks(&mut app, 150, |_| {});
        state_hash(app.world_mut())
    };
    assert_eq!(run(false), run(true));
}

// ---------------------------------------------------------------- accounting

#[test]
fn accounting_balances_every_tick() {
    let mut app = app(11);
    presets::fire()
        .with_capacity(300)
        .with_overflow(OverflowPolicy::ReplaceOldest)
        .spawn_in(app.world_mut());
    presets::rain(THESIS_BOUNDS)
        .with_capacity(100)
        .spawn_in(app.world_mut());
    let mut replaced = 0;
    run_ticks(&mut app, 300, |app| {
        let stats = app.world().resource::<IpsStats>();
        for s in &stats.systems {
            assert!(s.is_balanced(), "tick {}: {s:?}", stats.tick);
        }
        replaced = stats.system("fire").unwrap().died(DeathCause::Replaced);
    });
    assert!(replaced > 0, "the small fire pool overflowed");
    let stats = app.world().resource::<IpsStats>();
    assert!(stats.system("rain").unwrap().counters.dropped > 0);
    assert!(stats.system("rain").unwrap().died(DeathCause::Bounds) > 0);
}

#[test]
fn stats_are_published_as_diagnostics() {
    use bevy::diagnostic::{DiagnosticPath, DiagnosticsStore};
    let mut app = emitter_app(60.0);
    tick(&mut app, 3);
    let store = app.world().resource::<DiagnosticsStore>();
    let alive = store
        .get(&DiagnosticPath::new("ips/e/alive"))
        .unwrap()
        .value()
        .unwrap();
    assert_eq!(alive, 3.0);
    assert!(
        store
            .get(&bevy_ips::stats::paths::SET_MS[1])
            .unwrap()
            .value()
            .is_some()
    );
}

// ---------------------------------------------------------------- config errors

fn build(config: IpsConfig) {
    let mut app = App::new();
    app.add_plugins(MinimalPlugins)
        .add_plugins(IpsPlugin::default().with_config(config));
}

#[test]
#[should_panic(
    expected = "bevy_ips: IpsConfig::cell_size must be finite and greater than zero, got 0"
)]
fn zero_cell_size_panics_with_the_field() {
    build(IpsConfig {
        cell_size: 0.0,
        ..default()
    });
}

#[test]
#[should_panic(expected = "IpsConfig::cell_size must be finite and greater than zero, got -0.5")]
fn negative_cell_size_panics_with_the_field() {
    build(IpsConfig {
        cell_size: -0.5,
        ..default()
    });
}

#[test]
#[should_panic(expected = "IpsConfig::cell_size 0.000001 is too small for bounds")]
fn a_grid_of_too_many_cells_panics_with_the_field() {
    build(IpsConfig {
        cell_size: 1e-6,
        ..default()
    });
}

#[test]
#[should_panic(expected = "IpsConfig::cell_size must be finite and greater than zero, got NaN")]
fn nan_cell_size_panics_with_the_field() {
    build(IpsConfig {
        cell_size: f32::NAN,
        ..default()
    });
}

#[test]
#[should_panic(expected = "IpsConfig::timestep must be finite and greater than zero, got 0")]
fn zero_timestep_panics_with_the_field() {
    build(IpsConfig {
        timestep: Some(0.0),
        ..default()
    });
}

#[test]
#[should_panic(expected = "IpsConfig::timestep must be finite and greater than zero, got -0.016")]
fn negative_timestep_panics_with_the_field() {
    build(IpsConfig {
        timestep: Some(-0.016),
        ..default()
    });
}

#[test]
#[should_panic(expected = "IpsConfig::bounds must be finite with min < max")]
fn empty_bounds_panic() {
    build(IpsConfig {
        bounds: Rect::new(0.0, 0.0, 0.0, 1.0),
        ..default()
    });
}

#[test]
#[should_panic(
    expected = "ParticlePool::capacity must be finite and greater than zero, got 0 (preset 'fire')"
)]
fn zero_capacity_preset_panics_with_the_field() {
    let mut world = World::new();
    presets::fire().with_capacity(0).spawn_in(&mut world);
}

#[test]
fn counter_draws_are_uniform_and_independent() {
    use bevy_ips::math::rng::CounterRng;
    let rng = CounterRng::new(1, 2, 3);
    // The block form is the scalar form, and every draw is in [0, 1).
    let mut block = vec![0.0f32; 1000];
    rng.uniforms(500, &mut block);
    for (k, &u) in block.iter().enumerate() {
        assert_eq!(u, rng.uniform(500 + k as u32));
        assert!((0.0..1.0).contains(&u));
    }
    let n = 1u32 << 20;
    // Chi-square of `bins` against uniform; the critical values are for p = 0.001.
    let chi2 = |bins: &[u32]| -> f64 {
        let e = bins.iter().sum::<u32>() as f64 / bins.len() as f64;
        bins.iter().map(|&b| (b as f64 - e).powi(2) / e).sum()
    };
    let bin = |u: f32, k: usize| ((u * k as f32) as usize).min(k - 1);
    // 16 bins (15 degrees of freedom: 37.7).
    let mut bins = [0u32; 16];
    for i in 0..n {
        bins[bin(rng.uniform(i), 16)] += 1;
    }
    assert!(chi2(&bins) < 37.7, "marginal {bins:?}");
    // Neighbouring particles, and the same particle on the next tick: 8 × 8 pairs (63: 103.4).
    let next_tick = CounterRng::new(1, 3, 3);
    let (mut near, mut later) = ([0u32; 64], [0u32; 64]);
    for i in 0..n {
        let u = bin(rng.uniform(i), 8);
        near[u * 8 + bin(rng.uniform(i + 1), 8)] += 1;
        later[u * 8 + bin(next_tick.uniform(i), 8)] += 1;
    }
    assert!(chi2(&near) < 103.4, "neighbours {}", chi2(&near));
    assert!(chi2(&later) < 103.4, "next tick {}", chi2(&later));
}
