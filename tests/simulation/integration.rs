//! Integration: motion, drag, edges, deaths by age and bounds, invalid state.

use super::*;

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
    let drag = presets::thesis::fire().drag.unwrap();
    // k = 3 - f: 2 when young, 3 when old.
    assert_eq!(drag.old.lerp(drag.young, 1.0).x, 2.0);
    assert_eq!(drag.old.lerp(drag.young, 0.0).x, 3.0);
    let col = presets::thesis::fire().color_over_life.unwrap();
    let own = Color::srgb(1.0, 0.8, 0.0).to_linear();
    // sRGB green = 0.8 * remaining / lifetime at every age, red 1, blue 0.
    for k in 0..=100 {
        let t = k as f32 / 100.0;
        let c = Srgba::from(col.at(own, t));
        assert!((c.green - 0.8 * (1.0 - t)).abs() < 0.01, "t {t}: {c:?}");
        assert!(
            (c.red - 1.0).abs() < 1e-4 && c.blue.abs() < 1e-4,
            "t {t}: {c:?}"
        );
    }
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
    let scene = bevy_ips::scenes::scene(
        "soup2",
        SceneParams {
            n: 500,
            ..default()
        },
    )
    .unwrap();
    let mut app = app_with(scene.config(IpsConfig::thesis()));
    scene.spawn_in(app.world_mut());
    run_ticks(&mut app, 600, |app| {
        assert_eq!(app.world().resource::<IpsStats>().alive(), 1000);
    });
}

#[test]
fn non_finite_state_is_removed_before_the_grid() {
    let mut app = one_particle_app(still(Vec2::ZERO, 0.01), EdgeBehavior::Bounce, Vec2::ZERO);
    tick(&mut app, 1);
    let e = app.world().resource::<ParticleSystemRegistry>().entity(0);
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
