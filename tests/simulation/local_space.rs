//! Local simulation space: particles that move with the emitter that spawned them, seen from
//! it exactly as a still emitter's are, each with its own emitter, and still met by the
//! reactions at their world positions.

use bevy_ips::{Execution, IpsSchedule, IpsSystems};

use super::*;

/// An app with one system `e` (no gravity, long lives) fed by `emitters`, in a 4000 × 2000 world.
fn app_of(emitters: Vec<(Emitter, Transform)>) -> App {
    let mut app = app_with(IpsConfig {
        bounds: Rect::from_center_size(Vec2::ZERO, Vec2::new(4000.0, 2000.0)),
        cell_size: 50.0,
        ..IpsConfig::thesis()
    });
    let mut p = Preset::new("e", 10_000);
    p.template = ParticleTemplate {
        velocity_x: UniformF32::new(-60.0, 60.0),
        velocity_y: UniformF32::new(20.0, 90.0),
        size: UniformF32::constant(1.0),
        lifetime: UniformF32::constant(1000.0),
        ..default()
    };
    let system = p.spawn_in(app.world_mut());
    for (emitter, at) in emitters {
        app.world_mut().spawn((emitter, at, EmitsInto(system)));
    }
    app
}

fn local_emitter() -> Emitter {
    let shape = EmitterShape::Rect {
        half_extents: Vec2::new(30.0, 8.0),
    };
    Emitter::new(shape, 300.0).in_space(SimulationSpace::Local)
}

/// The anchor's pose at time `t`: far from the origin, moving and (when `turning`) turning.
fn pose_at(t: f32, turning: bool) -> Transform {
    let at = Transform::from_xyz(
        300.0 * (1.3 * t).sin() + 200.0,
        150.0 * (0.9 * t).cos(),
        0.0,
    );
    match turning {
        true => at.with_rotation(Quat::from_rotation_z(0.8 * t + 0.3 * (2.0 * t).sin())),
        false => at,
    }
}

/// Moves every emitter along [`pose_at`] before emission, as a game's fixed-step code would.
fn steer(turning: bool) -> impl FnMut(Query<&mut Transform, With<Emitter>>, Res<Time>) {
    move |mut q, time| {
        for mut t in &mut q {
            *t = pose_at(time.elapsed_secs(), turning);
        }
    }
}

/// By serial: each particle's position and velocity as the anchor sees them, and its distance
/// from the world's origin.
fn seen_from_anchor(app: &App, anchor: &Transform) -> Vec<(u32, Vec2, Vec2, f32)> {
    let p = pool(app, "e");
    let back = Vec2::from_angle(-anchor.rotation.to_euler(EulerRot::XYZ).2);
    let mut out: Vec<_> = (0..p.len())
        .map(|i| {
            let at = p
                .local_position(i)
                .expect("every particle moves with its anchor");
            let world = p.positions()[i];
            let from_pose = back.rotate(world - anchor.translation.truncate());
            assert!((at - from_pose).length() < 1e-2, "{at} vs {from_pose}");
            (
                p.ids()[i],
                at,
                back.rotate(p.velocities()[i]),
                world.length(),
            )
        })
        .collect();
    out.sort_by_key(|x| x.0);
    out
}

#[test]
fn a_moving_anchors_particles_seen_from_it_are_a_still_anchors() {
    // Turning and moving, and moving only (the carry's shift).
    for turning in [true, false] {
        seen_from_a_moving_anchor(turning);
    }
}

fn seen_from_a_moving_anchor(turning: bool) {
    let mut still = app_of(vec![(local_emitter(), Transform::default())]);
    let mut moving = app_of(vec![(local_emitter(), pose_at(0.0, turning))]);
    moving.add_systems(IpsSchedule, steer(turning).before(IpsSystems::Emit));
    tick(&mut still, 90);
    tick(&mut moving, 90);
    let anchor = *moving
        .world_mut()
        .query_filtered::<&Transform, With<Emitter>>()
        .single(moving.world())
        .unwrap();
    let a = seen_from_anchor(&still, &Transform::default());
    let b = seen_from_anchor(&moving, &anchor);
    assert_eq!(a.len(), 450);
    assert_eq!(a.len(), b.len());
    // Relative to the world coordinates the particles are stored in (f32 keeps about seven
    // digits of them): the anchor is up to ~500 px from the origin, its particles ~150 px from it.
    let mut worst = 0.0f32;
    for ((ia, pa, va, _), (ib, pb, vb, world)) in a.iter().zip(&b) {
        assert_eq!(ia, ib);
        let scale = world.max(pa.length()).max(1.0);
        worst = worst.max((*pa - *pb).length() / scale);
        assert!(
            (*pa - *pb).length() <= 1e-5 * scale,
            "{ia}: {pa} still, {pb} seen moving"
        );
        let speed = va.length().max(1.0);
        assert!(
            (*va - *vb).length() <= 1e-5 * speed,
            "{ia}: {va} still, {vb} seen moving"
        );
    }
    println!("turning {turning}: worst relative difference {worst:e}");
    assert!(worst > 0.0, "the runs differ at all (the anchor moved)");
}

#[test]
fn each_emitter_carries_its_own_particles() {
    // Torches feeding one system, all running right: two (a pass per moving anchor) and ten
    // (a look-up per particle).
    for n in [2, 10] {
        let at = |k: usize| Transform::from_xyz(-1200.0 + 220.0 * k as f32, 0.0, 0.0);
        let mut app = app_of((0..n).map(|k| (local_emitter(), at(k))).collect());
        app.add_systems(
            IpsSchedule,
            (|mut q: Query<&mut Transform, With<Emitter>>, time: Res<Time>| {
                for mut t in &mut q {
                    t.translation.x += 600.0 * time.delta_secs();
                }
            })
            .before(IpsSystems::Emit),
        );
        tick(&mut app, 60);
        let xs = app
            .world_mut()
            .query_filtered::<&Transform, With<Emitter>>()
            .iter(app.world())
            .map(|t| t.translation.x)
            .collect::<Vec<_>>();
        let p = pool(&app, "e");
        assert_eq!(p.anchored(), p.len());
        // Every particle is within its reach (60 px/s for at most 1 s, plus the shape) of its
        // emitter, 600 px from where it started, and each emitter has as many.
        let near = |x: f32| {
            (0..p.len())
                .filter(|&i| (p.positions()[i].x - x).abs() < 100.0)
                .count()
        };
        let counts: Vec<usize> = xs.iter().map(|&x| near(x)).collect();
        assert_eq!(
            counts.iter().sum::<usize>(),
            p.len(),
            "{n} torches: {counts:?}"
        );
        assert!(
            counts.iter().all(|&c| c == counts[0]),
            "{n} torches: {counts:?}"
        );
    }
}

#[test]
fn a_despawned_anchor_leaves_its_particles_in_the_world() {
    let mut app = app_of(vec![(local_emitter(), Transform::default())]);
    tick(&mut app, 30);
    let emitter = app
        .world_mut()
        .query_filtered::<Entity, With<Emitter>>()
        .single(app.world())
        .unwrap();
    app.world_mut().despawn(emitter);
    tick(&mut app, 1);
    let before: Vec<(u32, Vec2, Vec2)> = {
        let p = pool(&app, "e");
        (0..p.len())
            .map(|i| (p.ids()[i], p.positions()[i], p.velocities()[i]))
            .collect()
    };
    assert_eq!(
        pool(&app, "e").anchored(),
        0,
        "no particle follows a gone emitter"
    );
    tick(&mut app, 1);
    let p = pool(&app, "e");
    let dt = DEFAULT_TIMESTEP as f32;
    for (id, at, v) in before {
        let i = p.ids().iter().position(|&x| x == id).unwrap();
        assert!(
            (p.positions()[i] - (at + v * dt)).length() < 1e-3,
            "{id} goes its own way"
        );
    }
}

/// `fire_and_rain` with its fire emitters in local space, steered along [`fire_path`].
fn local_fire_and_rain(method: DetectionMethod, exec: Execution) -> (u64, u64, usize) {
    let mut spec = bevy_ips::scenes::scene("fire_and_rain", SceneParams::default()).unwrap();
    for s in &mut spec.systems {
        if s.system.name == "fire"
            && let Some((e, _)) = &mut s.emitter
        {
            e.space = SimulationSpace::Local;
        }
    }
    let mut app = app_with(spec.config(IpsConfig {
        seed: 11,
        method,
        ..IpsConfig::thesis()
    }));
    app.insert_resource(exec);
    spec.spawn_in(app.world_mut());
    app.add_systems(IpsSchedule, fire_path.before(IpsSystems::Emit));
    tick(&mut app, 300);
    let fire = pool(&app, "fire");
    let doused = fire.counters().died_of(DeathCause::Reaction);
    let anchored = fire.anchored();
    (state_hash(app.world_mut()), doused, anchored)
}

/// The fire's emitters swing and turn, as a torch in a running player's hand.
fn fire_path(mut q: Query<&mut Transform, With<Emitter>>, time: Res<Time>) {
    let t = time.elapsed_secs();
    for mut tr in &mut q {
        tr.translation.x = 0.8 * (1.7 * t).sin();
        tr.rotation = Quat::from_rotation_z(0.4 * (2.3 * t).sin());
    }
}

#[test]
fn rain_douses_a_local_torch_flame_the_same_on_every_path() {
    let base = local_fire_and_rain(DetectionMethod::Grid, Execution::default());
    assert!(
        base.1 > 20,
        "the rain douses the moving flame: {} doused",
        base.1
    );
    assert!(
        base.2 > 100,
        "the flames follow the torch: {} anchored",
        base.2
    );
    for (method, exec, what) in other_paths() {
        assert_eq!(local_fire_and_rain(method, exec), base, "{what}");
    }
}
