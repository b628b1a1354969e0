//! Determinism: the same seed gives the same state at any frame rate.

use super::*;

/// The hash after at least `ticks` ticks, and the tick it was taken at (a long frame runs several
/// ticks per update and can pass `ticks`).
fn fire_and_rain_hash(seed: u64, frame: Duration, ticks: u64) -> (u64, u64) {
    let mut app = headless_app(
        IpsConfig {
            seed,
            ..IpsConfig::thesis()
        },
        frame,
    );
    presets::thesis::fire().spawn_in(app.world_mut());
    presets::thesis::rain(THESIS_BOUNDS).spawn_in(app.world_mut());
    run_ticks(&mut app, ticks, |_| {});
    let tick = app.world().resource::<IpsTick>().0;
    (state_hash(app.world_mut()), tick)
}

/// Every name of the prelude, used beside Bevy's prelude: a name both define would be ambiguous
/// here and fail to compile.
#[allow(dead_code, clippy::too_many_arguments)]
fn prelude_names_do_not_clash_with_bevys(
    _: Acceleration,
    _: ColorDist,
    _: ColorOverLife,
    _: DeathCause,
    _: EdgeBehavior,
    _: EmitsInto,
    _: Emitter,
    _: EmitterShape,
    _: Emitters,
    _: OverflowPolicy,
    _: Particle,
    _: ParticlePool,
    _: ParticleSystem,
    _: ParticleTemplate,
    _: ParticleTexture,
    _: Preset,
    _: ParticleSystemRegistry,
    _: UniformF32,
    _: DetectionMethod,
    _: IpsStats,
    _: IpsConfig,
    _: IpsBurst,
    _: OneShot,
    _: ParticleLayer,
    _: IpsError,
    _: IpsPlugin,
    _: IpsSystems,
    _: IpsTick,
) {
    let _ = presets::thesis::fire;
}

#[test]
fn the_statistics_change_no_simulation_result() {
    let run = |stats: bool| {
        let scene = bevy_ips::scenes::scene("fire_and_snow", SceneParams::default()).unwrap();
        let config = scene.config(IpsConfig {
            seed: 11,
            method: DetectionMethod::Grid,
            ..IpsConfig::thesis()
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
                ..IpsConfig::thesis()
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
        presets::thesis::fire().spawn_in(app.world_mut());
        presets::thesis::rain(THESIS_BOUNDS).spawn_in(app.world_mut());
        run_ticks(&mut app, 150, |_| {});
        state_hash(app.world_mut())
    };
    assert_eq!(run(false), run(true));
}
