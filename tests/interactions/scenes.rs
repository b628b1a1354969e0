//! Scenes: every scene and method is deterministic.

use super::*;

#[test]
fn fire_and_snow_transforms_show_in_the_counters_and_balance() {
    for method in [DetectionMethod::Probabilistic, DetectionMethod::Grid] {
        let scene = bevy_ips::scenes::scene("fire_and_snow", SceneParams::default()).unwrap();
        let mut app = app_with(scene.config(IpsConfig {
            seed: 3,
            method,
            ..IpsConfig::thesis()
        }));
        scene.spawn_in(app.world_mut());
        common::tick(&mut app, 1);
        bevy_ips::testing::run_ticks(&mut app, 1800, |app| {
            let stats = app.world().resource::<IpsStats>();
            assert!(
                stats.is_balanced(),
                "tick {}: {:?}",
                stats.tick,
                stats.systems
            );
        });
        let stats = app.world().resource::<IpsStats>();
        for (from, to) in [("rain", "steam"), ("steam", "rain"), ("snow", "rain")] {
            let n = stats.transforms_of(from, to);
            assert!(n > 0, "{method:?}: no {from} -> {to}");
        }
        // Every transformation spawned a particle or was counted as dropped.
        let steam = stats.system("steam").unwrap();
        assert_eq!(
            steam.counters.spawned + steam.counters.dropped,
            stats.transforms_of("rain", "steam"),
            "{method:?}"
        );
        assert!(stats.system("fire").unwrap().died(DeathCause::Reaction) > 0);
    }
}

#[test]
fn every_scene_and_method_is_deterministic() {
    let params = SceneParams {
        n: 300,
        ..default()
    };
    for name in scene_names() {
        let scene = bevy_ips::scenes::scene(name, params).unwrap();
        for method in DetectionMethod::ALL {
            if scene.supports(method).is_err() {
                continue;
            }
            let a = scene_hash(name, params, method, 21, 90);
            assert_eq!(
                a,
                scene_hash(name, params, method, 21, 90),
                "{name} / {method:?}"
            );
            assert_ne!(
                a,
                scene_hash(name, params, method, 22, 90),
                "{name} / {method:?}: seed ignored"
            );
        }
    }
}

#[test]
fn scenes_without_rules_refuse_detection_methods() {
    let scene = bevy_ips::scenes::scene("fire", SceneParams::default()).unwrap();
    assert!(scene.supports(DetectionMethod::Grid).is_err());
    assert!(scene.supports(DetectionMethod::Independent).is_ok());
    assert!(bevy_ips::scenes::scene("nope", SceneParams::default()).is_err());
}
