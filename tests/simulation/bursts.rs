//! Spawning from gameplay: bursts by command and one-shot emitters, deterministic under the seed.

use super::*;
use bevy_ips::sim::{BurstQueue, OneShot};

/// A headless app with one system "sparks" (no emitter, no forces) of long-lived particles.
fn sparks_app(seed: u64) -> App {
    let mut app = app(seed);
    let mut p = Preset::new("sparks", 1000);
    p.template.lifetime = UniformF32::constant(100.0);
    p.template.velocity_x = UniformF32::new(-0.1, 0.1);
    p.template.velocity_y = UniformF32::new(-0.1, 0.1);
    p.emitter = None;
    p.spawn_in(app.world_mut());
    tick(&mut app, 1);
    app
}

/// Queues bursts through `Commands`, as a gameplay system would.
fn queue(app: &mut App, bursts: Vec<IpsBurst>) {
    let world = app.world_mut();
    let mut commands = world.commands();
    for b in bursts {
        commands.ips_burst_with(b);
    }
    world.flush();
}

#[test]
fn a_burst_emits_its_particles_at_the_point_on_the_next_tick() {
    let mut app = sparks_app(1);
    let at = Vec2::new(0.5, -0.25);
    app.world_mut().commands().ips_burst("sparks", at, 30);
    app.world_mut().flush();
    tick(&mut app, 1);
    let sparks = pool(&app, "sparks");
    assert_eq!(sparks.len(), 30);
    for p in sparks.positions() {
        // One tick of motion at most 0.1·√2 units a second.
        assert!(p.distance(at) < 0.01, "{p:?}");
    }
    tick(&mut app, 5);
    assert_eq!(pool(&app, "sparks").len(), 30, "a burst emits once");
}

#[test]
fn a_burst_inherits_its_velocity() {
    let mut app = sparks_app(2);
    let v = Vec2::new(2.0, -1.0);
    queue(
        &mut app,
        vec![IpsBurst::new("sparks", Vec2::ZERO, 400).with_velocity(v)],
    );
    tick(&mut app, 1);
    let sparks = pool(&app, "sparks");
    let mean = sparks.velocities().iter().copied().sum::<Vec2>() / sparks.len() as f32;
    // The template's own velocities are uniform in ±0.1 (mean 0, sd 0.058; of 400, 0.003).
    assert!((mean - v).length() < 0.015, "mean velocity {mean:?}");
    for w in sparks.velocities() {
        assert!((*w - v).abs().max_element() <= 0.1 + 1e-5, "{w:?}");
    }
}

#[test]
fn bursts_do_not_depend_on_the_order_they_were_queued_in() {
    let bursts = vec![
        IpsBurst::new("sparks", Vec2::new(-0.5, 0.0), 40),
        IpsBurst::new("sparks", Vec2::new(0.5, 0.0), 25).with_velocity(Vec2::X),
        IpsBurst::new("sparks", Vec2::new(0.0, 0.5), 10),
    ];
    let run = |order: Vec<IpsBurst>, seed: u64| {
        let mut app = sparks_app(seed);
        queue(&mut app, order);
        tick(&mut app, 10);
        state_hash(app.world_mut())
    };
    let forward = run(bursts.clone(), 7);
    let mut reversed = bursts.clone();
    reversed.reverse();
    assert_eq!(forward, run(reversed, 7));
    assert_eq!(
        forward,
        run(bursts.clone(), 7),
        "the same seed, the same state"
    );
    assert_ne!(forward, run(bursts, 8), "another seed, another state");
}

#[test]
fn bad_bursts_are_refused_with_the_field_and_emit_nothing() {
    let mut queue = BurstQueue::default();
    let err = queue
        .push(IpsBurst::new("sparks", Vec2::new(f32::NAN, 0.0), 5))
        .unwrap_err();
    assert!(err.to_string().contains("IpsBurst::position"), "{err}");
    let err = queue
        .push(IpsBurst::new("sparks", Vec2::ZERO, 5).with_velocity(Vec2::INFINITY))
        .unwrap_err();
    assert!(err.to_string().contains("IpsBurst::velocity"), "{err}");
    assert!(queue.pending().is_empty());
    // Through commands: logged, nothing spawned, and an unknown system is no panic either.
    let mut app = sparks_app(3);
    self::queue(
        &mut app,
        vec![
            IpsBurst::new("sparks", Vec2::splat(f32::NAN), 5),
            IpsBurst::new("no such system", Vec2::ZERO, 5),
        ],
    );
    tick(&mut app, 2);
    assert!(pool(&app, "sparks").is_empty());
}

#[test]
fn a_full_pool_takes_what_fits_and_counts_the_rest_as_dropped() {
    let mut app = sparks_app(4);
    queue(&mut app, vec![IpsBurst::new("sparks", Vec2::ZERO, 1500)]);
    tick(&mut app, 1);
    let sparks = pool(&app, "sparks");
    assert_eq!(sparks.len(), 1000);
    assert_eq!(sparks.counters().dropped, 500);
}

#[test]
fn a_one_shot_emitter_emits_once_and_despawns() {
    let mut app = sparks_app(5);
    let system = {
        let reg = app.world().resource::<ParticleSystemRegistry>();
        reg.entity(reg.index_of("sparks").unwrap())
    };
    let spread = Vec2::splat(0.05);
    let spawn = |app: &mut App, at: Vec2| {
        app.world_mut()
            .spawn((
                Emitter::one_shot(EmitterShape::Point { spread }, 20),
                EmitsInto(system),
                Transform::from_translation(at.extend(0.0)),
            ))
            .id()
    };
    let first = spawn(&mut app, Vec2::ZERO);
    tick(&mut app, 1);
    assert_eq!(pool(&app, "sparks").len(), 20);
    tick(&mut app, 1);
    assert!(
        app.world().get_entity(first).is_err(),
        "despawned when done"
    );
    assert_eq!(pool(&app, "sparks").len(), 20);
    // A second one-shot at the same place a tick later does not repeat the first's pattern.
    let offsets =
        |app: &App, from: usize| -> Vec<Vec2> { pool(app, "sparks").positions()[from..].to_vec() };
    let before = offsets(&app, 0);
    spawn(&mut app, Vec2::ZERO);
    tick(&mut app, 1);
    let after = offsets(&app, 20);
    assert_eq!(after.len(), 20);
    assert_ne!(before, after);
    let q = app
        .world_mut()
        .query_filtered::<Entity, With<OneShot>>()
        .iter(app.world())
        .count();
    assert_eq!(q, 0);
}
