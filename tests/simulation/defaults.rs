//! What a game gets with no settings: `IpsPlugin::default()` and a preset spawned in code are in
//! pixels for a 1280 × 720 `Camera2d`.

use super::*;
use bevy::time::TimeUpdateStrategy;

#[test]
fn the_default_plugin_and_the_fire_preset_draw_in_a_1280_by_720_view() {
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, IpsPlugin::default()))
        .insert_resource(Time::<Fixed>::from_hz(60.0))
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
            1.0 / 60.0,
        )))
        .add_systems(Startup, |mut commands: Commands| {
            presets::fire().spawn(&mut commands);
        });
    for _ in 0..120 {
        app.update();
    }
    let mut q = app.world_mut().query::<(&ParticleSystem, &ParticlePool)>();
    let (system, pool) = q.single(app.world()).unwrap();
    assert_eq!(system.name, "fire");
    assert!(pool.len() > 500, "{} flames after two seconds", pool.len());
    let view = Rect::new(-640.0, -360.0, 640.0, 360.0);
    let (mut lo, mut hi) = (Vec2::MAX, Vec2::MIN);
    for &p in pool.positions() {
        assert!(view.contains(p), "a flame at {p} is outside the view");
        (lo, hi) = (lo.min(p), hi.max(p));
    }
    let spread = hi - lo;
    assert!(
        spread.min_element() >= 20.0,
        "flames spread over {spread} px"
    );
    let smallest = pool.sizes().iter().copied().fold(f32::MAX, f32::min);
    assert!(smallest >= 2.0, "a flame {smallest} px across");
}
