//! Spawn rules: a rocket that burns out bursts into sparks where it died, taking its velocity
//! and colour; only the causes named count; a full pool takes what it can and counts the rest;
//! births fire too; a trail (a rule while alive) is a strip per rocket; one state on any thread
//! count and method.

use bevy_ips::Execution;
use bevy_ips::rules::spawns::{SpawnRule, SpawnRules};
use bevy_ips::sim::DeathCause;

use super::*;

const ROCKETS: usize = 10;
const SPARKS: u32 = 20;

/// Ten rockets launched upward at 0.5 a second that burn out after half a second, and a spark
/// pool of `sparks`, with `rule` between them.
fn launch(sparks: usize, rocket_speed: f32, rule: SpawnRule) -> App {
    let mut app = app(3);
    let mut rocket = Preset::new("rocket", ROCKETS);
    rocket.template.lifetime = UniformF32::constant(0.5);
    rocket.template.velocity_x = UniformF32::constant(0.0);
    rocket.template.velocity_y = UniformF32::constant(rocket_speed);
    rocket.template.color = ColorDist::Fixed(Color::srgb(1.0, 0.0, 0.0));
    let point = EmitterShape::Point {
        spread: Vec2::new(0.5, 0.0),
    };
    rocket.emitter = Some((Emitter::once(point, ROCKETS as u32), Vec2::new(0.0, -0.5)));
    rocket.spawn_in(app.world_mut());
    let mut spark = Preset::new("spark", sparks);
    spark.template.lifetime = UniformF32::constant(10.0);
    spark.template.velocity_x = UniformF32::new(-0.1, 0.1);
    spark.template.velocity_y = UniformF32::new(-0.1, 0.1);
    spark.template.color = ColorDist::Fixed(Color::srgb(0.0, 0.0, 1.0));
    spark.spawn_in(app.world_mut());
    app.world_mut()
        .resource_mut::<SpawnRules>()
        .add(rule)
        .unwrap();
    app
}

fn burst() -> SpawnRule {
    SpawnRule::on_death("burst", "rocket", "spark", SPARKS).inheriting(1.0, true)
}

#[test]
fn a_rocket_that_burns_out_bursts_into_sparks_where_it_died() {
    let mut app = launch(1000, 0.5, burst());
    tick(&mut app, 29);
    assert_eq!(
        pool(&app, "spark").len(),
        0,
        "nothing before the rockets die"
    );
    tick(&mut app, 3);
    let rockets = pool(&app, "rocket");
    assert_eq!(rockets.counters().died_of(DeathCause::Age), ROCKETS as u64);
    let sparks = pool(&app, "spark");
    assert_eq!(sparks.len(), ROCKETS * SPARKS as usize);
    // Each spark: the rocket's velocity (0, 0.5) plus its own U(−0.1, 0.1), the rocket's red,
    // near where the rockets died (y = −0.5 + 0.5 · 0.5, a tick or two of flight since).
    for i in 0..sparks.len() {
        let (v, p) = (sparks.velocities()[i], sparks.positions()[i]);
        assert!(
            (v - Vec2::new(0.0, 0.5)).abs().max_element() <= 0.1 + 1e-6,
            "{v}"
        );
        assert!((p.y - -0.25).abs() < 0.05, "{p}");
        assert_eq!(sparks.colors()[i], [255, 0, 0, 255]);
    }
}

#[test]
fn a_full_pool_takes_what_it_can_and_counts_the_rest() {
    let mut app = launch(150, 0.5, burst());
    tick(&mut app, 32);
    let sparks = pool(&app, "spark");
    assert_eq!(sparks.len(), 150);
    assert_eq!(sparks.counters().dropped, 50);
}

#[test]
fn only_the_causes_the_rule_names_fire_it() {
    // Fast rockets leave the world (y > 1) before they burn out.
    let mut app = launch(1000, 6.0, burst());
    tick(&mut app, 40);
    assert_eq!(
        pool(&app, "rocket").counters().died_of(DeathCause::Bounds),
        ROCKETS as u64
    );
    assert_eq!(pool(&app, "spark").len(), 0, "age only");
    let rule = burst().on_causes([DeathCause::Age, DeathCause::Bounds]);
    let mut app = launch(1000, 6.0, rule);
    tick(&mut app, 40);
    // Made where the rockets left (outside the world), where they die at once themselves.
    let sparks = pool(&app, "spark").counters();
    assert_eq!(sparks.spawned, (ROCKETS * SPARKS as usize) as u64);
    assert_eq!(sparks.died_of(DeathCause::Bounds), sparks.spawned);
}

#[test]
fn births_fire_a_rule_too() {
    let flash = SpawnRule::on_death("flash", "rocket", "spark", 3).on_birth();
    let mut app = launch(1000, 0.5, flash);
    tick(&mut app, 2);
    assert_eq!(pool(&app, "spark").len(), 3 * ROCKETS);
    tick(&mut app, 40);
    assert_eq!(pool(&app, "spark").len(), 3 * ROCKETS, "once each");
}

#[test]
fn a_chain_advances_one_step_a_tick() {
    // Sparks that live a tick and make one spark each when they die: one generation a tick,
    // never a loop within one.
    let mut app = launch(1000, 0.5, burst());
    let sparks = app
        .world_mut()
        .query::<(&ParticleSystem, &mut ParticleTemplate)>()
        .iter_mut(app.world_mut())
        .find(|(s, _)| s.name == "spark")
        .map(|(_, t)| t);
    sparks.unwrap().lifetime = UniformF32::constant(1.0 / 60.0);
    let again = SpawnRule::on_death("again", "spark", "spark", 1);
    app.world_mut()
        .resource_mut::<SpawnRules>()
        .add(again)
        .unwrap();
    tick(&mut app, 31);
    let first = pool(&app, "spark").counters().spawned;
    assert_eq!(first, 200);
    for k in 1..=5 {
        tick(&mut app, 1);
        assert_eq!(pool(&app, "spark").counters().spawned, first + 200 * k);
    }
}

#[test]
fn fireworks_have_one_state_on_any_thread_count_and_method() {
    let mut spec = bevy_ips::scenes::scene("fire_and_snow", SceneParams::default()).unwrap();
    spec.spawns
        .push(SpawnRule::on_death("embers", "fire", "steam", 1).inheriting(0.5, true));
    let run = |method, exec| run_scene_hash_with(spec.clone(), method, 9, 240, exec);
    let base = run(DetectionMethod::Grid, Execution::default());
    for (method, exec, what) in other_paths() {
        assert_eq!(run(method, exec), base, "{what}");
    }
    spec.spawns.clear();
    let without = run_scene_hash_with(spec, DetectionMethod::Grid, 9, 240, Execution::default());
    assert_ne!(without, base, "the rule changed the run");
}

/// The spawn rules' messages, read in `Update` as a game would.
#[derive(Resource, Default)]
struct Heard(Vec<bevy_ips::rules::spawns::IpsSpawned>);

fn listen(
    mut reader: MessageReader<bevy_ips::rules::spawns::IpsSpawned>,
    mut heard: ResMut<Heard>,
) {
    heard.0.extend(reader.read().cloned());
}

#[test]
fn each_burst_is_a_message_with_what_it_made() {
    // 150 sparks of room for ten bursts of 20: seven full, one of 10, two of none.
    let mut app = launch(150, 0.5, burst());
    app.init_resource::<Heard>().add_systems(Update, listen);
    tick(&mut app, 33);
    let heard = &app.world().resource::<Heard>().0;
    assert_eq!(heard.len(), ROCKETS, "one a rocket");
    let made: Vec<u32> = heard.iter().map(|m| m.spawned).collect();
    assert_eq!(made.iter().sum::<u32>(), 150);
    assert_eq!(made.iter().filter(|&&n| n == SPARKS).count(), 7, "{made:?}");
    assert!(
        heard
            .iter()
            .all(|m| &*m.rule_name == "burst" && m.from != m.into)
    );
    assert!(
        heard.iter().all(|m| (m.position.y - -0.25).abs() < 0.02),
        "where they died"
    );
}

/// The spark system drawn as ribbons, as a game would mark it, its sparks still.
fn draw_sparks_as_ribbons(app: &mut App) {
    still_sparks(app);
    let mut q = app.world_mut().query::<(Entity, &ParticleSystem)>();
    let spark = q
        .iter(app.world())
        .find(|(_, s)| s.name == "spark")
        .unwrap()
        .0;
    app.world_mut()
        .entity_mut(spark)
        .insert(bevy_ips::sim::ParticleRibbon::default());
}

#[test]
fn a_trail_is_a_point_a_tick_joined_per_rocket_in_the_order_it_was_left() {
    let trail = SpawnRule::on_death("trail", "rocket", "spark", 1)
        .while_alive()
        .inheriting(0.0, true);
    let mut app = launch(1000, 0.5, trail.clone());
    draw_sparks_as_ribbons(&mut app);
    tick(&mut app, 21);
    let sparks = pool(&app, "spark");
    // The rockets appear in the first tick and leave a point every tick from then on (the rule
    // runs after the emitters).
    assert_eq!(sparks.len(), 21 * ROCKETS);
    let (mut order, mut chains) = (Vec::new(), Vec::new());
    sparks.ribbon_order_into(&mut order, &mut chains, &mut SpawnOrderScratch::default());
    let starts: Vec<usize> = (0..order.len())
        .filter(|&k| chains[k] & 0xffff == 0)
        .collect();
    assert_eq!(starts.len(), ROCKETS, "one strip a rocket");
    for (s, &start) in starts.iter().enumerate() {
        let strip = &order[start..starts.get(s + 1).copied().unwrap_or(order.len())];
        assert_eq!(strip.len(), 21, "a point a tick");
        assert_eq!(chains[start] >> 16, 20, "the first point has 20 after it");
        let strand = sparks.strand_of(strip[0] as usize);
        let x = sparks.positions()[strip[0] as usize].x;
        for w in strip.windows(2) {
            let (a, b) = (w[0] as usize, w[1] as usize);
            assert_eq!(sparks.strand_of(b), strand);
            // The rocket rises straight up: each point above the one before, at its x.
            let (pa, pb) = (sparks.positions()[a], sparks.positions()[b]);
            assert!(pb.y > pa.y && (pb.x - x).abs() < 1e-6, "{pa} then {pb}");
        }
    }
    // Drawing as ribbons changes nothing the simulation does.
    let mut plain = launch(1000, 0.5, trail);
    still_sparks(&mut plain);
    tick(&mut plain, 21);
    let hash = bevy_ips::sim::state_hash;
    assert_eq!(hash(app.world_mut()), hash(plain.world_mut()));
}

/// Sparks made without a velocity of their own.
fn still_sparks(app: &mut App) {
    let mut q = app
        .world_mut()
        .query::<(&ParticleSystem, &mut ParticleTemplate)>();
    for (s, mut t) in q.iter_mut(app.world_mut()) {
        if s.name == "spark" {
            t.velocity_x = UniformF32::constant(0.0);
            t.velocity_y = UniformF32::constant(0.0);
        }
    }
}
