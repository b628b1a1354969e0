//! Bounds that follow the game, and systems that never die at an edge.

use super::*;
use bevy_ips::config::BoundsFollow;

/// Rain over the thesis world, in an app whose bounds follow a "camera" entity.
fn scrolling(edge: EdgeBehavior) -> (App, Entity) {
    let mut app = app(5);
    let camera = app
        .world_mut()
        .spawn((
            BoundsFollow::new(THESIS_BOUNDS.half_size()),
            Transform::default(),
            GlobalTransform::default(),
        ))
        .id();
    let mut rain = presets::thesis::rain(THESIS_BOUNDS).with_edge(edge);
    rain.template.lifetime = UniformF32::constant(100.0);
    rain.spawn_in(app.world_mut());
    (app, camera)
}

fn move_camera(app: &mut App, camera: Entity, to: Vec2) {
    let t = Transform::from_translation(to.extend(0.0));
    let mut e = app.world_mut().entity_mut(camera);
    e.insert((t, GlobalTransform::from(t)));
}

#[test]
fn the_bounds_follow_the_entity_and_particles_left_behind_die() {
    let (mut app, camera) = scrolling(EdgeBehavior::Die);
    tick(&mut app, 120);
    let alive = pool(&app, "rain").len();
    assert!(alive > 100);
    assert_eq!(app.world().resource::<IpsConfig>().bounds, THESIS_BOUNDS);
    // The camera scrolls a whole screen to the right: the old rain is left outside and dies.
    move_camera(&mut app, camera, Vec2::new(4.0, 0.0));
    tick(&mut app, 1);
    let bounds = app.world().resource::<IpsConfig>().bounds;
    assert_eq!(bounds.center(), Vec2::new(4.0, 0.0));
    assert!((bounds.size() - THESIS_BOUNDS.size()).abs().max_element() < 1e-5);
    let rain = pool(&app, "rain");
    assert!(rain.len() < alive / 10, "{} of {alive} left", rain.len());
    assert!(rain.positions().iter().all(|p| bounds.contains(*p)));
    assert_eq!(
        app.world().resource::<ParticleGrid>().geometry().origin,
        bounds.min
    );
}

#[test]
fn a_keep_system_lives_on_outside_the_bounds() {
    let (mut app, camera) = scrolling(EdgeBehavior::Keep);
    tick(&mut app, 120);
    let alive = pool(&app, "rain").len();
    move_camera(&mut app, camera, Vec2::new(4.0, 0.0));
    tick(&mut app, 1);
    let rain = pool(&app, "rain");
    assert!(rain.len() >= alive, "none died at the edge");
    let bounds = app.world().resource::<IpsConfig>().bounds;
    assert!(rain.positions().iter().any(|p| !bounds.contains(*p)));
    assert_eq!(rain.counters().died_of(DeathCause::Bounds), 0);
}

#[test]
fn a_region_without_area_is_refused_and_the_bounds_stay() {
    let (mut app, camera) = scrolling(EdgeBehavior::Die);
    app.world_mut()
        .entity_mut(camera)
        .insert(BoundsFollow::new(Vec2::ZERO));
    tick(&mut app, 3);
    assert_eq!(app.world().resource::<IpsConfig>().bounds, THESIS_BOUNDS);
    assert!(!pool(&app, "rain").is_empty());
}
