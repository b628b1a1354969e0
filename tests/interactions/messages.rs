//! The game hears reactions: a rule that notifies sends one `IpsReaction` message and one
//! observer event per reaction its statistics count; rules that do not notify send nothing.

use super::*;
use bevy_ips::config::MethodKind;
use bevy_ips::rules::{IpsReaction, IpsReactionEvent};

/// The messages read each frame in `Update`, as a game would.
#[derive(Resource, Default)]
struct Heard(Vec<IpsReaction>);

/// Observer events seen on the fire system's entity.
#[derive(Resource, Default)]
struct Observed(u64);

fn listen(mut reader: MessageReader<IpsReaction>, mut heard: ResMut<Heard>) {
    heard.0.extend(reader.read().cloned());
}

/// `scene` with `notify` applied to the rules named in `notifying`, run `ticks` ticks under
/// `method`, hearing its messages and the fire's observer events.
fn run(scene: &str, notifying: &[&str], method: DetectionMethod, ticks: u64) -> App {
    let mut scene = bevy_ips::scenes::scene(scene, SceneParams::default()).unwrap();
    for r in &mut scene.rules {
        r.notify = notifying.contains(&r.name.as_str());
    }
    let mut app = app_with(scene.config(IpsConfig {
        seed: 11,
        method,
        ..IpsConfig::thesis()
    }));
    app.init_resource::<Heard>()
        .init_resource::<Observed>()
        .add_systems(Update, listen);
    scene.spawn_in(app.world_mut());
    let fire = {
        let mut q = app.world_mut().query::<(Entity, &ParticleSystem)>();
        let w = app.world();
        q.iter(w).find(|(_, s)| s.name == "fire").unwrap().0
    };
    app.world_mut().entity_mut(fire).observe(
        |e: On<IpsReactionEvent>, mut seen: ResMut<Observed>| {
            assert_eq!(e.entity, e.reaction.system);
            seen.0 += 1;
        },
    );
    tick(&mut app, ticks);
    app
}

#[test]
fn every_reaction_of_a_notifying_rule_is_one_message_at_its_place() {
    for method in [DetectionMethod::Grid, DetectionMethod::Adaptive] {
        let app = run("fire_and_rain", &["fire+rain"], method, 300);
        let heard = &app.world().resource::<Heard>().0;
        let stats = app.world().resource::<IpsStats>();
        let reactions = stats.reactions_of("fire+rain");
        assert!(reactions > 50, "{method:?}: {reactions} reactions");
        assert_eq!(heard.len() as u64, reactions, "{method:?}");
        let reg = app.world().resource::<ParticleSystemRegistry>();
        let (fire, rain) = (
            reg.entity(reg.index_of("fire").unwrap()),
            reg.entity(reg.index_of("rain").unwrap()),
        );
        let bounds = THESIS_BOUNDS;
        for m in heard {
            assert_eq!(&*m.rule_name, "fire+rain");
            assert_eq!((m.system, m.partner), (fire, Some(rain)));
            assert!(m.died && m.into.is_none());
            assert!(bounds.contains(m.position), "{:?}", m.position);
            assert!(m.tick < 300);
        }
        // One event per reaction on the fire's entity, the subject of every one.
        assert_eq!(app.world().resource::<Observed>().0, reactions);
    }
}

#[test]
fn the_messages_are_the_same_under_every_exact_method() {
    let key = |app: &App| {
        let mut v: Vec<(u64, u32, u32)> = app
            .world()
            .resource::<Heard>()
            .0
            .iter()
            .map(|m| (m.tick, m.position.x.to_bits(), m.position.y.to_bits()))
            .collect();
        v.sort_unstable();
        v
    };
    let grid = key(&run(
        "fire_and_rain",
        &["fire+rain"],
        DetectionMethod::Grid,
        200,
    ));
    assert!(!grid.is_empty());
    for method in [DetectionMethod::Naive, DetectionMethod::Adaptive] {
        assert_eq!(
            key(&run("fire_and_rain", &["fire+rain"], method, 200)),
            grid,
            "{method:?}"
        );
    }
}

#[test]
fn a_rule_that_does_not_notify_sends_nothing() {
    let app = run("fire_and_rain", &[], DetectionMethod::Grid, 200);
    assert!(app.world().resource::<IpsStats>().reactions_of("fire+rain") > 0);
    assert!(app.world().resource::<Heard>().0.is_empty());
    assert_eq!(app.world().resource::<Observed>().0, 0);
}

#[test]
fn probabilistic_and_transforming_rules_notify_each_reaction() {
    // Fire and snow under the probabilistic method: every rule of its chemistry notifies.
    let scene = bevy_ips::scenes::scene("fire_and_snow", SceneParams::default()).unwrap();
    let names: Vec<String> = scene
        .rules
        .iter()
        .filter(|r| r.only_for != Some(MethodKind::Exact))
        .map(|r| r.name.clone())
        .collect();
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let app = run("fire_and_snow", &refs, DetectionMethod::Probabilistic, 400);
    let heard = &app.world().resource::<Heard>().0;
    let stats = app.world().resource::<IpsStats>();
    let mut any_into = false;
    for name in &names {
        let sent = heard.iter().filter(|m| &*m.rule_name == name).count() as u64;
        assert_eq!(sent, stats.reactions_of(name), "rule {name}");
        any_into |= heard
            .iter()
            .any(|m| &*m.rule_name == name && m.into.is_some());
    }
    assert!(heard.len() > 30, "{} messages", heard.len());
    assert!(
        any_into,
        "some reaction turns a particle into another system"
    );
}
