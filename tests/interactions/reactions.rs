//! Reactions: applied once, in rank order, balanced; user rules and rule errors.

use super::*;

fn two_touching_systems(rules: Vec<ReactionRule>) -> App {
    let mut app = app(1);
    for (name, x) in [("a", 0.0), ("b", 0.004)] {
        let e = Preset::new(name, 8).spawn_in(app.world_mut());
        app.world_mut()
            .get_mut::<ParticlePool>(e)
            .unwrap()
            .spawn(still(Vec2::new(x, 0.0), 0.01));
    }
    Preset::new("c", 1).spawn_in(app.world_mut());
    app.world_mut()
        .resource_mut::<ReactionRules>()
        .extend(rules);
    app
}

#[test]
fn a_particle_killed_by_two_rules_dies_once() {
    let mut app = two_touching_systems(vec![
        ReactionRule::on_contact("first", "a", &["b"], Outcome::TurnInto("c".into())),
        ReactionRule::on_contact("second", "a", &["b"], Outcome::Die),
    ]);
    tick(&mut app, 1);
    let stats = app.world().resource::<IpsStats>();
    let a = stats.system("a").unwrap();
    assert_eq!(a.alive, 0);
    assert_eq!(a.died(DeathCause::Reaction), 1, "one death, not two");
    assert_eq!(stats.reactions_of("first"), 1);
    assert_eq!(stats.reactions_of("second"), 0, "the first rule won");
    assert_eq!(stats.system("c").unwrap().alive, 1, "turned into c once");
    assert_eq!(stats.transforms_of("a", "c"), 1);
    assert!(stats.is_balanced());
}

#[test]
fn annihilation_kills_both_and_the_first_rule_wins() {
    let mut rules = vec![ReactionRule::annihilate("a", "b")];
    // b also turns into c (the annihilation rule comes first and wins).
    rules.push(ReactionRule::on_contact(
        "b to c",
        "b",
        &["a"],
        Outcome::TurnInto("c".into()),
    ));
    let mut app = two_touching_systems(rules);
    tick(&mut app, 1);
    let stats = app.world().resource::<IpsStats>().clone();
    assert_eq!(stats.system("a").unwrap().alive, 0);
    assert_eq!(stats.system("b").unwrap().alive, 0);
    assert_eq!(stats.contacts, 1);
    assert_eq!(stats.reactions_of("b to c"), 0);
    assert_eq!(stats.system("c").unwrap().alive, 0);
    assert!(stats.is_balanced());
}

#[test]
fn lose_life_then_turn_into() {
    use bevy_ips::rules::LifeLoss;
    let mut app = two_touching_systems(vec![ReactionRule::on_contact(
        "a boils",
        "a",
        &["b"],
        Outcome::LoseLife {
            amount: LifeLoss::FractionOfLifetime(0.3),
            then: Some("c".into()),
        },
    )]);
    tick(&mut app, 3);
    assert_eq!(
        pool(&app, "a").len(),
        1,
        "0.9 of its life lost after 3 ticks"
    );
    tick(&mut app, 1);
    let stats = app.world().resource::<IpsStats>();
    assert_eq!(stats.system("a").unwrap().alive, 0);
    assert_eq!(stats.transforms_of("a", "c"), 1);
    assert_eq!(stats.reactions_of("a boils"), 4);
}

#[test]
fn rules_naming_missing_systems_are_reported_not_run() {
    let mut app = two_touching_systems(vec![ReactionRule::on_contact(
        "ghost",
        "a",
        &["nope"],
        Outcome::Die,
    )]);
    tick(&mut app, 2);
    let rules = app.world().resource::<ReactionRules>();
    assert_eq!(
        rules.errors(),
        &[IpsError::UnknownSystem {
            context: "rule 'ghost'".into(),
            name: "nope".into()
        }]
    );
    assert_eq!(
        rules.errors()[0].to_string(),
        "bevy_ips: rule 'ghost' names the particle system 'nope', which does not exist"
    );
    assert_eq!(pool(&app, "a").len(), 1, "the broken rule did nothing");
}

/// A user rule: rain puts out fire, but only below y = 0.
fn rain_douses_low_fire(
    registry: Res<ParticleSystemRegistry>,
    contacts: Res<ContactSet>,
    pools: Query<&ParticlePool>,
    mut buffer: ResMut<ReactionBuffer>,
) {
    let (Some(fire), Some(rain)) = (registry.index_of("fire"), registry.index_of("rain")) else {
        return;
    };
    let Some(pairs) = contacts.between(fire, rain) else {
        return;
    };
    let fire_pool = pools.get(registry.entity(fire)).unwrap();
    let rule = buffer.rule("rain douses low fire");
    for (f, _) in pairs {
        if fire_pool.positions()[f as usize].y < 0.0 {
            buffer.kill(fire, f, rule);
        }
    }
}

#[test]
fn user_rule_systems_write_into_the_buffer() {
    let mut app = app(2);
    app.add_systems(IpsSchedule, rain_douses_low_fire.in_set(RuleSystems));
    app.world_mut()
        .resource_mut::<ContactRequests>()
        .add("fire", "rain");
    let fire = Preset::new("fire", 8).spawn_in(app.world_mut());
    let rain = Preset::new("rain", 8).spawn_in(app.world_mut());
    for (e, dx) in [(fire, 0.0), (rain, 0.003)] {
        let mut pool = app.world_mut().get_mut::<ParticlePool>(e).unwrap();
        pool.spawn(still(Vec2::new(dx, -0.5), 0.01)); // below 0: put out
        pool.spawn(still(Vec2::new(dx, 0.5), 0.01)); // above 0: survives
    }
    tick(&mut app, 1);
    let stats = app.world().resource::<IpsStats>();
    assert_eq!(stats.reactions_of("rain douses low fire"), 1);
    let fire = pool(&app, "fire");
    assert_eq!(fire.len(), 1);
    assert!(fire.positions()[0].y > 0.0);
    assert_eq!(pool(&app, "rain").len(), 2, "the user rule only kills fire");
}

/// A user rule that writes, beside one good kill, every kind of bad number: a system past the
/// registry, a target past it, a rule id never registered, a free spawn into no system.
fn reckless(registry: Res<ParticleSystemRegistry>, mut buffer: ResMut<ReactionBuffer>) {
    let Some(fire) = registry.index_of("fire") else {
        return;
    };
    let rule = buffer.rule("reckless");
    let past = registry.len() + 5;
    buffer.kill(fire, 0, rule);
    buffer.turn_into(fire, 1, past, rule);
    buffer.kill(past, 0, rule);
    buffer.kill(fire, 2, bevy_ips::rules::RuleId(9_999));
    buffer.spawn(past, Vec2::ZERO, rule);
    assert_eq!(buffer.rule_name(bevy_ips::rules::RuleId(9_999)), "");
}

#[test]
fn bad_buffer_writes_are_refused_and_counted_and_the_rest_applies() {
    let mut app = app(4);
    app.add_systems(IpsSchedule, reckless.in_set(RuleSystems));
    let fire = Preset::new("fire", 8).spawn_in(app.world_mut());
    {
        let mut pool = app.world_mut().get_mut::<ParticlePool>(fire).unwrap();
        for k in 0..4 {
            pool.spawn(still(Vec2::new(k as f32 * 0.1, 0.0), 0.01));
        }
    }
    tick(&mut app, 1);
    let counts = app.world().resource::<bevy_ips::rules::ReactionCounts>();
    assert_eq!(counts.refused, 4, "four bad writes a tick");
    assert_eq!(pool(&app, "fire").len(), 3, "the good kill was applied");
    tick(&mut app, 1);
    let stats = app.world().resource::<IpsStats>();
    assert_eq!(stats.refused_reactions, 8);
    assert_eq!(stats.reactions_of("reckless"), 2);
    assert!(stats.system("fire").unwrap().is_balanced());
}
