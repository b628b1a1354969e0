//! Cell keys: the integrator's keys always match the positions.

use super::*;

/// Mismatches between the grid's keys and the pools' positions, seen right after `BuildGrid`.
#[derive(Resource, Default)]
struct KeyCheck {
    checked: usize,
    wrong: usize,
    bound_below_max: usize,
}

fn check_keys(
    grid: Res<ParticleGrid>,
    registry: Res<ParticleSystemRegistry>,
    pools: Query<&ParticlePool>,
    mut check: ResMut<KeyCheck>,
) {
    for s in 0..grid.systems() {
        let pool = pools.get(registry.entity(s)).unwrap();
        let keys = grid.keys(s);
        assert_eq!(keys.len(), pool.len());
        for (k, p) in keys.iter().zip(pool.positions()) {
            check.checked += 1;
            check.wrong += (*k as usize != grid.cell_of(*p)) as usize;
        }
        check.bound_below_max += (grid.max_size(s) < pool.max_size()) as usize;
    }
}

/// Every third tick, between `Integrate` and `BuildGrid`, a game system nudges some particles and
/// spawns one: the keys the integrator wrote are then stale and must not be used.
fn nudge(mut pools: Query<&mut ParticlePool>, tick: Res<IpsTick>) {
    if !tick.0.is_multiple_of(3) {
        return;
    }
    for mut pool in &mut pools {
        for p in pool.positions_mut().iter_mut().step_by(5) {
            p.x += 0.13;
        }
        if tick.0.is_multiple_of(2) {
            pool.spawn(still(Vec2::new(0.3, -0.2), 0.05));
        }
    }
}

#[test]
fn grid_keys_always_match_the_positions() {
    for method in [
        DetectionMethod::Grid,
        DetectionMethod::Adaptive,
        DetectionMethod::Probabilistic,
    ] {
        for nudged in [false, true] {
            let scene = bevy_ips::scenes::scene("fire_and_snow", SceneParams::default()).unwrap();
            let mut app = app_with(scene.config(IpsConfig {
                seed: 3,
                method,
                ..IpsConfig::thesis()
            }));
            scene.spawn_in(app.world_mut());
            app.init_resource::<KeyCheck>().add_systems(
                IpsSchedule,
                check_keys
                    .after(IpsSystems::BuildGrid)
                    .before(IpsSystems::Interact),
            );
            if nudged {
                app.add_systems(
                    IpsSchedule,
                    nudge
                        .after(IpsSystems::Integrate)
                        .before(IpsSystems::BuildGrid),
                );
            }
            tick(&mut app, 240);
            let check = app.world().resource::<KeyCheck>();
            assert!(check.checked > 100_000, "{method:?}: {}", check.checked);
            assert_eq!(check.wrong, 0, "{method:?}, nudged {nudged}");
            assert_eq!(check.bound_below_max, 0, "{method:?}, nudged {nudged}");
        }
    }
}

#[test]
fn wide_and_baseline_loops_give_the_same_state() {
    // The AVX2 versions of the hot loops (picked at run time) and the baseline ones do the same
    // operations in the same order: the state is bit-identical. (On a CPU without AVX2 both runs
    // take the baseline and the test compares it with itself.)
    let run = |baseline: bool| {
        let exec = bevy_ips::Execution {
            baseline_simd: baseline,
            ..Default::default()
        };
        let mut hashes = Vec::new();
        for (scene, method) in [
            ("fire_and_snow", DetectionMethod::Probabilistic),
            ("fire_and_rain", DetectionMethod::Grid),
            ("soup2", DetectionMethod::Probabilistic),
        ] {
            let params = SceneParams {
                n: 40_000,
                ..Default::default()
            };
            let scene = bevy_ips::scenes::scene(scene, params).unwrap();
            hashes.push(run_scene_hash_with(scene, method, 11, 90, exec));
        }
        hashes
    };
    assert_eq!(run(true), run(false));
}
