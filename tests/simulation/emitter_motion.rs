//! Emitters that move: the rotation turns the shape and the velocities, a share of the
//! emitter's velocity passes on (the same at any tick rate), emission by distance leaves an even
//! line, and the new shapes and directions put particles where they say.

use bevy_ips::IpsSystems;

use super::*;

/// An app with one system `e` fed by `emitter` at `transform`, at `hz` ticks a second, in a
/// 4000 × 1000 world with no gravity.
fn moving_app(emitter: Emitter, transform: Transform, hz: f64) -> App {
    let mut app = app_with(IpsConfig {
        bounds: Rect::from_center_size(Vec2::ZERO, Vec2::new(4000.0, 1000.0)),
        cell_size: 50.0,
        timestep: Some(1.0 / hz),
        ..IpsConfig::thesis()
    });
    app.insert_resource(Time::<Fixed>::from_hz(hz));
    let mut p = Preset::new("e", 10_000);
    p.template.lifetime = UniformF32::constant(1000.0);
    p.template.size = UniformF32::constant(1.0);
    let system = p.spawn_in(app.world_mut());
    app.world_mut()
        .spawn((emitter, transform, EmitsInto(system)));
    app
}

/// Each particle's (id, position, velocity), by id.
fn particles(app: &App) -> Vec<(u32, Vec2, Vec2)> {
    let p = pool(app, "e");
    let mut out: Vec<_> = (0..p.len())
        .map(|i| (p.ids()[i], p.positions()[i], p.velocities()[i]))
        .collect();
    out.sort_by_key(|x| x.0);
    out
}

fn close(a: Vec2, b: Vec2) -> bool {
    (a - b).length() <= 1e-5 * (1.0 + a.length().max(b.length()))
}

#[test]
fn a_turned_emitter_turns_its_shape_and_its_velocities() {
    let template = ParticleTemplate {
        velocity_x: UniformF32::new(50.0, 100.0),
        velocity_y: UniformF32::new(0.0, 10.0),
        lifetime: UniformF32::constant(1000.0),
        ..default()
    };
    let shape = EmitterShape::Rect {
        half_extents: Vec2::new(20.0, 5.0),
    };
    let emitter = Emitter::new(shape, 600.0).with_template(template);
    let angle = 0.7;
    let mut still = moving_app(emitter.clone(), Transform::default(), 60.0);
    let turned_at = Transform::from_rotation(Quat::from_rotation_z(angle));
    let mut turned = moving_app(emitter, turned_at, 60.0);
    tick(&mut still, 5);
    tick(&mut turned, 5);
    let (a, b) = (particles(&still), particles(&turned));
    assert_eq!(a.len(), 50);
    assert_eq!(a.len(), b.len());
    let r = Vec2::from_angle(angle);
    for ((ia, pa, va), (ib, pb, vb)) in a.iter().zip(&b) {
        assert_eq!(ia, ib);
        assert!(close(r.rotate(*pa), *pb), "{ia}: {pa} turned is not {pb}");
        assert!(close(r.rotate(*va), *vb), "{ia}: {va} turned is not {vb}");
    }
}

/// Moves the emitters `speed` along x each tick from x = `start`.
fn drive(speed: f32, start: f32) -> impl FnMut(Query<&mut Transform, With<Emitter>>, Res<Time>) {
    move |mut q, time| {
        for mut t in &mut q {
            t.translation.x = t.translation.x.max(start) + speed * time.delta_secs();
        }
    }
}

#[test]
fn particles_inherit_a_share_of_the_emitters_velocity_at_any_tick_rate() {
    let v = 300.0;
    for hz in [30.0, 60.0, 120.0] {
        let shape = EmitterShape::Point { spread: Vec2::ZERO };
        let mut emitter = Emitter::new(shape, 120.0).inheriting(0.5);
        // Off for the first tick, which finds where it is (a motion needs two places); an
        // emitter that is off still follows its place.
        emitter.enabled = false;
        let mut app = moving_app(emitter, Transform::from_xyz(-1000.0, 0.0, 0.0), hz);
        app.add_systems(
            bevy_ips::IpsSchedule,
            drive(v, -1000.0).before(IpsSystems::Emit),
        );
        tick(&mut app, 1);
        let mut q = app.world_mut().query::<&mut Emitter>();
        q.single_mut(app.world_mut()).unwrap().enabled = true;
        tick(&mut app, (hz * 0.5) as u64);
        let all = particles(&app);
        assert!(all.len() >= 55, "{hz} Hz: {} particles", all.len());
        for (id, _, vel) in &all {
            let want = Vec2::new(0.5 * v, 0.0);
            assert!(
                close(*vel, want),
                "{hz} Hz: particle {id} moves {vel}, not {want}"
            );
        }
    }
}

#[test]
fn a_fast_emitter_by_distance_leaves_an_even_line() {
    // 2,000 px/s, a particle each 10 px: 33 px a tick at 60 Hz.
    let shape = EmitterShape::Point { spread: Vec2::ZERO };
    let emitter = Emitter::new(shape, 0.0).per_distance(0.1);
    let mut app = moving_app(emitter, Transform::from_xyz(-1500.0, 0.0, 0.0), 60.0);
    app.add_systems(
        bevy_ips::IpsSchedule,
        drive(2000.0, -1500.0).before(IpsSystems::Emit),
    );
    tick(&mut app, 60);
    let mut xs: Vec<f32> = particles(&app).iter().map(|p| p.1.x).collect();
    xs.sort_by(f32::total_cmp);
    // 59 ticks of motion (the first only finds the place): 1,967 px.
    assert!((195..=197).contains(&xs.len()), "{} particles", xs.len());
    let gaps: Vec<f32> = xs.windows(2).map(|w| w[1] - w[0]).collect();
    let widest = gaps.iter().copied().fold(0.0, f32::max);
    let narrowest = gaps.iter().copied().fold(f32::INFINITY, f32::min);
    assert!(
        widest <= 15.0,
        "a gap of {widest} px (want at most 1.5 × 10)"
    );
    assert!(
        (9.9..=10.1).contains(&widest) && (9.9..=10.1).contains(&narrowest),
        "gaps from {narrowest} to {widest} px: not one every 10 px"
    );
}

#[test]
fn a_ring_bursting_outward_sends_each_particle_away_from_its_centre() {
    let template = ParticleTemplate {
        velocity_x: UniformF32::constant(30.0),
        velocity_y: UniformF32::constant(40.0),
        lifetime: UniformF32::constant(1000.0),
        ..default()
    };
    let shape = EmitterShape::Ring { radius: 25.0 };
    let mut emitter = Emitter::once(shape, 400).with_template(template);
    emitter.direction = EmitDirection::Outward;
    let mut app = moving_app(emitter, Transform::default(), 60.0);
    tick(&mut app, 1);
    let all = particles(&app);
    assert_eq!(all.len(), 400);
    for (id, p, v) in &all {
        // Speed 50 (the template's), along the radius.
        assert!(
            (v.length() - 50.0).abs() < 1e-3,
            "{id}: speed {}",
            v.length()
        );
        assert!(
            v.normalize().dot(p.normalize()) > 0.9999,
            "{id}: {v} at {p}"
        );
    }
}

#[test]
fn bad_motion_settings_are_refused_by_name() {
    let point = EmitterShape::Point { spread: Vec2::ZERO };
    let e = Emitter::new(point, 1.0)
        .per_distance(-1.0)
        .validate()
        .unwrap_err();
    assert!(e.to_string().contains("Emitter::per_distance"), "{e}");
    let e = Emitter::new(point, 1.0)
        .inheriting(f32::NAN)
        .validate()
        .unwrap_err();
    assert!(e.to_string().contains("Emitter::inherit_velocity"), "{e}");
    let arc = EmitterShape::Arc {
        radius: 1.0,
        start: 0.0,
        sweep: 7.0,
    };
    let e = Emitter::try_new(arc, 1.0).unwrap_err();
    assert!(e.to_string().contains("EmitterShape::Arc::sweep"), "{e}");
}
