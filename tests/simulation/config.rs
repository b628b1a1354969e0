//! Bad configuration and input: errors that name the field and the value.

use super::*;
use bevy_ips::IpsError;
use bevy_ips::sim::Drag;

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
        ..IpsConfig::thesis()
    });
}

#[test]
#[should_panic(expected = "IpsConfig::cell_size must be finite and greater than zero, got -0.5")]
fn negative_cell_size_panics_with_the_field() {
    build(IpsConfig {
        cell_size: -0.5,
        ..IpsConfig::thesis()
    });
}

#[test]
#[should_panic(expected = "IpsConfig::cell_size 0.000001 is too small for bounds")]
fn a_grid_of_too_many_cells_panics_with_the_field() {
    build(IpsConfig {
        cell_size: 1e-6,
        ..IpsConfig::thesis()
    });
}

#[test]
#[should_panic(expected = "IpsConfig::cell_size must be finite and greater than zero, got NaN")]
fn nan_cell_size_panics_with_the_field() {
    build(IpsConfig {
        cell_size: f32::NAN,
        ..IpsConfig::thesis()
    });
}

#[test]
#[should_panic(expected = "IpsConfig::timestep must be finite and greater than zero, got 0")]
fn zero_timestep_panics_with_the_field() {
    build(IpsConfig {
        timestep: Some(0.0),
        ..IpsConfig::thesis()
    });
}

#[test]
#[should_panic(expected = "IpsConfig::timestep must be finite and greater than zero, got -0.016")]
fn negative_timestep_panics_with_the_field() {
    build(IpsConfig {
        timestep: Some(-0.016),
        ..IpsConfig::thesis()
    });
}

#[test]
#[should_panic(expected = "IpsConfig::bounds must be finite with min < max")]
fn empty_bounds_panic() {
    build(IpsConfig {
        bounds: Rect::new(0.0, 0.0, 0.0, 1.0),
        ..IpsConfig::thesis()
    });
}

#[test]
#[should_panic(
    expected = "ParticlePool::capacity must be finite and greater than zero, got 0 (preset 'fire')"
)]
fn zero_capacity_preset_panics_with_the_field() {
    let mut world = World::new();
    presets::thesis::fire()
        .with_capacity(0)
        .spawn_in(&mut world);
}

#[test]
fn counter_draws_are_uniform_and_independent() {
    use bevy_ips::testing::CounterRng;
    let rng = CounterRng::new(1, 2, 3);
    // The block form is the scalar form, and every draw is in [0, 1).
    let mut block = vec![0.0f32; 1000];
    let ids: Vec<u32> = (500..1500).collect();
    rng.uniforms(&ids, &mut block);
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

#[test]
fn a_capacity_beyond_the_index_type_or_the_memory_is_an_error_not_an_abort() {
    let too_big = ParticlePool::MAX_CAPACITY + 1;
    let e = ParticlePool::try_new(too_big, OverflowPolicy::DropNew)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("ParticlePool::capacity") && e.contains("4294967296"),
        "{e}"
    );
    // The largest accepted capacity needs about 150 GB: refused as out of memory where the
    // system does not overcommit that much, and never an abort.
    match ParticlePool::try_new(ParticlePool::MAX_CAPACITY, OverflowPolicy::DropNew) {
        Ok(pool) => assert_eq!(pool.len(), 0),
        Err(e) => assert!(matches!(e, IpsError::OutOfMemory { .. }), "{e}"),
    }
    let mut pool = ParticlePool::new(10);
    assert!(pool.set_capacity(too_big).is_err());
    assert_eq!(pool.capacity(), 10, "a refused resize changes nothing");
}

#[test]
fn a_bad_run_time_config_edit_is_refused_whole() {
    let mut app = common::app(1);
    presets::thesis::fire().spawn_in(app.world_mut());
    tick(&mut app, 2);
    let good = app.world().resource::<IpsConfig>().clone();
    for edit in [
        |c: &mut IpsConfig| c.cell_size = 0.0,
        |c: &mut IpsConfig| c.bounds = Rect::new(0.0, 0.0, 0.0, 1.0),
        |c: &mut IpsConfig| c.bounds.max.x = f32::NAN,
        |c: &mut IpsConfig| {
            c.seed = 99;
            c.cell_size = -1.0
        },
    ] {
        edit(&mut app.world_mut().resource_mut::<IpsConfig>());
        tick(&mut app, 2);
        assert_eq!(*app.world().resource::<IpsConfig>(), good);
        let fire = pool(&app, "fire");
        assert!(!fire.is_empty() && fire.counters().died_of(DeathCause::Invalid) == 0);
    }
    // A good edit is kept.
    app.world_mut().resource_mut::<IpsConfig>().cell_size = 0.1;
    tick(&mut app, 1);
    assert_eq!(app.world().resource::<IpsConfig>().cell_size, 0.1);
}

#[test]
fn bad_forces_keep_the_last_good_ones() {
    let mut app = common::app(1);
    let rain = presets::thesis::rain(THESIS_BOUNDS).spawn_in(app.world_mut());
    tick(&mut app, 30);
    for bad in [
        (Acceleration(Vec2::new(f32::NAN, 0.0)), None),
        (
            Acceleration(Vec2::ZERO),
            Some(Drag {
                young: Vec2::splat(-1.0),
                old: Vec2::ZERO,
            }),
        ),
        (Acceleration(Vec2::splat(f32::INFINITY)), None),
    ] {
        let mut e = app.world_mut().entity_mut(rain);
        e.insert(bad.0);
        if let Some(d) = bad.1 {
            e.insert(d);
        }
        tick(&mut app, 10);
        let p = pool(&app, "rain");
        assert!(p.positions().iter().all(|v| v.is_finite()));
        assert!(p.velocities().iter().all(|v| v.is_finite()));
        assert_eq!(p.counters().died_of(DeathCause::Invalid), 0);
        assert!(!p.is_empty());
    }
}

#[test]
#[should_panic(
    expected = "IpsConfig::max_ticks_per_frame must be finite and greater than zero, got 0"
)]
fn zero_ticks_a_frame_panics_with_the_field() {
    build(IpsConfig {
        max_ticks_per_frame: 0,
        ..IpsConfig::thesis()
    });
}
