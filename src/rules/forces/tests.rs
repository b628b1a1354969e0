//! The force pass in a small app: pairs push apart equal and opposite, the pool's order does not
//! change the result, bad numbers are refused by name, grains pile.

use core::time::Duration;

use bevy::prelude::*;

use super::{ForceRule, ForceRules, ForceSolver, ForceStats};
use crate::config::{DetectionMethod, IpsConfig};
use crate::error::IpsError;
use crate::schedule::{IpsSchedule, IpsTick, SchedulePlugin};
use crate::sim::{EdgeBehavior, Particle, ParticlePool, ParticleSystem, PoolScratch};

fn particle(position: Vec2, velocity: Vec2) -> Particle {
    Particle {
        position,
        velocity,
        size: 4.0,
        life: 100.0,
        lifetime: 100.0,
        color: [255; 4],
    }
}

/// The simulation's own plugins (not the crate's `IpsPlugin`, a layer above this module) at
/// 60 Hz, one tick an update.
fn headless(method: DetectionMethod) -> App {
    use bevy::ecs::schedule::ScheduleLabel;
    let mut app = App::new();
    let schedule = IpsSchedule.intern();
    app.add_plugins((
        bevy::app::TaskPoolPlugin::default(),
        bevy::time::TimePlugin,
        bevy::transform::TransformPlugin,
    ))
    .insert_resource(bevy::time::TimeUpdateStrategy::ManualDuration(
        Duration::from_secs_f64(1.0 / 60.0),
    ))
    .insert_resource(Time::<Fixed>::from_hz(60.0))
    .insert_resource(IpsConfig::default())
    .insert_resource(method)
    .add_plugins((
        SchedulePlugin {
            runner: FixedUpdate.intern(),
        },
        crate::fields::FieldsPlugin { schedule },
        crate::sim::SimPlugin { schedule },
        crate::detect::DetectPlugin { schedule },
        crate::rules::RulesPlugin { schedule },
    ));
    app.finish();
    app
}

/// Updates `app` until it has run `ticks` ticks.
fn run_ticks(app: &mut App, ticks: u64) {
    for _ in 0..10 * ticks + 10 {
        if app.world().resource::<IpsTick>().0 >= ticks {
            return;
        }
        app.update();
    }
    panic!("no {ticks} ticks");
}

/// An app at 60 Hz with `rule` on system "a", its particles at `at`.
fn app_with(rule: ForceRule, at: &[(Vec2, Vec2)], method: DetectionMethod) -> (App, Entity) {
    let mut app = headless(method);
    app.world_mut()
        .resource_mut::<ForceRules>()
        .add(rule)
        .unwrap();
    let mut pool = ParticlePool::new(at.len().max(1));
    for &(p, v) in at {
        pool.spawn(particle(p, v));
    }
    let e = app
        .world_mut()
        .spawn((ParticleSystem::new("a"), pool, EdgeBehavior::Keep))
        .id();
    (app, e)
}

fn liquid() -> ForceRule {
    ForceRule::new("water", "a", "a", 8.0)
        .pressure(2.0, 20_000.0, 40_000.0)
        .viscosity(0.5, 0.01)
        .separation(0.2)
}

#[test]
fn two_close_particles_move_apart_equal_and_opposite() {
    let at = [
        (Vec2::new(-1.5, 0.25), Vec2::new(3.0, 0.0)),
        (Vec2::new(1.5, -0.25), Vec2::new(-1.0, 0.5)),
    ];
    // A low rest density: two particles alone are compressed, and push.
    let rule = ForceRule::new("push", "a", "a", 8.0)
        .pressure(0.1, 20_000.0, 40_000.0)
        .separation(0.3)
        .viscosity(0.5, 0.01);
    let (mut app, e) = app_with(rule, &at, DetectionMethod::Grid);
    let momentum = at[0].1 + at[1].1;
    run_ticks(&mut app, 1);
    let pool = app.world().get::<ParticlePool>(e).unwrap();
    let (p, v) = (pool.positions(), pool.velocities());
    let (a, b) = if pool.ids()[0] == 0 { (0, 1) } else { (1, 0) };
    let apart = p[a].distance(p[b]);
    assert!(apart > 3.0_f32.hypot(0.5) + 0.5, "pushed apart: {apart}");
    // Free motion would have moved the centre by the mean velocity's step.
    let centre = (at[0].0 + at[1].0 + momentum / 60.0) * 0.5;
    let moved = (p[a] + p[b]) * 0.5;
    assert!(moved.distance(centre) < 1e-4, "{moved} vs {centre}");
    assert!(
        (v[a] + v[b]).distance(momentum) < 1e-3,
        "momentum kept: {} vs {momentum}",
        v[a] + v[b]
    );
    let stats = app.world().resource::<ForceStats>();
    assert_eq!(
        (stats.particles, stats.neighbours),
        (2, 2),
        "each lists the other"
    );
    assert_eq!(stats.neighbours_each(), 1.0);
}

#[test]
fn a_pool_in_another_order_gives_the_same_next_state() {
    let at: Vec<(Vec2, Vec2)> = (0..200)
        .map(|k| {
            let (x, y) = ((k % 20) as f32 * 3.0, (k / 20) as f32 * 3.0);
            (Vec2::new(x, y), Vec2::new((k % 7) as f32, -(k % 5) as f32))
        })
        .collect();
    let run = |reorder: bool, substeps: u32| {
        let (mut app, e) = app_with(liquid(), &at, DetectionMethod::Naive);
        app.insert_resource(ForceSolver {
            substeps,
            ..default()
        });
        if reorder {
            let mut pool = app.world_mut().get_mut::<ParticlePool>(e).unwrap();
            let order: Vec<u32> = (0..pool.len() as u32).rev().collect();
            pool.permute(&order, &mut PoolScratch::default());
        }
        run_ticks(&mut app, 3);
        let pool = app.world().get::<ParticlePool>(e).unwrap();
        let mut state: Vec<(u32, [u32; 4])> = (0..pool.len())
            .map(|i| {
                let (p, v) = (pool.positions()[i], pool.velocities()[i]);
                let bits = [p.x, p.y, v.x, v.y].map(f32::to_bits);
                (pool.ids()[i], bits)
            })
            .collect();
        state.sort_unstable();
        state
    };
    for substeps in [1, 3] {
        assert_eq!(
            run(false, substeps),
            run(true, substeps),
            "{substeps} substeps"
        );
    }
}

/// A particle with no neighbour keeps the tick's velocity whatever the substeps, and falls by
/// `a·dt²/2 · (1 + 1/n)` in `n` of them: the exact step's `a·dt²/2` and the semi-implicit
/// share of each substep.
#[test]
fn substeps_keep_a_lone_particles_velocity_and_fall_by_their_share() {
    let a = Vec2::new(0.0, -800.0);
    let dt = 1.0 / 60.0;
    for n in [1u32, 4] {
        let at = [(Vec2::ZERO, Vec2::new(10.0, 5.0))];
        let (mut app, e) = app_with(liquid(), &at, DetectionMethod::Grid);
        app.world_mut()
            .entity_mut(e)
            .insert(crate::sim::Acceleration(a));
        app.insert_resource(ForceSolver {
            substeps: n,
            ..default()
        });
        run_ticks(&mut app, 1);
        let pool = app.world().get::<ParticlePool>(e).unwrap();
        let (p, v) = (pool.positions()[0], pool.velocities()[0]);
        let fall = 0.5 * a * dt * dt * (1.0 + 1.0 / n as f32);
        let expected = at[0].1 * dt + fall;
        assert!(p.distance(expected) < 1e-4, "{n}: at {p}, not {expected}");
        let v1 = at[0].1 + a * dt;
        assert!(v.distance(v1) < 1e-3, "{n}: {v} vs {v1}");
    }
}

#[test]
fn a_crowded_particle_sums_at_most_the_cap_and_is_counted() {
    let at: Vec<(Vec2, Vec2)> = (0..100)
        .map(|k| {
            (
                Vec2::new((k % 10) as f32 * 0.5, (k / 10) as f32 * 0.5),
                Vec2::ZERO,
            )
        })
        .collect();
    let (mut app, _) = app_with(liquid(), &at, DetectionMethod::Grid);
    app.world_mut().insert_resource(ForceSolver {
        iterations: 1,
        max_neighbours: 16,
        ..default()
    });
    run_ticks(&mut app, 1);
    let stats = app.world().resource::<ForceStats>();
    assert!(stats.capped > 50, "capped: {}", stats.capped);
    assert_eq!(stats.capped_total, stats.capped);
    // A capped particle lists exactly the cap, and none lists more.
    let (listed, capped) = (stats.neighbours, stats.capped);
    assert!(
        listed >= 16 * capped && listed <= 16 * 100,
        "listed: {listed}"
    );
}

#[test]
fn no_force_runs_under_independent() {
    let at = [(Vec2::ZERO, Vec2::ZERO), (Vec2::new(1.0, 0.0), Vec2::ZERO)];
    let (mut app, e) = app_with(liquid(), &at, DetectionMethod::Independent);
    run_ticks(&mut app, 1);
    let pool = app.world().get::<ParticlePool>(e).unwrap();
    assert_eq!(pool.positions()[0].distance(pool.positions()[1]), 1.0);
}

#[test]
fn bad_numbers_are_refused_by_name() {
    let cases = [
        (ForceRule::new("r", "a", "a", 0.0), "ForceRule::radius"),
        (
            ForceRule::new("r", "a", "a", 1.0).separation(1.5),
            "ForceRule::separation",
        ),
        (
            ForceRule::new("r", "a", "a", 1.0).pressure(f32::NAN, 1.0, 1.0),
            "Pressure::rest_density",
        ),
        (
            ForceRule::new("r", "a", "a", 1.0).pressure(1.0, -1.0, 1.0),
            "Pressure::stiffness",
        ),
        (
            ForceRule::new("r", "a", "a", 1.0).viscosity(f32::INFINITY, 0.0),
            "Viscosity::linear",
        ),
        (
            ForceRule::new("r", "a", "a", 1.0).friction(11.0),
            "ForceRule::friction",
        ),
    ];
    for (rule, field) in cases {
        let e = rule.validate().unwrap_err();
        assert!(e.to_string().contains(field), "{e} names {field}");
    }
    let bad = ForceSolver {
        iterations: 0,
        max_neighbours: 32,
        ..default()
    };
    assert!(matches!(bad.validate(), Err(IpsError::NotPositive { .. })));
    for substeps in [0, super::MAX_FORCE_SUBSTEPS + 1] {
        let bad = ForceSolver {
            substeps,
            ..default()
        };
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("ForceSolver::substeps"), "{e}");
        let bad = ForceSolver {
            max_substeps: substeps,
            ..default()
        };
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("ForceSolver::max_substeps"), "{e}");
    }
    assert!(ForceSolver::default().validate().is_ok());
}

#[test]
fn a_grain_resting_on_another_at_a_gentle_offset_stays() {
    let floor = IpsConfig::default().bounds.min.y;
    let at = [
        (Vec2::new(0.0, floor + 3.0), Vec2::ZERO),
        (Vec2::new(1.5, floor + 8.8), Vec2::ZERO),
    ];
    let (mut app, e) = grains(&at, 6.0);
    run_ticks(&mut app, 120);
    let pool = app.world().get::<ParticlePool>(e).unwrap();
    let p = pool.positions();
    let (low, high) = if p[0].y < p[1].y {
        (p[0], p[1])
    } else {
        (p[1], p[0])
    };
    // The lower grain holds on the floor, the upper one on it: neither slides off.
    assert!(
        low.x.abs() < 0.5,
        "the lower grain slid along the floor to {low}"
    );
    assert!(
        (high.x - low.x).abs() < 2.5 && high.y > low.y + 4.0,
        "the upper grain slid off: {low} {high}"
    );
    // At rest, not pressing into what holds them (the exact step left `a dt/2`, 6.7 px/s).
    for v in pool.velocities() {
        assert!(v.length() < 0.05, "a resting grain moves at {v}");
    }
}

/// Sand grains `d` across at `at`, under gravity, stopped by the world's edges.
fn grains(at: &[(Vec2, Vec2)], d: f32) -> (App, Entity) {
    let rule = ForceRule::new("sand", "a", "a", d)
        .separation(0.5)
        .friction(1.0);
    let (mut app, e) = app_with(rule, at, DetectionMethod::Grid);
    app.world_mut().entity_mut(e).insert((
        EdgeBehavior::Stop,
        crate::sim::Acceleration(Vec2::new(0.0, -800.0)),
    ));
    (app, e)
}

/// Grains in a triangle `rows` high on the floor, one diameter (`d`) apart in a hexagonal
/// packing, at rest, under gravity; returns the app and the pool's entity.
fn pile(rows: u32, d: f32) -> (App, Entity) {
    let floor = IpsConfig::default().bounds.min.y;
    let at: Vec<(Vec2, Vec2)> = (0..rows)
        .flat_map(|row| {
            let n = rows - row;
            let y = floor + 0.5 * d + row as f32 * d * 0.866;
            (0..n).map(move |k| {
                let x = (k as f32 - 0.5 * (n - 1) as f32) * d;
                (Vec2::new(x, y), Vec2::ZERO)
            })
        })
        .collect();
    let (mut app, e) = grains(&at, d);
    app.insert_resource(ForceSolver {
        iterations: 4,
        ..default()
    });
    (app, e)
}

/// The highest grain's height above the floor.
fn apex(app: &App, e: Entity) -> f32 {
    let floor = IpsConfig::default().bounds.min.y;
    let pool = app.world().get::<ParticlePool>(e).unwrap();
    pool.positions()
        .iter()
        .map(|p| p.y - floor)
        .fold(0.0, f32::max)
}

#[test]
fn a_pile_of_grains_stands() {
    // A hexagonal heap 30 grains high: each grain sits in the pocket of two below it, so a pile
    // that carries its weight stands. A squeezed one (each relaxation passing the weight one
    // grain down) flows like a liquid: it lost two thirds of its height in a second.
    let (mut app, e) = pile(30, 6.0);
    let before = apex(&app, e);
    run_ticks(&mut app, 60);
    let settled = apex(&app, e);
    assert!(
        settled > 0.9 * before,
        "the pile fell from {before} to {settled}"
    );
    run_ticks(&mut app, 660);
    let after = apex(&app, e);
    assert!(
        after > settled - 3.0,
        "the pile crept down from {settled} to {after} in 10 s"
    );
    let pool = app.world().get::<ParticlePool>(e).unwrap();
    let mean = pool.velocities().iter().map(|v| v.length()).sum::<f32>() / pool.len() as f32;
    assert!(mean < 0.5, "the standing pile's grains move at {mean} px/s");
}
