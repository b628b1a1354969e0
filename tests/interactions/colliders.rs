//! Game entities in the chemistry: colliders found exactly (against a naive particle × collider
//! scan), and what their rules do to particles.

use super::*;
use bevy_ips::rules::colliders::{
    ColliderOutcome, ColliderRule, ColliderRules, ColliderShape, IpsCollider, IpsColliderHit,
};
use bevy_ips::testing::run_ticks;

/// The hits read each frame, as a game would.
#[derive(Resource, Default)]
struct Hits(Vec<IpsColliderHit>);

fn listen(mut reader: MessageReader<IpsColliderHit>, mut hits: ResMut<Hits>) {
    hits.0.extend(reader.read().cloned());
}

/// The naive test, written again from the definitions: a disc touches a particle when the
/// centres are at most the radii apart; a rectangle when the particle's centre is at most its
/// radius from the rectangle (in the rectangle's rotated frame).
fn touches(shape: ColliderShape, t: &GlobalTransform, p: Vec2, r: f32) -> bool {
    let (scale, rot, at) = t.to_scale_rotation_translation();
    let d = p - at.truncate();
    match shape {
        ColliderShape::Circle { radius } => {
            let s = radius * scale.x.max(scale.y) + r;
            d.length_squared() <= s * s
        }
        ColliderShape::Rect { half_size } => {
            let x = (rot * Vec3::X).truncate().normalize();
            let local = Vec2::new(d.dot(x), d.dot(x.perp()));
            let out = (local.abs() - half_size * scale.truncate()).max(Vec2::ZERO);
            out.length_squared() <= r * r
        }
    }
}

/// Rain (lots of it, long-lived) and `n` colliders of group "things" scattered over the world.
fn rain_and_colliders(method: DetectionMethod, n: usize, outcome: ColliderOutcome) -> App {
    let mut app = app_with(IpsConfig {
        seed: 9,
        method,
        ..IpsConfig::thesis()
    });
    let mut rain = presets::thesis::rain(THESIS_BOUNDS).with_capacity(6000);
    rain.template.lifetime = UniformF32::constant(100.0);
    if let Some((e, _)) = &mut rain.emitter {
        e.rate = 3000.0;
    }
    rain.spawn_in(app.world_mut());
    let mut rng = stream_rng(3, 4, 5);
    for k in 0..n {
        let at = Vec2::new(rng.random_range(-1.7..1.7), rng.random_range(-0.9..0.9));
        let angle = rng.random_range(0.0..core::f32::consts::TAU);
        let shape = if k % 2 == 0 {
            ColliderShape::Circle {
                radius: rng.random_range(0.01..0.1),
            }
        } else {
            ColliderShape::Rect {
                half_size: Vec2::new(rng.random_range(0.01..0.2), rng.random_range(0.005..0.05)),
            }
        };
        let t =
            Transform::from_translation(at.extend(0.0)).with_rotation(Quat::from_rotation_z(angle));
        app.world_mut().spawn((
            IpsCollider {
                group: "things".into(),
                shape,
            },
            t,
            GlobalTransform::from(t),
        ));
    }
    app.world_mut()
        .resource_mut::<ColliderRules>()
        .add(ColliderRule::new("rain meets things", "rain", "things", outcome).notify())
        .unwrap();
    app.init_resource::<Hits>().add_systems(Update, listen);
    app
}

#[test]
fn collider_contacts_are_the_naive_scans() {
    // Under `independent` no grid is built: the colliders are tested without one.
    for method in [
        DetectionMethod::Grid,
        DetectionMethod::Adaptive,
        DetectionMethod::Probabilistic,
        DetectionMethod::Independent,
    ] {
        let mut app = rain_and_colliders(method, 60, ColliderOutcome::Detect);
        let mut checked = 0;
        run_ticks(&mut app, 150, |app| {
            // Detect changes nothing, so the pool after the tick is the one the rule saw.
            let hits = std::mem::take(&mut app.world_mut().resource_mut::<Hits>().0);
            let mut found: Vec<(Entity, u32, u32)> = hits
                .iter()
                .map(|h| (h.collider, h.position.x.to_bits(), h.position.y.to_bits()))
                .collect();
            let mut q = app
                .world_mut()
                .query::<(Entity, &IpsCollider, &GlobalTransform)>();
            let colliders: Vec<_> = q
                .iter(app.world())
                .map(|(e, c, t)| (e, c.shape, *t))
                .collect();
            let rain = pool(app, "rain");
            let mut naive = Vec::new();
            for (p, s) in rain.positions().iter().zip(rain.sizes()) {
                for (e, shape, t) in &colliders {
                    if touches(*shape, t, *p, 0.5 * s) {
                        naive.push((*e, p.x.to_bits(), p.y.to_bits()));
                    }
                }
            }
            found.sort_unstable();
            naive.sort_unstable();
            assert_eq!(found, naive, "{method:?}");
            checked += naive.len();
            let stats = app.world().resource::<IpsStats>();
            assert_eq!(stats.collider_hits.0 as usize, naive.len());
        });
        assert!(checked > 1000, "{method:?}: {checked} contacts checked");
    }
}

/// Colliders are interactions of their own: with no reaction rule at all they bounce, kill and
/// turn particles the same under every method, `independent` included.
#[test]
fn colliders_without_reaction_rules_act_the_same_under_every_method() {
    let mut seen = Vec::new();
    for method in DetectionMethod::ALL {
        for outcome in [
            ColliderOutcome::Bounce { restitution: 0.5 },
            ColliderOutcome::Die,
        ] {
            let mut app = rain_and_colliders(method, 40, outcome.clone());
            assert!(app.world().resource::<ReactionRules>().rules().is_empty());
            tick(&mut app, 120);
            let hits = app.world().resource::<IpsStats>().collider_hits.1;
            seen.push((method, hits, bevy_ips::sim::state_hash(app.world_mut())));
        }
    }
    assert!(seen.iter().all(|s| s.1 > 100), "{seen:?}");
    for pair in seen.chunks(2) {
        assert_eq!((pair[0].1, pair[0].2), (seen[0].1, seen[0].2), "{seen:?}");
        assert_eq!((pair[1].1, pair[1].2), (seen[1].1, seen[1].2), "{seen:?}");
    }
}

/// A roof over the middle of the world and rain falling on it under `outcome`.
fn roof(outcome: ColliderOutcome) -> App {
    let mut app = app(2);
    let mut rain = presets::thesis::rain(THESIS_BOUNDS);
    rain.template.lifetime = UniformF32::constant(100.0);
    rain.spawn_in(app.world_mut());
    let mut steam = presets::thesis::steam();
    steam.emitter = None;
    steam.spawn_in(app.world_mut());
    let t = Transform::from_xyz(0.0, 0.0, 0.0);
    app.world_mut().spawn((
        IpsCollider::rect("roof", Vec2::new(0.5, 0.02)),
        t,
        GlobalTransform::from(t),
    ));
    app.world_mut()
        .resource_mut::<ColliderRules>()
        .add(ColliderRule::new("rain on roof", "rain", "roof", outcome))
        .unwrap();
    app
}

/// Rain particles under the roof (below it, within its width).
fn sheltered(app: &App) -> usize {
    let rain = pool(app, "rain");
    rain.positions()
        .iter()
        .filter(|p| p.x.abs() < 0.45 && p.y < -0.05)
        .count()
}

#[test]
fn rain_dies_on_a_roof_and_none_falls_under_it() {
    let mut app = roof(ColliderOutcome::Die);
    tick(&mut app, 400);
    let stats = app.world().resource::<IpsStats>();
    assert!(stats.reactions_of("rain on roof") > 100);
    assert_eq!(sheltered(&app), 0);
    let mut open = roof(ColliderOutcome::Detect);
    tick(&mut open, 400);
    assert!(
        sheltered(&open) > 20,
        "without the roof's rule it rains there: {}",
        sheltered(&open)
    );
}

#[test]
fn rain_turns_to_steam_on_a_collider() {
    let mut app = roof(ColliderOutcome::TurnInto("steam".into()));
    tick(&mut app, 300);
    let stats = app.world().resource::<IpsStats>();
    let made = stats.system("steam").unwrap().counters.spawned;
    assert_eq!(made, stats.reactions_of("rain on roof"));
    assert!(made > 50);
}

#[test]
fn rain_stops_on_a_roof() {
    let mut app = roof(ColliderOutcome::Stop);
    tick(&mut app, 300);
    let rain = pool(&app, "rain");
    let resting = rain
        .positions()
        .iter()
        .zip(rain.velocities())
        .filter(|(p, v)| p.x.abs() < 0.5 && p.y.abs() < 0.05 && v.length() < 0.05)
        .count();
    assert!(resting > 20, "{resting} drops at rest on the roof");
    assert_eq!(sheltered(&app), 0);
}

#[test]
fn a_bad_collider_rule_is_refused_by_name() {
    let mut rules = ColliderRules::default();
    let e = rules
        .add(ColliderRule::new(
            "x",
            "rain",
            "roof",
            ColliderOutcome::Bounce { restitution: 1.5 },
        ))
        .unwrap_err();
    assert!(
        e.to_string()
            .contains("ColliderOutcome::Bounce::restitution"),
        "{e}"
    );
    assert!(rules.rules().is_empty());
}

#[test]
fn a_particle_bounces_off_a_floor_keeping_the_restitution() {
    for e in [1.0f32, 0.5] {
        let mut app = app(1);
        let mut ball = Preset::new("ball", 4);
        ball.template.lifetime = UniformF32::constant(100.0);
        ball.spawn_in(app.world_mut());
        let t = Transform::from_xyz(0.0, -0.02, 0.0);
        app.world_mut().spawn((
            IpsCollider::rect("floor", Vec2::new(1.0, 0.02)),
            t,
            GlobalTransform::from(t),
        ));
        let rule = ColliderRule::new(
            "bounce",
            "ball",
            "floor",
            ColliderOutcome::Bounce { restitution: e },
        );
        app.world_mut()
            .resource_mut::<ColliderRules>()
            .add(rule)
            .unwrap();
        tick(&mut app, 1);
        let entity = {
            let reg = app.world().resource::<ParticleSystemRegistry>();
            reg.entity(reg.index_of("ball").unwrap())
        };
        app.world_mut()
            .get_mut::<ParticlePool>(entity)
            .unwrap()
            .spawn(Particle {
                velocity: Vec2::new(0.3, -1.0),
                ..still(Vec2::new(0.0, 0.2), 0.01)
            });
        tick(&mut app, 20);
        let ball = pool(&app, "ball");
        let v = ball.velocities()[0];
        assert!(
            (v - Vec2::new(0.3, e)).length() < 1e-5,
            "restitution {e}: {v:?}"
        );
        assert!(ball.positions()[0].y > 0.0, "above the floor");
        let stats = app.world().resource::<IpsStats>();
        assert_eq!(stats.reactions_of("bounce"), 1, "one bounce");
    }
}

#[test]
fn in_the_shelter_no_rain_falls_under_the_roof() {
    // The shelter file's house (its roof's slopes meet above it), at 360 px a unit.
    const SHELTER_UNITS: f32 = 360.0;
    const HOUSE: Vec2 = Vec2::new(-0.8, -0.35);
    let scene = bevy_ips::scenes::scene("shelter", SceneParams::default()).unwrap();
    let mut app = app_with(scene.config(IpsConfig {
        seed: 3,
        ..IpsConfig::thesis()
    }));
    scene.spawn_in(app.world_mut());
    let (house, under) = (HOUSE * SHELTER_UNITS, 0.05 * SHELTER_UNITS);
    let (mut sheltered, mut beside) = (0, 0);
    run_ticks(&mut app, 900, |app| {
        for p in pool(app, "rain").positions() {
            if p.y < house.y - under {
                if (p.x - house.x).abs() < 0.38 * SHELTER_UNITS {
                    sheltered += 1;
                } else if (p.x - house.x).abs() < 0.9 * SHELTER_UNITS {
                    beside += 1;
                }
            }
        }
    });
    assert_eq!(sheltered, 0, "rain under the roof");
    assert!(beside > 1000, "rain falls beside the house: {beside}");
    let stats = app.world().resource::<IpsStats>();
    assert!(stats.reactions_of("roof stops rain") > 100);
    assert!(stats.reactions_of("torch boils rain") > 10);
    assert!(stats.collider_hits.1 > 0);
}
