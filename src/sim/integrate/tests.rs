//! Integration: an update moves, ages and removes particles; bounces stay inside the bounds.

use core::time::Duration;

use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;

use super::integrate_particles;
use crate::config::IpsConfig;
use crate::sim::{
    Acceleration, CellKeying, DeathCause, EdgeBehavior, Particle, ParticlePool, ParticleSystem,
};

/// An app with only time and the integration system, 0.1 s a frame.
fn app() -> App {
    let mut app = App::new();
    app.add_plugins((bevy::app::TaskPoolPlugin::default(), bevy::time::TimePlugin))
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(
            100,
        )))
        .insert_resource(IpsConfig::thesis())
        .init_resource::<CellKeying>()
        .add_systems(Update, integrate_particles);
    app
}

fn particle(position: Vec2, velocity: Vec2, life: f32) -> Particle {
    Particle {
        position,
        velocity,
        size: 0.01,
        life,
        lifetime: life,
        color: [255; 4],
    }
}

#[test]
fn an_update_moves_ages_and_removes_the_dead() {
    let mut app = app();
    let mut pool = ParticlePool::new(8);
    pool.spawn(particle(Vec2::ZERO, Vec2::new(1.0, 0.0), 10.0));
    pool.spawn(particle(Vec2::ZERO, Vec2::ZERO, 0.05));
    pool.spawn(particle(Vec2::new(1.75, 0.0), Vec2::new(1.0, 0.0), 10.0));
    let e = app
        .world_mut()
        .spawn((
            ParticleSystem::new("s"),
            pool,
            Acceleration(Vec2::new(0.0, -2.0)),
        ))
        .id();
    for _ in 0..3 {
        app.update();
    }
    let t = app.world().resource::<Time>().elapsed_secs();
    assert!(t >= 0.1, "time advanced: {t}");
    let pool = app.world().get::<ParticlePool>(e).unwrap();
    assert_eq!(pool.len(), 1, "one died of age, one left the world");
    let c = pool.counters();
    assert_eq!(
        (c.died_of(DeathCause::Age), c.died_of(DeathCause::Bounds)),
        (1, 1)
    );
    // Exact under constant acceleration: x = t, y = -t² (a = -2).
    let p = pool.positions()[0];
    assert!(
        (p.x - t).abs() < 1e-5 && (p.y + t * t).abs() < 1e-5,
        "{p} at {t}"
    );
    assert!((pool.lives()[0] - (10.0 - t)).abs() < 1e-5);
}

#[test]
fn bouncing_particles_stay_inside_the_bounds() {
    let mut app = app();
    let mut pool = ParticlePool::new(64);
    for k in 0..64 {
        let angle = k as f32 * 0.1;
        let v = Vec2::from_angle(angle) * 7.0;
        pool.spawn(particle(Vec2::ZERO, v, 100.0));
    }
    let e = app
        .world_mut()
        .spawn((ParticleSystem::new("s"), pool, EdgeBehavior::Bounce))
        .id();
    let bounds = app.world().resource::<IpsConfig>().bounds;
    for _ in 0..30 {
        app.update();
        let pool = app.world().get::<ParticlePool>(e).unwrap();
        assert_eq!(pool.len(), 64, "nobody dies at a bouncing edge");
        assert!(pool.positions().iter().all(|p| bounds.contains(*p)));
    }
}
