//! Bad configuration and input: errors that name the field and the value.

use super::*;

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
