//! Fields in a running scene: the heat variant of fire and snow melts snow only where the heat
//! field is above the threshold, and its state (fields included) is the same under every exact
//! method and on one thread; the smoke scene rises with its heat and bends with the wind.

use super::*;
use bevy_ips::fields::Fields;
use bevy_ips::rules::IpsReaction;
// The thresholds of `fire_and_snow_heat.ips.ron`'s rules and its field.
const HEAT: &str = "heat";
const MELTS_ABOVE: f32 = 0.0;
const BOILS_ABOVE: f32 = 100.0;
const CONDENSES_BELOW: f32 = 60.0;

/// Each tick's reactions with the heat at their places, read right after the tick.
#[derive(Resource, Default)]
struct Checked {
    /// Reactions seen per rule name.
    seen: Vec<(String, u64)>,
    /// Reactions whose field value broke the rule's condition.
    wrong: Vec<String>,
}

fn check(
    mut reader: MessageReader<IpsReaction>,
    fields: Res<Fields>,
    tick: Res<IpsTick>,
    mut out: ResMut<Checked>,
) {
    let heat = fields.get(HEAT).expect("the scene has a heat field");
    for r in reader.read() {
        // A frame that ran two ticks has stepped the field since the first one's reactions.
        if r.tick + 1 != tick.0 {
            continue;
        }
        let v = heat.sample(r.position);
        let ok = match &*r.rule_name {
            "snow melts" => v > MELTS_ABOVE,
            "rain boils" => v > BOILS_ABOVE,
            "steam condenses" => v < CONDENSES_BELOW,
            _ => true,
        };
        if !ok {
            let (rule, at) = (&r.rule_name, r.position);
            out.wrong
                .push(format!("{rule} at {at} where the heat is {v}"));
        }
        match out.seen.iter_mut().find(|(n, _)| **n == *r.rule_name) {
            Some((_, n)) => *n += 1,
            None => out.seen.push((r.rule_name.to_string(), 1)),
        }
    }
}

/// The heat scene run `ticks` ticks under `method`, checked after every tick.
fn run(method: DetectionMethod, ticks: u64) -> App {
    let scene = bevy_ips::scenes::scene("fire_and_snow_heat", SceneParams::default()).unwrap();
    let mut app = app_with(scene.config(IpsConfig {
        seed: 5,
        method,
        ..IpsConfig::thesis()
    }));
    app.init_resource::<Checked>().add_systems(Update, check);
    scene.spawn_in(app.world_mut());
    tick(&mut app, ticks);
    app
}

#[test]
fn snow_melts_only_where_the_heat_is_above_zero() {
    for method in [DetectionMethod::Probabilistic, DetectionMethod::Grid] {
        let app = run(method, 900);
        let checked = app.world().resource::<Checked>();
        assert!(
            checked.wrong.is_empty(),
            "{method:?}: {:?}",
            &checked.wrong[..checked.wrong.len().min(5)]
        );
        let seen = |name: &str| {
            checked
                .seen
                .iter()
                .find(|(n, _)| n == name)
                .map_or(0, |s| s.1)
        };
        assert!(seen("snow melts") > 10, "{method:?}: {:?}", checked.seen);
        let heat = app.world().resource::<Fields>().get(HEAT).unwrap();
        assert!(
            heat.max() > BOILS_ABOVE,
            "{method:?}: the fire is only {}°",
            heat.max()
        );
        assert!(app.world().resource::<IpsStats>().is_balanced());
    }
}

#[test]
fn the_heat_scene_is_the_same_under_every_exact_method_and_thread_count() {
    let hash = |method: DetectionMethod, serial: bool| {
        let mut app = run(method, 1);
        if serial {
            app.insert_resource(bevy_ips::Execution {
                serial: true,
                baseline_simd: true,
            });
        }
        tick(&mut app, 300);
        bevy_ips::sim::state_hash(app.world_mut())
    };
    let naive = hash(DetectionMethod::Naive, false);
    for (method, serial) in [
        (DetectionMethod::Grid, false),
        (DetectionMethod::Adaptive, false),
        (DetectionMethod::Grid, true),
    ] {
        assert_eq!(hash(method, serial), naive, "{method:?}, serial {serial}");
    }
}

#[test]
fn a_source_adds_its_amount_every_second_where_it_stands() {
    use bevy_ips::fields::{FieldEdges, FieldSource, FieldSpec};
    let mut app = app_with(IpsConfig {
        seed: 1,
        ..IpsConfig::thesis()
    });
    let spec = FieldSpec::new("heat")
        .with_conductivity(0.001)
        .with_edges(FieldEdges::Closed);
    app.world_mut().resource_mut::<Fields>().add(spec).unwrap();
    let at = Vec2::new(0.5, -0.25);
    app.world_mut().spawn((
        FieldSource::new("heat", 3.0),
        Transform::from_translation(at.extend(0.0)),
    ));
    tick(&mut app, 120);
    let fields = app.world().resource::<Fields>();
    let heat = fields.get("heat").unwrap();
    let seconds = 120.0 / 60.0;
    assert!(
        (heat.total() - 3.0 * seconds).abs() < 1e-3,
        "total {}",
        heat.total()
    );
    let far = Vec2::new(-1.5, 0.8);
    assert!(
        heat.sample(at) > 100.0 * heat.sample(far).max(1e-6),
        "the heat is at the source"
    );
}

#[test]
fn the_wind_carries_a_system_that_it_carries_and_no_other() {
    use bevy_ips::sim::{CarriedByWind, Drag, ParticlePool, Preset};
    let mut app = app_with(IpsConfig {
        seed: 1,
        ..IpsConfig::thesis()
    });
    let wind = Vec2::new(0.3, -0.1);
    let mut fields = app.world_mut().resource_mut::<Fields>();
    fields.add(bevy_ips::fields::FieldSpec::new("air")).unwrap();
    fields.set_wind(wind).unwrap();
    let drag = Drag {
        young: Vec2::splat(4.0),
        old: Vec2::splat(4.0),
    };
    let mut spawn = |name: &str, carried: bool| {
        let mut p = Preset::new(name.to_string(), 100);
        p.drag = Some(drag);
        p.carried_by_wind = carried;
        p.template.lifetime = bevy_ips::sim::UniformF32::constant(30.0);
        let e = p.spawn_in(app.world_mut());
        let mut pool = app.world_mut().get_mut::<ParticlePool>(e).unwrap();
        for i in 0..50 {
            pool.spawn(bevy_ips::sim::Particle {
                position: Vec2::new(-1.0 + 0.04 * i as f32, 0.0),
                velocity: Vec2::ZERO,
                size: 0.01,
                life: 30.0,
                lifetime: 30.0,
                color: [255; 4],
            });
        }
        e
    };
    let (smoke, stone) = (spawn("smoke", true), spawn("stone", false));
    assert!(app.world().get::<CarriedByWind>(smoke).is_some());
    tick(&mut app, 120);
    let mean_velocity = |e: Entity| {
        let pool = app.world().get::<ParticlePool>(e).unwrap();
        pool.velocities().iter().copied().sum::<Vec2>() / pool.len() as f32
    };
    let carried = mean_velocity(smoke);
    assert!(
        (carried - wind).length() < 0.01,
        "the smoke moves with the wind: {carried}"
    );
    assert_eq!(
        mean_velocity(stone),
        Vec2::ZERO,
        "the other system stays at rest"
    );
}

/// The smoke scene run 600 ticks (10 s) in a wind of `wind` with the heat lifting the air by
/// `lift`: the smoke's mean position relative to its emitter.
fn smoke_drift(wind: f32, lift: f32) -> Vec2 {
    use bevy_ips::sim::{ParticlePool, ParticleSystem};
    let mut scene = bevy_ips::scenes::scene("smoke_in_wind", SceneParams::default()).unwrap();
    let air = scene.air.as_mut().unwrap();
    air.wind = Vec2::new(wind, 0.0);
    air.lift = lift;
    let emitter = scene.systems.iter().find(|p| p.system.name == "smoke");
    let at = emitter.unwrap().emitter.as_ref().unwrap().1;
    let mut app = app_with(scene.config(IpsConfig {
        seed: 3,
        method: DetectionMethod::Independent,
        ..IpsConfig::thesis()
    }));
    scene.spawn_in(app.world_mut());
    tick(&mut app, 600);
    assert!(app.world().resource::<Fields>().get(HEAT).unwrap().max() > 50.0);
    let mut q = app.world_mut().query::<(&ParticleSystem, &ParticlePool)>();
    let (_, pool) = q
        .iter(app.world())
        .find(|(s, _)| s.name == "smoke")
        .unwrap();
    assert!(pool.len() > 200, "smoke alive: {}", pool.len());
    pool.positions().iter().copied().sum::<Vec2>() / pool.len() as f32 - at
}

#[test]
fn smoke_rises_with_the_heat_and_bends_with_the_wind() {
    let smoke = bevy_ips::scenes::scene("smoke_in_wind", SceneParams::default()).unwrap();
    let lift = smoke.air.expect("the smoke scene has air").lift;
    let right = smoke_drift(0.25, lift);
    let left = smoke_drift(-0.25, lift);
    let unlifted = smoke_drift(0.25, 0.0);
    println!("smoke from its emitter: wind +x {right}, wind -x {left}, no lift {unlifted}");
    assert!(
        right.x > 0.2 && left.x < -0.2,
        "bent by the wind: {right} / {left}"
    );
    assert!(right.y > 0.3, "the smoke rose: {right}");
    assert!(
        right.y > unlifted.y + 0.15,
        "the heat lifts it: {right} against {unlifted} without lift"
    );
}

#[test]
fn the_smoke_scene_is_the_same_on_one_thread_and_without_simd() {
    let hash = |serial: bool| {
        let scene = bevy_ips::scenes::scene("smoke_in_wind", SceneParams::default()).unwrap();
        let mut app = app_with(scene.config(IpsConfig {
            seed: 5,
            method: DetectionMethod::Independent,
            ..IpsConfig::thesis()
        }));
        app.insert_resource(bevy_ips::Execution {
            serial,
            baseline_simd: serial,
        });
        scene.spawn_in(app.world_mut());
        tick(&mut app, 300);
        assert!(app.world().resource::<Fields>().updraft().is_some());
        bevy_ips::sim::state_hash(app.world_mut())
    };
    assert_eq!(hash(false), hash(true));
}

#[test]
fn a_system_ages_in_a_field_by_its_excess_and_dies_by_age() {
    use bevy_ips::fields::FieldSpec;
    use bevy_ips::sim::{DeathCause, Particle, ParticlePool, Preset};
    let mut app = app_with(IpsConfig {
        seed: 1,
        ..IpsConfig::thesis()
    });
    let mut fields = app.world_mut().resource_mut::<Fields>();
    fields.add(FieldSpec::new("heat")).unwrap();
    // 30° on the right half of the world, 0 on the left.
    let heat = fields.get_mut("heat").unwrap();
    let cols = heat.geometry().cols as usize;
    for (i, v) in heat.values_mut().iter_mut().enumerate() {
        *v = if i % cols >= cols / 2 { 30.0 } else { 0.0 };
    }
    let e = Preset::new("snow", 10)
        .ages_in("heat", 10.0, 0.25)
        .spawn_in(app.world_mut());
    let mut pool = app.world_mut().get_mut::<ParticlePool>(e).unwrap();
    for x in [-1.0, 1.0] {
        pool.spawn(Particle {
            position: Vec2::new(x, 0.0),
            velocity: Vec2::ZERO,
            size: 0.01,
            life: 20.0,
            lifetime: 20.0,
            color: [255; 4],
        });
    }
    tick(&mut app, 60);
    let pool = app.world().get::<ParticlePool>(e).unwrap();
    let lives = pool.lives();
    // One second: the cold one ages 1 s, the warm one 1 + 0.25 · (30 − 10) = 6 s.
    assert_eq!(pool.len(), 2);
    assert!((lives[0] - 19.0).abs() < 1e-3, "cold: {}", lives[0]);
    assert!((lives[1] - 14.0).abs() < 1e-3, "warm: {}", lives[1]);
    tick(&mut app, 150);
    let pool = app.world().get::<ParticlePool>(e).unwrap();
    assert_eq!(pool.len(), 1, "the warm one is gone by age within 3 s");
    assert_eq!(pool.counters().died_of(DeathCause::Age), 1);
}

/// An app of `seed` under `method` with a closed field "heat" at ambient 0 that neither spreads
/// nor relaxes: it keeps every release.
fn with_closed_heat(seed: u64, method: DetectionMethod) -> App {
    use bevy_ips::fields::{FieldEdges, FieldSpec};
    let mut app = app_with(IpsConfig {
        seed,
        method,
        ..IpsConfig::thesis()
    });
    let closed = FieldSpec::new("heat").with_edges(FieldEdges::Closed);
    app.world_mut()
        .resource_mut::<Fields>()
        .add(closed)
        .unwrap();
    app
}

#[test]
fn each_reaction_releases_its_amount_where_it_happens() {
    use bevy_ips::rules::ReactionRules;
    use bevy_ips::sim::{Particle, ParticlePool, Preset};
    let mut app = with_closed_heat(1, DetectionMethod::Grid);
    let rule = ReactionRule::annihilate("fire", "rain").releasing("heat", -0.5);
    app.world_mut().resource_mut::<ReactionRules>().add(rule);
    let at = |i: usize| Vec2::new(-1.5 + 0.1 * i as f32, 0.3);
    for name in ["fire", "rain"] {
        let e = Preset::new(name, 100).spawn_in(app.world_mut());
        let mut pool = app.world_mut().get_mut::<ParticlePool>(e).unwrap();
        for i in 0..20 {
            pool.spawn(Particle {
                position: at(i),
                velocity: Vec2::ZERO,
                size: 0.02,
                life: 10.0,
                lifetime: 10.0,
                color: [255; 4],
            });
        }
    }
    tick(&mut app, 3);
    let fields = app.world().resource::<Fields>();
    let heat = fields.get("heat").unwrap();
    assert!(
        (heat.total() + 0.5 * 20.0).abs() < 1e-3,
        "20 put out, each absorbing 0.5: total {}",
        heat.total()
    );
    assert!(heat.sample(at(3)) < -1.0 && heat.sample(Vec2::new(0.5, -0.7)) == 0.0);
    let stats = app.world().resource::<IpsStats>();
    assert_eq!(stats.system("fire").unwrap().alive, 0);
}

/// Detect-only rules release into the fields whether or not they notify: a marking contact
/// rule, a consuming one whose outcomes detect, a probabilistic one and a field trigger. With
/// `notify` on or off the state hash, the counts and the field are the same; only the messages
/// differ.
#[test]
fn detect_only_rules_release_whether_or_not_they_notify() {
    use bevy_ips::rules::{Kernel, Outcome, ReactionRules};
    use bevy_ips::sim::{Particle, ParticlePool, Preset, state_hash};
    let rules = || {
        let probability = ReactionRule::probabilistic(
            "seen nearby",
            "rain",
            &[("fire", 1.0)],
            Kernel::own_cell(),
            Outcome::Detect,
        );
        let warm =
            ReactionRule::when_field_above("warm", "fire", "heat", 0.0, 30.0, Outcome::Detect);
        [
            ReactionRule::on_contact("touch", "fire", &["rain"], Outcome::Detect),
            ReactionRule::on_contact_pair(
                "pair",
                "rain",
                &["fire"],
                Outcome::Detect,
                Outcome::Detect,
            ),
            probability,
            warm,
        ]
        .map(|r| r.releasing("heat", 0.25))
    };
    let run = |method: DetectionMethod, notify: bool| {
        let mut app = with_closed_heat(3, method);
        let mut rs = rules();
        for r in &mut rs {
            r.notify = notify;
        }
        app.world_mut().resource_mut::<ReactionRules>().extend(rs);
        for (name, dx) in [("fire", 0.0), ("rain", 0.005)] {
            let e = Preset::new(name, 100).spawn_in(app.world_mut());
            let mut pool = app.world_mut().get_mut::<ParticlePool>(e).unwrap();
            for i in 0..30 {
                let position = Vec2::new(-1.2 + 0.08 * i as f32 + dx, -0.2);
                pool.spawn(Particle {
                    position,
                    velocity: Vec2::ZERO,
                    size: 0.02,
                    life: 10.0,
                    lifetime: 10.0,
                    color: [255; 4],
                });
            }
        }
        app.init_resource::<HeardReactions>()
            .add_systems(Last, hear);
        tick(&mut app, 30);
        let stats = app.world().resource::<IpsStats>().clone();
        let counts: Vec<u64> = ["touch", "pair", "seen nearby", "warm"]
            .iter()
            .map(|r| stats.reactions_of(r))
            .collect();
        let heard = app.world().resource::<HeardReactions>().0;
        let hash = state_hash(app.world_mut());
        // The last tick's releases wait for the next step: taken in, without a step.
        let mut fields = app.world_mut().resource_mut::<Fields>();
        fields.step(0.0);
        (hash, counts, fields.get("heat").unwrap().total(), heard)
    };
    for method in [DetectionMethod::Grid, DetectionMethod::Probabilistic] {
        let (quiet, loud) = (run(method, false), run(method, true));
        let fired: u64 = quiet.1.iter().sum();
        assert!(
            fired > 0 && quiet.1.iter().filter(|&&n| n > 0).count() >= 2,
            "{quiet:?}"
        );
        assert!(
            (quiet.2 - 0.25 * fired as f64).abs() < 1e-3 * fired as f64,
            "{method:?}: {fired} firings release {}",
            quiet.2
        );
        assert_eq!(
            (quiet.0, &quiet.1, quiet.2),
            (loud.0, &loud.1, loud.2),
            "{method:?}"
        );
        assert_eq!(quiet.3, 0, "a rule that does not notify sends nothing");
        assert_eq!(loud.3, fired, "{method:?}: one message a firing");
    }
}

/// Reaction messages heard by the game.
#[derive(Resource, Default)]
struct HeardReactions(u64);

fn hear(
    mut reader: MessageReader<bevy_ips::rules::IpsReaction>,
    mut heard: ResMut<HeardReactions>,
) {
    heard.0 += reader.read().count() as u64;
}
