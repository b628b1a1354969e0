//! The game's units: a scene scaled to pixels runs exactly the thesis-unit scene, larger.

use super::*;
use bevy_ips::testing::run_ticks;

/// Per tick: alive per system, contacts, reactions per rule.
type Trace = Vec<(Vec<usize>, u64, Vec<u64>)>;

fn trace(name: &str, k: f32, method: DetectionMethod, ticks: u64) -> Trace {
    let mut scene = bevy_ips::scenes::scene(name, SceneParams::default()).unwrap();
    let mut config = IpsConfig {
        seed: 21,
        method,
        ..IpsConfig::thesis()
    };
    if k != 1.0 {
        scene = scene.scaled(k);
        config = config.scaled(k);
    }
    let mut app = app_with(scene.config(config));
    scene.spawn_in(app.world_mut());
    let mut out = Trace::new();
    let now = app.world().resource::<IpsTick>().0;
    run_ticks(&mut app, now + ticks, |app| {
        let s = app.world().resource::<IpsStats>();
        out.push((
            s.systems.iter().map(|x| x.alive).collect(),
            s.contacts,
            s.reactions.iter().map(|r| r.total).collect(),
        ));
    });
    out
}

#[test]
fn a_scene_in_pixels_has_the_counts_and_contacts_of_the_thesis_units() {
    for (scene, method) in [
        ("fire_and_rain", DetectionMethod::Grid),
        ("fire_and_rain", DetectionMethod::Adaptive),
        ("fire_and_snow", DetectionMethod::Probabilistic),
        ("fire_and_snow", DetectionMethod::Grid),
    ] {
        let units = trace(scene, 1.0, method, 600);
        // 512 pixels a unit: a power of two, so every product is exact.
        let pixels = trace(scene, 512.0, method, 600);
        assert!(
            units.iter().any(|t| t.2.iter().sum::<u64>() > 0),
            "{scene}: reactions"
        );
        assert_eq!(units, pixels, "{scene} under {method:?}");
    }
}

#[test]
fn the_default_world_is_the_thesis_world_in_pixels() {
    let px = IpsConfig::default();
    let thesis = IpsConfig::thesis().scaled(360.0);
    assert_eq!(px.bounds, Rect::new(-640.0, -360.0, 640.0, 360.0));
    assert!(
        (px.bounds.size() - thesis.bounds.size())
            .abs()
            .max_element()
            < 1e-3
    );
    assert_eq!(px.cell_size, 15.0);
    assert!(
        (thesis.cell_size - 15.0).abs() < 1e-4,
        "the thesis's 15 px cell"
    );
    assert_eq!(IpsPlugin::default().config, px);
}
