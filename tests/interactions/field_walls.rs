//! Fields with game entities, rules and forces: a roof collider keeps the heat under it, a
//! field rule fires at its rate times its curve at the value, and a field pushes a system down
//! its gradient.

use super::*;
use bevy_ips::fields::{AirSpec, FieldEdges, FieldSource, FieldSpec, Fields};
use bevy_ips::rules::RateCurve;
use bevy_ips::rules::colliders::IpsCollider;
use bevy_ips::sim::{ParticlePool, Preset};

/// The share of the heat below `y` after 5 s of a heater at (0, −0.7) under a roof at y = 0
/// (when `roof`), the heat lifting the air; and how many cells the roof walls off.
fn heat_below(roof: bool, y: f32) -> (f64, usize) {
    let mut app = app_with(IpsConfig {
        seed: 1,
        ..IpsConfig::thesis()
    });
    let heat = FieldSpec::new("heat")
        .with_conductivity(0.002)
        .with_edges(FieldEdges::Closed)
        .blocked_by("roof");
    let mut fields = app.world_mut().resource_mut::<Fields>();
    fields.add(heat).unwrap();
    fields
        .set_air(AirSpec::still().lifted_by("heat", 0.5, 1.0))
        .unwrap();
    let heater = Transform::from_xyz(0.0, -0.7, 0.0);
    app.world_mut()
        .spawn((FieldSource::new("heat", 1.0), heater));
    if roof {
        let shape = IpsCollider::rect("roof", Vec2::new(1.2, 0.02));
        app.world_mut().spawn((shape, Transform::default()));
    }
    tick(&mut app, 300);
    let heat = app.world().resource::<Fields>().get("heat").unwrap();
    let g = *heat.geometry();
    let cols = g.cols as usize;
    let area = (g.cell_size * g.cell_height) as f64;
    let below: f64 = heat
        .values()
        .iter()
        .enumerate()
        .filter(|(i, _)| g.origin.y + ((i / cols) as f32 + 0.5) * g.cell_height < y)
        .map(|(_, &v)| v as f64 * area)
        .sum();
    let walls = heat.walls().iter().filter(|w| **w).count();
    (below / heat.total(), walls)
}

#[test]
fn a_roof_collider_keeps_the_heat_under_it() {
    let (open, no_walls) = heat_below(false, -0.05);
    let (roofed, walls) = heat_below(true, -0.05);
    println!("heat below the roof: open {open:.3}, roofed {roofed:.3} ({walls} wall cells)");
    assert_eq!(no_walls, 0);
    assert!(walls > 0, "the roof walls off cells");
    assert!(roofed > 0.97, "the roof keeps the heat under it: {roofed}");
    assert!(open < roofed - 0.2, "without it the heat rises: {open}");
}

#[test]
fn a_field_rule_fires_at_its_rate_times_the_curve_at_the_value() {
    // Left half at 5, right half at 15; the curve's factor is 0.5 and 1.5 there.
    let mut app = app_with(IpsConfig {
        seed: 3,
        ..IpsConfig::thesis()
    });
    let mut fields = app.world_mut().resource_mut::<Fields>();
    fields.add(FieldSpec::new("heat")).unwrap();
    let heat = fields.get_mut("heat").unwrap();
    let cols = heat.geometry().cols as usize;
    for (i, v) in heat.values_mut().iter_mut().enumerate() {
        *v = if i % cols >= cols / 2 { 15.0 } else { 5.0 };
    }
    let curve = RateCurve::new([(0.0, 0.0), (10.0, 1.0), (20.0, 2.0)]).unwrap();
    let per_second = 6.0;
    let rule =
        ReactionRule::when_field_above("melt", "snow", "heat", 0.0, per_second, Outcome::Die)
            .with_rate_by_value(curve);
    app.world_mut()
        .resource_mut::<bevy_ips::rules::ReactionRules>()
        .add(rule);
    let n = 4000;
    let e = Preset::new("snow", 2 * n).spawn_in(app.world_mut());
    let mut pool = app.world_mut().get_mut::<ParticlePool>(e).unwrap();
    for i in 0..n {
        let y = -0.9 + 1.8 * (i as f32 / n as f32);
        pool.spawn(still(Vec2::new(-1.0, y), 0.01));
        pool.spawn(still(Vec2::new(1.0, y), 0.01));
    }
    tick(&mut app, 1);
    let pool = app.world().get::<ParticlePool>(e).unwrap();
    let left = pool.positions().iter().filter(|p| p.x < 0.0).count();
    let right = pool.len() - left;
    let dt = 1.0 / 60.0f64;
    for (alive, factor) in [(left, 0.5), (right, 1.5)] {
        let p = 1.0 - (-(per_second as f64) * factor * dt).exp();
        let fired = (n - alive) as f64;
        let (mean, sd) = (n as f64 * p, (n as f64 * p * (1.0 - p)).sqrt());
        println!("factor {factor}: {fired} fired, expected {mean:.1} ± {sd:.1}");
        assert!(
            (fired - mean).abs() < 4.0 * sd,
            "factor {factor}: {fired} against {mean}"
        );
    }
}

#[test]
fn a_system_is_pushed_down_a_field_s_gradient() {
    use bevy_ips::sim::Particle;
    let mut app = app_with(IpsConfig {
        seed: 1,
        ..IpsConfig::thesis()
    });
    let mut fields = app.world_mut().resource_mut::<Fields>();
    fields.add(FieldSpec::new("gas")).unwrap();
    // A ramp of 10 a unit to the right.
    let gas = fields.get_mut("gas").unwrap();
    let g = *gas.geometry();
    let cols = g.cols as usize;
    for (i, v) in gas.values_mut().iter_mut().enumerate() {
        *v = 10.0 * (g.origin.x + ((i % cols) as f32 + 0.5) * g.cell_size);
    }
    let pushed = Preset::new("spark", 10)
        .pushed_by("gas", 0.5)
        .spawn_in(app.world_mut());
    let still_one = Preset::new("stone", 10).spawn_in(app.world_mut());
    for e in [pushed, still_one] {
        let mut pool = app.world_mut().get_mut::<ParticlePool>(e).unwrap();
        pool.spawn(Particle {
            life: 10.0,
            lifetime: 10.0,
            ..still(Vec2::new(1.0, 0.0), 0.01)
        });
    }
    tick(&mut app, 30);
    // Half a second at −0.5 · 10 = −5 units a second².
    let v = app
        .world()
        .get::<ParticlePool>(pushed)
        .unwrap()
        .velocities()[0];
    assert!((v.x + 2.5).abs() < 1e-3 && v.y.abs() < 1e-6, "pushed: {v}");
    let v = app
        .world()
        .get::<ParticlePool>(still_one)
        .unwrap()
        .velocities()[0];
    assert_eq!(v, Vec2::ZERO, "a system the field does not push stays");
}
