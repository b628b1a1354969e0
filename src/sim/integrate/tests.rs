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

/// A pool following one anchor that moved by (0.25, −0.125) this tick: four particles linked to
/// it and, with `stray`, one more that is not.
fn anchored_pool(stray: bool) -> ParticlePool {
    use super::super::pool::{NO_ANCHOR, Pose};
    let mut pool = ParticlePool::new(8);
    let e = Entity::PLACEHOLDER;
    let slot = pool.claim_anchor(e, Pose::new(Vec2::ZERO, Vec2::X));
    pool.settle_anchors();
    pool.spawn_with_anchor(slot.unwrap());
    for k in 0..4 {
        let at = Vec2::new(0.1 * k as f32, 0.2);
        pool.spawn(particle(at, Vec2::new(0.3, 0.1), 10.0));
    }
    pool.spawn_with_anchor(NO_ANCHOR);
    if stray {
        pool.spawn(particle(Vec2::new(-1.0, 0.0), Vec2::ZERO, 0.05));
    }
    pool.claim_anchor(e, Pose::new(Vec2::new(0.25, -0.125), Vec2::X));
    pool.settle_anchors();
    pool
}

#[test]
fn a_translation_folded_into_the_step_moves_as_the_carry_pass_does() {
    let mut app = app();
    // The first update has no time step.
    app.update();
    let mut spawn = |name, stray| {
        let system = (ParticleSystem::new(name), anchored_pool(stray));
        app.world_mut().spawn(system).id()
    };
    let (folded, carried) = (spawn("folded", false), spawn("carried", true));
    let all = |app: &App, e| app.world().get::<ParticlePool>(e).unwrap().anchors_all();
    // Every particle follows the anchor in one pool (the shift joins the step); not in the other
    // (the carry pass runs).
    assert_eq!(all(&app, folded), Some(0));
    assert_eq!(all(&app, carried), None);
    app.update();
    let [a, b] = [folded, carried].map(|e| app.world().get::<ParticlePool>(e).unwrap());
    assert_eq!((a.len(), b.len()), (4, 4), "the stray died of age");
    for i in 0..4 {
        let want = Vec2::new(0.1 * i as f32 + 0.25 + 0.03, 0.2 - 0.125 + 0.01);
        let (p, q) = (a.positions()[i], b.positions()[i]);
        assert!(
            p.distance(want) < 1e-6 && q.distance(want) < 1e-6,
            "{p} {q} {want}"
        );
    }
    // With the stray gone, the next tick finds every link one again.
    let mut pool = app.world_mut().get_mut::<ParticlePool>(carried).unwrap();
    let still = super::super::pool::Pose::new(Vec2::new(0.25, -0.125), Vec2::X);
    pool.claim_anchor(Entity::PLACEHOLDER, still);
    pool.settle_anchors();
    assert_eq!(pool.anchors_all(), Some(0));
}
