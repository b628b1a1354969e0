//! Interactions: exact methods agree with naive, probabilities match their formulas, reactions
//! apply once and balance, user rules, rule errors, and every scene is deterministic.

mod common;

use std::collections::BTreeSet;

use bevy::prelude::*;
use bevy_ips::detect::{AdaptiveCells, ContactRequests, ContactSet, ParticleGrid, find_contacts};
use bevy_ips::math::rng::stream_rng;
use bevy_ips::prelude::*;
use bevy_ips::rules::{Kernel, Outcome, ReactionBuffer, ReactionRule, ReactionRules, RuleSystems};
use bevy_ips::scenes::{Scene, SceneParams, scene_names};
use bevy_ips::{IpsError, THESIS_BOUNDS};
use common::*;
use rand::RngExt;

// ---------------------------------------------------------------- exact methods vs naive

/// A layout kind for the agreement test.
#[derive(Clone, Copy, Debug)]
enum Layout {
    Uniform,
    CellBorders,
    WorldEdges,
    Large,
    OneCell,
}

fn layout(kind: Layout, n: usize, seed: u64, cell: f32) -> ParticlePool {
    let mut rng = stream_rng(seed, kind as u64, n as u64);
    let b = THESIS_BOUNDS;
    let mut pool = ParticlePool::new(n);
    for _ in 0..n {
        let u = |rng: &mut rand::rngs::Xoshiro256PlusPlus| rng.random::<f32>();
        let (pos, size) = match kind {
            Layout::Uniform => (
                Vec2::new(
                    b.min.x + u(&mut rng) * b.width(),
                    b.min.y + u(&mut rng) * b.height(),
                ),
                0.005 + 0.03 * u(&mut rng),
            ),
            Layout::CellBorders => {
                // Exactly on grid lines, or a hair either side.
                let cx = (u(&mut rng) * 80.0).floor();
                let cy = (u(&mut rng) * 44.0).floor();
                let jitter = [0.0, 1e-6, -1e-6][(u(&mut rng) * 3.0) as usize % 3];
                (
                    b.min + Vec2::new(cx * cell + jitter, cy * cell + u(&mut rng) * cell),
                    0.02 + 0.03 * u(&mut rng),
                )
            }
            Layout::WorldEdges => (
                // Around and beyond the edges.
                Vec2::new(
                    if u(&mut rng) < 0.5 { b.min.x } else { b.max.x } + (u(&mut rng) - 0.5) * 0.3,
                    b.min.y + u(&mut rng) * b.height() + (u(&mut rng) - 0.5) * 0.5,
                ),
                0.01 + 0.04 * u(&mut rng),
            ),
            Layout::Large => (
                Vec2::new(
                    b.min.x + u(&mut rng) * b.width(),
                    b.min.y + u(&mut rng) * b.height(),
                ),
                // Some much larger than a cell.
                if u(&mut rng) < 0.1 {
                    0.2 + 0.3 * u(&mut rng)
                } else {
                    0.01
                },
            ),
            Layout::OneCell => (
                Vec2::new(
                    0.3 + u(&mut rng) * cell * 0.99,
                    -0.2 + u(&mut rng) * cell * 0.99,
                ),
                0.002 + 0.01 * u(&mut rng),
            ),
        };
        pool.spawn(still(pos, size));
    }
    pool
}

/// The contacts as a set of position pairs (independent of the pool order).
fn contact_set(
    method: DetectionMethod,
    pools: &[ParticlePool],
    a: usize,
    b: usize,
    cell: f32,
) -> BTreeSet<(u64, u64)> {
    let mut pools: Vec<ParticlePool> = pools.to_vec();
    let mut grid = ParticleGrid::default();
    let mut refs: Vec<&mut ParticlePool> = pools.iter_mut().collect();
    grid.rebuild(
        THESIS_BOUNDS,
        cell,
        &mut refs,
        method == DetectionMethod::Grid,
    );
    let mut out = Vec::new();
    let mut table = AdaptiveCells::default();
    find_contacts(
        method,
        &grid,
        THESIS_BOUNDS,
        &mut table,
        a,
        &pools[a],
        b,
        &pools[b],
        &mut out,
    );
    let key = |p: Vec2| ((p.x.to_bits() as u64) << 32) | p.y.to_bits() as u64;
    let set: BTreeSet<(u64, u64)> = out
        .iter()
        .map(|&(i, j)| {
            let (pi, pj) = (
                pools[a].positions()[i as usize],
                pools[b].positions()[j as usize],
            );
            if a == b {
                (key(pi).min(key(pj)), key(pi).max(key(pj)))
            } else {
                (key(pi), key(pj))
            }
        })
        .collect();
    assert_eq!(set.len(), out.len(), "{method:?} reported a pair twice");
    set
}

#[test]
fn every_exact_method_finds_exactly_the_naive_contacts() {
    let exact: Vec<DetectionMethod> = DetectionMethod::DETECTING
        .into_iter()
        .filter(|m| m.is_exact())
        .collect();
    let mut checked = 0;
    for kind in [
        Layout::Uniform,
        Layout::CellBorders,
        Layout::WorldEdges,
        Layout::Large,
        Layout::OneCell,
    ] {
        for seed in 0..6u64 {
            for cell in [1.0 / 24.0, 0.013, 0.2] {
                let n = if matches!(kind, Layout::OneCell) {
                    150
                } else {
                    600
                };
                let pools = [
                    layout(kind, n, seed, cell),
                    layout(kind, n / 2 + 7, seed + 100, cell),
                ];
                for (a, b) in [(0, 1), (1, 0), (0, 0), (1, 1)] {
                    let reference = contact_set(DetectionMethod::Naive, &pools, a, b, cell);
                    for &m in &exact {
                        let got = contact_set(m, &pools, a, b, cell);
                        assert_eq!(
                            got, reference,
                            "{m:?} on {kind:?}, seed {seed}, cell {cell}, pair ({a},{b})"
                        );
                    }
                    checked += reference.len();
                }
            }
        }
    }
    assert!(checked > 10_000, "the layouts produce contacts ({checked})");
}

#[test]
fn soup_contacts_agree_across_methods_through_the_plugin() {
    let mut counts = Vec::new();
    for m in DetectionMethod::DETECTING
        .into_iter()
        .filter(|m| m.is_exact())
    {
        let scene = Scene::soup(
            3,
            SceneParams {
                n: 800,
                ..default()
            },
        );
        let mut app = app_with(scene.config(IpsConfig {
            seed: 4,
            method: m,
            ..default()
        }));
        scene.spawn_in(app.world_mut());
        tick(&mut app, 30);
        counts.push((m, app.world().resource::<IpsStats>().total_contacts));
    }
    assert!(counts[0].1 > 0);
    assert!(counts.iter().all(|c| c.1 == counts[0].1), "{counts:?}");
}

// ---------------------------------------------------------------- probabilistic triggers

/// Runs a detect-only probabilistic rule on still particles for `ticks` and returns
/// (observed triggers, expected, variance).
fn measure(
    layout: &[(&str, Vec<Vec2>)],
    rule: ReactionRule,
    ticks: u64,
    expected_p: impl Fn(Vec2) -> f64,
) -> (f64, f64, f64) {
    let mut app = app(77);
    for (name, positions) in layout {
        let e = Preset::new(name.to_string(), positions.len().max(1)).spawn_in(app.world_mut());
        let mut pool = app.world_mut().get_mut::<ParticlePool>(e).unwrap();
        for p in positions {
            pool.spawn(still(*p, 0.001));
        }
    }
    let subject = rule.subject.clone();
    let name = rule.name.clone();
    app.world_mut().resource_mut::<ReactionRules>().add(rule);
    app.world_mut()
        .insert_resource(DetectionMethod::Probabilistic);
    tick(&mut app, ticks);
    let positions = &layout.iter().find(|(n, _)| *n == subject).unwrap().1;
    let (mut mean, mut var) = (0.0, 0.0);
    for p in positions {
        let q = expected_p(*p);
        mean += q * ticks as f64;
        var += q * (1.0 - q) * ticks as f64;
    }
    let got = app.world().resource::<IpsStats>().reactions_of(&name) as f64;
    (got, mean, var)
}

fn cell_centre(cx: i32, cy: i32) -> Vec2 {
    let c = 1.0 / 24.0;
    THESIS_BOUNDS.min + Vec2::new((cx as f32 + 0.5) * c, (cy as f32 + 0.5) * c)
}

#[test]
fn own_cell_probability_matches_count_over_total() {
    // Cells with different mixes: subject a, partner b, bystander c.
    let mixes = [(30, 10, 0), (5, 20, 5), (12, 0, 3), (8, 8, 8), (1, 40, 0)];
    let mut a = Vec::new();
    let mut b = Vec::new();
    let mut c = Vec::new();
    for (k, &(na, nb, nc)) in mixes.iter().enumerate() {
        let centre = cell_centre(10 + 3 * k as i32, 20);
        a.extend((0..na).map(|i| centre + Vec2::new(i as f32 * 1e-4, 0.0)));
        b.extend((0..nb).map(|i| centre + Vec2::new(0.0, i as f32 * 1e-4)));
        c.extend((0..nc).map(|i| centre - Vec2::new(i as f32 * 1e-4, 0.0)));
    }
    let probability = |p: Vec2| {
        let k = mixes
            .iter()
            .enumerate()
            .find(|(k, _)| cell_centre(10 + 3 * *k as i32, 20).distance(p) < 0.01)
            .unwrap()
            .1;
        k.1 as f64 / (k.0 + k.1 + k.2) as f64
    };
    let rule = ReactionRule::probabilistic(
        "a meets b",
        "a",
        &[("b", 1.0)],
        Kernel::own_cell(),
        Outcome::Detect,
    );
    let (got, mean, var) = measure(&[("a", a), ("b", b), ("c", c)], rule, 200, probability);
    assert!(
        (got - mean).abs() <= 4.0 * var.sqrt(),
        "observed {got}, expected {mean} ± {}",
        4.0 * var.sqrt()
    );
}

#[test]
fn snow_kernel_probability_matches_the_thesis_formula() {
    // Snow flakes at (20, 30); fire and steam in the rows below and beside.
    let snow: Vec<Vec2> = (0..20)
        .map(|i| cell_centre(20, 30) + Vec2::new(i as f32 * 1e-4, 0.0))
        .collect();
    let mut fire = Vec::new();
    let mut steam = Vec::new();
    let mut rain = Vec::new();
    let placements = [
        (0, 0, 3, 1, 2),
        (0, -1, 4, 0, 0),
        (-3, -2, 6, 2, 1),
        (4, -4, 9, 0, 3),
        (1, -5, 50, 0, 0),
        (5, -1, 50, 0, 0),
    ];
    for &(dx, dy, f, s, r) in &placements {
        let c = cell_centre(20 + dx, 30 + dy);
        fire.extend((0..f).map(|i| c + Vec2::new(0.0, i as f32 * 1e-4)));
        steam.extend((0..s).map(|i| c - Vec2::new(0.0, i as f32 * 1e-4)));
        rain.extend((0..r).map(|i| c + Vec2::new(i as f32 * 1e-4, 1e-4)));
    }
    // The formula written out independently: eff = F + St/2 over the own cell, plus
    // F/r² + St/(2r²) over the 4 rows below × 9 columns; effT = all counts over the same cells.
    let (mut eff, mut eff_t) = (0.0f64, 0.0f64);
    for &(dx, dy, f, s, r) in &placements {
        let own = dx == 0 && dy == 0;
        let inside = (-4..0).contains(&dy) && dx.abs() <= 4;
        if !(own || inside) {
            continue;
        }
        let w = if own { 1.0 } else { 1.0 / (dy * dy) as f64 };
        eff += w * (f as f64 + s as f64 / 2.0);
        eff_t += (f + s + r) as f64;
    }
    eff_t += snow.len() as f64;
    let p = eff / eff_t;
    let rule = ReactionRule::probabilistic(
        "snow melts",
        "snow",
        &[("fire", 1.0), ("steam", 0.5)],
        Kernel::below(4, 4),
        Outcome::Detect,
    );
    let layout = [
        ("snow", snow),
        ("fire", fire),
        ("steam", steam),
        ("rain", rain),
    ];
    let (got, mean, var) = measure(&layout, rule, 300, |_| p);
    assert!(p > 0.05 && p < 0.95, "a useful probability: {p}");
    assert!(
        (got - mean).abs() <= 4.0 * var.sqrt(),
        "observed {got}, expected {mean} ± {}",
        4.0 * var.sqrt()
    );
}

// ---------------------------------------------------------------- reactions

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
    let mut rules = ReactionRule::annihilate("a", "b").to_vec();
    // b also turns into c (the annihilation rule for b comes first and wins).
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
    registry: Res<SystemRegistry>,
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
    app.add_systems(FixedUpdate, rain_douses_low_fire.in_set(RuleSystems));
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

// ---------------------------------------------------------------- scenes

#[test]
fn fire_and_snow_transforms_show_in_the_counters_and_balance() {
    for method in [DetectionMethod::Probabilistic, DetectionMethod::Grid] {
        let scene = Scene::fire_and_snow(SceneParams::default());
        let mut app = app_with(scene.config(IpsConfig {
            seed: 3,
            method,
            ..default()
        }));
        scene.spawn_in(app.world_mut());
        common::tick(&mut app, 1);
        bevy_ips::run_ticks(&mut app, 1800, |app| {
            let stats = app.world().resource::<IpsStats>();
            assert!(
                stats.is_balanced(),
                "tick {}: {:?}",
                stats.tick,
                stats.systems
            );
        });
        let stats = app.world().resource::<IpsStats>();
        for (from, to) in [("rain", "steam"), ("steam", "rain"), ("snow", "rain")] {
            let n = stats.transforms_of(from, to);
            assert!(n > 0, "{method:?}: no {from} -> {to}");
        }
        // Every transformation spawned a particle or was counted as dropped.
        let steam = stats.system("steam").unwrap();
        assert_eq!(
            steam.counters.spawned + steam.counters.dropped,
            stats.transforms_of("rain", "steam"),
            "{method:?}"
        );
        assert!(stats.system("fire").unwrap().died(DeathCause::Reaction) > 0);
    }
}

#[test]
fn every_scene_and_method_is_deterministic() {
    let params = SceneParams {
        n: 300,
        ..default()
    };
    for name in scene_names() {
        let scene = Scene::by_name(name, params).unwrap();
        for method in DetectionMethod::ALL {
            if scene.supports(method).is_err() {
                continue;
            }
            let a = scene_hash(name, params, method, 21, 90);
            assert_eq!(
                a,
                scene_hash(name, params, method, 21, 90),
                "{name} / {method:?}"
            );
            assert_ne!(
                a,
                scene_hash(name, params, method, 22, 90),
                "{name} / {method:?}: seed ignored"
            );
        }
    }
}

#[test]
fn scenes_without_rules_refuse_detection_methods() {
    let scene = Scene::fire(SceneParams::default());
    assert!(scene.supports(DetectionMethod::Grid).is_err());
    assert!(scene.supports(DetectionMethod::Independent).is_ok());
    assert!(Scene::by_name("nope", SceneParams::default()).is_err());
}

// ---------------------------------------------------------------- cell keys

/// Mismatches between the grid's keys and the pools' positions, seen right after `BuildGrid`.
#[derive(Resource, Default)]
struct KeyCheck {
    checked: usize,
    wrong: usize,
    bound_below_max: usize,
}

fn check_keys(
    grid: Res<ParticleGrid>,
    registry: Res<SystemRegistry>,
    pools: Query<&ParticlePool>,
    mut check: ResMut<KeyCheck>,
) {
    for s in 0..grid.systems() {
        let pool = pools.get(registry.entity(s)).unwrap();
        let keys = grid.keys(s);
        assert_eq!(keys.len(), pool.len());
        for (k, p) in keys.iter().zip(pool.positions()) {
            check.checked += 1;
            check.wrong += (*k as usize != grid.cell_of(*p)) as usize;
        }
        check.bound_below_max += (grid.max_size(s) < pool.max_size()) as usize;
    }
}

/// Every third tick, between `Integrate` and `BuildGrid`, a game system nudges some particles and
/// spawns one: the keys the integrator wrote are then stale and must not be used.
fn nudge(mut pools: Query<&mut ParticlePool>, tick: Res<IpsTick>) {
    if !tick.0.is_multiple_of(3) {
        return;
    }
    for mut pool in &mut pools {
        for p in pool.positions_mut().iter_mut().step_by(5) {
            p.x += 0.13;
        }
        if tick.0.is_multiple_of(2) {
            pool.spawn(still(Vec2::new(0.3, -0.2), 0.05));
        }
    }
}

#[test]
fn grid_keys_always_match_the_positions() {
    for method in [
        DetectionMethod::Grid,
        DetectionMethod::Adaptive,
        DetectionMethod::Probabilistic,
    ] {
        for nudged in [false, true] {
            let scene = Scene::by_name("fire_and_snow", SceneParams::default()).unwrap();
            let mut app = app_with(scene.config(IpsConfig {
                seed: 3,
                method,
                ..Default::default()
            }));
            scene.spawn_in(app.world_mut());
            app.init_resource::<KeyCheck>().add_systems(
                FixedUpdate,
                check_keys
                    .after(IpsSystems::BuildGrid)
                    .before(IpsSystems::Interact),
            );
            if nudged {
                app.add_systems(
                    FixedUpdate,
                    nudge
                        .after(IpsSystems::Integrate)
                        .before(IpsSystems::BuildGrid),
                );
            }
            tick(&mut app, 240);
            let check = app.world().resource::<KeyCheck>();
            assert!(check.checked > 100_000, "{method:?}: {}", check.checked);
            assert_eq!(check.wrong, 0, "{method:?}, nudged {nudged}");
            assert_eq!(check.bound_below_max, 0, "{method:?}, nudged {nudged}");
        }
    }
}

#[test]
fn wide_and_baseline_loops_give_the_same_state() {
    // The AVX2 versions of the hot loops (picked at run time) and the baseline ones do the same
    // operations in the same order: the state is bit-identical. (On a CPU without AVX2 both runs
    // take the baseline and the test compares it with itself.)
    let run = |baseline: bool| {
        bevy_ips::math::simd::force_baseline(baseline);
        let mut hashes = Vec::new();
        for (scene, method) in [
            ("fire_and_snow", DetectionMethod::Probabilistic),
            ("fire_and_rain", DetectionMethod::Grid),
            ("soup2", DetectionMethod::Probabilistic),
        ] {
            let params = SceneParams {
                n: 40_000,
                ..Default::default()
            };
            hashes.push(scene_hash(scene, params, method, 11, 90));
        }
        bevy_ips::math::simd::force_baseline(false);
        hashes
    };
    assert_eq!(run(true), run(false));
}
