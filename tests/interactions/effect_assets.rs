//! Effects as assets: an `IpsEffect` spawns exactly its file's scene, changes in place when the
//! asset changes, goes away whole when despawned, saves back what it runs, and keeps its last
//! good version when a reload is refused.

use core::time::Duration;
use std::path::Path;

use bevy::asset::AssetPath;
use bevy::time::TimeUpdateStrategy;
use bevy_ips::effects::{
    EffectParts, EffectStats, IpsEffect, IpsEffectAsset, capture_effect, save_effect,
};
use bevy_ips::effects::{effect_to_ron, parse_effect};
use bevy_ips::rules::colliders::ColliderRules;
use bevy_ips::sim::state_hash;

use super::*;

fn config(seed: u64, method: DetectionMethod) -> IpsConfig {
    IpsConfig {
        seed,
        method,
        ..IpsConfig::thesis()
    }
}

fn scene(name: &str) -> EffectSpec {
    bevy_ips::scenes::scene(name, SceneParams::default()).unwrap()
}

#[test]
fn every_effect_file_spawned_as_an_asset_is_its_scene() {
    for name in scene_names() {
        let code = scene(name);
        let method = code.default_method();
        let want = run_scene_hash(code, method, 4, 300);
        let mut app = asset_app(config(4, method), None);
        let handle = app
            .world()
            .resource::<AssetServer>()
            .load(format!("effects/{name}.ips.ron"));
        let effect = app
            .world_mut()
            .spawn(IpsEffect::new(handle).with_world())
            .id();
        wait_applied(&mut app, effect);
        assert_eq!(app.world().resource::<IpsTick>().0, 0, "{name}");
        go(&mut app);
        tick(&mut app, 300);
        assert_eq!(state_hash(app.world_mut()), want, "{name}");
    }
}

fn emitter_rate(app: &mut App, system: &str) -> f32 {
    let target = system_entity(app, system);
    let mut q = app.world_mut().query::<(&Emitter, &EmitsInto)>();
    q.iter(app.world())
        .find(|(_, into)| into.0 == target)
        .map(|(e, _)| e.rate)
        .unwrap()
}

/// The system called `name` (found in the world: the registry is rebuilt only by a tick).
fn system_entity(app: &mut App, name: &str) -> Entity {
    let mut q = app.world_mut().query::<(Entity, &ParticleSystem)>();
    q.iter(app.world())
        .find(|(_, s)| s.name == name)
        .map(|(e, _)| e)
        .unwrap()
}

#[test]
fn a_changed_asset_changes_the_running_effect_in_place() {
    let mut app = asset_app(config(1, DetectionMethod::Probabilistic), None);
    let original = scene("fire_and_snow");
    let (effect, handle) = spawn_added(&mut app, original.clone());
    go(&mut app);
    tick(&mut app, 240);
    // A live edit of something the next version does not change.
    let rain = system_entity(&mut app, "rain");
    app.world_mut()
        .entity_mut(rain)
        .insert(Acceleration(Vec2::new(0.0, -2.0)));
    let fire_ids: Vec<u32> = pool(&app, "fire").ids().to_vec();
    assert!(fire_ids.len() > 500, "{}", fire_ids.len());
    assert!(pool(&app, "snow").len() > 10, "snow to shrink");

    let mut next = original.clone();
    let fire = next
        .systems
        .iter_mut()
        .find(|p| p.system.name == "fire")
        .unwrap();
    *fire = fire.clone().with_rate(1200.0);
    let snow = next
        .systems
        .iter_mut()
        .find(|p| p.system.name == "snow")
        .unwrap();
    snow.capacity = 10;
    let mut sparks = Preset::new("sparks", 100);
    let point = EmitterShape::Point { spread: Vec2::ZERO };
    sparks.emitter = Some((Emitter::new(point, 50.0), Vec2::ZERO));
    next.systems.push(sparks);
    let _ = app
        .world_mut()
        .resource_mut::<Assets<IpsEffectAsset>>()
        .insert(handle.id(), IpsEffectAsset(next));
    // The clock stands still for the updates that apply it: the particles are the same ones.
    app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::ZERO));
    for _ in 0..3 {
        app.update();
    }
    assert_eq!(app.world().resource::<EffectStats>().reloads, 1);
    assert_eq!(
        pool(&app, "fire").ids(),
        &fire_ids[..],
        "the fire's particles stay"
    );
    assert_eq!(emitter_rate(&mut app, "fire"), 1200.0);
    let snow = pool(&app, "snow");
    assert_eq!(
        (snow.capacity(), snow.len()),
        (10, 10),
        "the youngest that fit stay"
    );
    let sparks = system_entity(&mut app, "sparks");
    assert!(
        app.world().get::<Emitters>(sparks).is_some(),
        "the new system has its emitter"
    );
    let rain_accel = app.world().get::<Acceleration>(rain).unwrap().0;
    assert_eq!(
        rain_accel,
        Vec2::new(0.0, -2.0),
        "a live edit the file did not touch stays"
    );
    go(&mut app);
    tick(&mut app, 60);
    assert!(pool(&app, "sparks").len() >= 49, "the new system runs");

    // Back to the first version: the new system goes, the fire's rate comes back.
    let _ = app
        .world_mut()
        .resource_mut::<Assets<IpsEffectAsset>>()
        .insert(handle.id(), IpsEffectAsset(original.clone()));
    tick(&mut app, 3);
    assert_eq!(app.world().resource::<EffectStats>().reloads, 2);
    assert!(
        app.world()
            .resource::<ParticleSystemRegistry>()
            .index_of("sparks")
            .is_none()
    );
    assert_eq!(emitter_rate(&mut app, "fire"), 400.0);
    let emitters = app
        .world_mut()
        .query::<&Emitter>()
        .iter(app.world())
        .count();
    let want = original
        .systems
        .iter()
        .filter(|p| p.emitter.is_some())
        .count();
    assert_eq!(emitters, want, "no emitter left behind");

    // Revert writes every setting of the asset again, live edits included.
    IpsEffect::revert(app.world_mut(), effect);
    tick(&mut app, 1);
    let want = original
        .systems
        .iter()
        .find(|p| p.system.name == "rain")
        .and_then(|p| p.acceleration.map(|a| a.0))
        .unwrap_or(Vec2::ZERO);
    let now = app
        .world()
        .get::<Acceleration>(rain)
        .map_or(Vec2::ZERO, |a| a.0);
    assert_eq!(now, want);
}

#[test]
fn despawning_an_effect_removes_what_it_spawned_and_effects_share_names() {
    let mut app = asset_app(config(2, DetectionMethod::Grid), None);
    let (a, _) = spawn_added(&mut app, scene("fire_and_rain"));
    // A second effect whose rule names the first one's fire.
    let mut snow = scene("snow");
    snow.uses = vec!["fire".into()];
    snow.rules = vec![ReactionRule::on_contact(
        "snow douses fire",
        "snow",
        &["fire"],
        Outcome::Die,
    )];
    let (b, _) = spawn_added(&mut app, snow);
    go(&mut app);
    tick(&mut app, 30);
    let reg = app.world().resource::<ParticleSystemRegistry>();
    assert_eq!(reg.len(), 3);
    let rules = app.world().resource::<ReactionRules>();
    assert_eq!(rules.owned(a).count(), scene("fire_and_rain").rules.len());
    assert_eq!(rules.owned(b).count(), 1);
    assert!(rules.errors().is_empty(), "{:?}", rules.errors());

    app.world_mut().despawn(a);
    tick(&mut app, 2);
    let names: Vec<String> = app
        .world()
        .resource::<ParticleSystemRegistry>()
        .entries()
        .iter()
        .map(|e| e.name.clone())
        .collect();
    assert_eq!(names, ["snow"]);
    let rules = app.world().resource::<ReactionRules>();
    assert_eq!(rules.rules().len(), 1, "only the snow's rule is left");
    let emitters = app
        .world_mut()
        .query::<&Emitter>()
        .iter(app.world())
        .count();
    assert_eq!(emitters, 1, "the snow's emitter only");
    assert_eq!(
        app.world().get::<EffectParts>(b).unwrap().entities().len(),
        2
    );

    app.world_mut().despawn(b);
    tick(&mut app, 1);
    assert!(app.world().resource::<ParticleSystemRegistry>().is_empty());
    assert!(app.world().resource::<ReactionRules>().is_empty());
    assert!(app.world().resource::<ColliderRules>().rules().is_empty());
}

#[test]
fn the_effect_moves_with_its_entity() {
    let mut app = asset_app(config(3, DetectionMethod::Independent), None);
    let handle = app
        .world_mut()
        .resource_mut::<Assets<IpsEffectAsset>>()
        .add(IpsEffectAsset(scene("fire")));
    let effect = app
        .world_mut()
        .spawn((IpsEffect::new(handle), Transform::from_xyz(1.0, 0.5, 0.0)))
        .id();
    wait_applied(&mut app, effect);
    go(&mut app);
    tick(&mut app, 30);
    let fire = pool(&app, "fire");
    let mean = fire.positions().iter().sum::<Vec2>() / fire.len() as f32;
    // The file's fire is at (0, -0.8); the entity moves it by (1, 0.5).
    assert!(
        (mean.x - 1.0).abs() < 0.1 && mean.y > -0.35 && mean.y < 0.0,
        "{mean}"
    );
}

#[test]
fn save_writes_what_runs_and_loading_it_again_gives_the_same_effect() {
    let dir = temp_dir("save");
    let file = dir.join("fire_and_snow.ips.ron");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/effects/fire_and_snow.ips.ron"),
        &file,
    )
    .unwrap();
    let mut app = asset_app(config(5, DetectionMethod::Probabilistic), Some(&dir));
    let path = AssetPath::from("fire_and_snow.ips.ron").with_source("tmp");
    let handle = app.world().resource::<AssetServer>().load(path);
    let effect = app
        .world_mut()
        .spawn(IpsEffect::new(handle).with_world())
        .id();
    wait_applied(&mut app, effect);
    // Unedited, the running effect is the file.
    let running = capture_effect(app.world(), effect).unwrap();
    assert_eq!(
        effect_to_ron(&running),
        effect_to_ron(&scene("fire_and_snow"))
    );

    // A live edit (the panel's), saved.
    let fire = system_entity(&mut app, "fire");
    let emitter = app.world().get::<Emitters>(fire).unwrap().entities()[0];
    app.world_mut().get_mut::<Emitter>(emitter).unwrap().rate = 777.0;
    let written = save_effect(app.world_mut(), effect).unwrap();
    assert!(written.ends_with("fire_and_snow.ips.ron"), "{written}");
    let text = std::fs::read_to_string(&file).unwrap();
    let saved = parse_effect("saved", &text).unwrap();
    let fire = saved
        .systems
        .iter()
        .find(|p| p.system.name == "fire")
        .unwrap();
    assert_eq!(fire.emitter.as_ref().unwrap().0.rate, 777.0);
    // Load → save → load: the same effect.
    assert_eq!(
        effect_to_ron(&saved),
        effect_to_ron(&capture_effect(app.world(), effect).unwrap())
    );
    let mut again = asset_app(config(5, DetectionMethod::Probabilistic), Some(&dir));
    let path = AssetPath::from("fire_and_snow.ips.ron").with_source("tmp");
    let handle = again.world().resource::<AssetServer>().load(path);
    let e2 = again
        .world_mut()
        .spawn(IpsEffect::new(handle).with_world())
        .id();
    wait_applied(&mut again, e2);
    assert_eq!(
        effect_to_ron(&capture_effect(again.world(), e2).unwrap()),
        effect_to_ron(&saved)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_reload_keeps_the_last_good_version() {
    let dir = temp_dir("bad_reload");
    let file = dir.join("fire_and_rain.ips.ron");
    let good = effect_to_ron(&scene("fire_and_rain"));
    std::fs::write(&file, &good).unwrap();
    let mut app = asset_app(config(6, DetectionMethod::Grid), Some(&dir));
    let path = AssetPath::from("fire_and_rain.ips.ron").with_source("tmp");
    let handle = app.world().resource::<AssetServer>().load(path.clone());
    let effect = app
        .world_mut()
        .spawn(IpsEffect::new(handle).with_world())
        .id();
    wait_applied(&mut app, effect);
    go(&mut app);
    tick(&mut app, 60);
    // Half a file, then a rate of NaN: both refused, the effect runs on.
    for bad in [
        good[..good.len() / 2].to_string(),
        good.replacen("rate: 400.0", "rate: NaN", 1),
    ] {
        let failures = app.world().resource::<EffectStats>().failures;
        std::fs::write(&file, bad).unwrap();
        app.world().resource::<AssetServer>().reload(path.clone());
        for _ in 0..2000 {
            tick(&mut app, 1);
            if app.world().resource::<EffectStats>().failures > failures {
                break;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        let stats = app.world().resource::<EffectStats>();
        assert_eq!(stats.failures, failures + 1);
        let line = stats.last_error.clone().unwrap();
        assert!(line.contains("fire_and_rain.ips.ron"), "{line}");
        assert!(!line.contains('\n'), "one line, no backtrace: {line}");
        assert_eq!(stats.reloads, 0);
        assert_eq!(emitter_rate(&mut app, "fire"), 400.0);
        assert_eq!(app.world().resource::<ParticleSystemRegistry>().len(), 2);
        let rules = scene("fire_and_rain").rules.len();
        assert_eq!(app.world().resource::<ReactionRules>().rules().len(), rules);
    }
    // A good version again is applied.
    std::fs::write(&file, good.replacen("rate: 400.0", "rate: 500.0", 1)).unwrap();
    app.world().resource::<AssetServer>().reload(path);
    for _ in 0..2000 {
        tick(&mut app, 1);
        if app.world().resource::<EffectStats>().reloads > 0 {
            break;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    assert_eq!(emitter_rate(&mut app, "fire"), 500.0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_effect_with_its_world_sets_the_bounds_cell_and_method() {
    let mut app = asset_app(config(7, DetectionMethod::Grid), None);
    let mut s = scene("fire_and_rain");
    s.bounds = Rect::new(-2.0, -1.5, 2.0, 1.5);
    s.cell_size = Some(0.05);
    s.method = Some(DetectionMethod::Adaptive);
    let text = effect_to_ron(&s);
    assert!(text.contains("method: Some(Adaptive)"), "{text}");
    let (_, handle) = spawn_added(&mut app, parse_effect("m", &text).unwrap());
    let config = app.world().resource::<IpsConfig>();
    assert_eq!((config.bounds, config.cell_size), (s.bounds, 0.05));
    assert_eq!(
        *app.world().resource::<DetectionMethod>(),
        DetectionMethod::Adaptive
    );
    // A reload that changes the method switches it.
    s.method = Some(DetectionMethod::Probabilistic);
    let _ = app
        .world_mut()
        .resource_mut::<Assets<IpsEffectAsset>>()
        .insert(handle.id(), IpsEffectAsset(s));
    for _ in 0..3 {
        app.update();
    }
    assert_eq!(
        *app.world().resource::<DetectionMethod>(),
        DetectionMethod::Probabilistic
    );
}

#[test]
fn saving_the_file_changes_the_running_effect() {
    let dir = temp_dir("watch");
    let file = dir.join("fire_and_rain.ips.ron");
    let good = effect_to_ron(&scene("fire_and_rain"));
    std::fs::write(&file, &good).unwrap();
    let mut app = asset_app_watching(config(8, DetectionMethod::Grid), Some(&dir), true);
    let path = AssetPath::from("fire_and_rain.ips.ron").with_source("tmp");
    let handle = app.world().resource::<AssetServer>().load(path);
    let effect = app
        .world_mut()
        .spawn(IpsEffect::new(handle).with_world())
        .id();
    wait_applied(&mut app, effect);
    go(&mut app);
    tick(&mut app, 10);
    // The watcher starts with the asset server; give it a moment before the edit.
    std::thread::sleep(Duration::from_millis(500));
    std::fs::write(&file, good.replacen("rate: 400.0", "rate: 1200.0", 1)).unwrap();
    let saved = std::time::Instant::now();
    while app.world().resource::<EffectStats>().reloads == 0 {
        assert!(
            saved.elapsed().as_secs() < 30,
            "no reload 30 s after the file was saved"
        );
        tick(&mut app, 1);
        std::thread::sleep(Duration::from_millis(5));
    }
    println!(
        "reloaded {:.2} s after the save",
        saved.elapsed().as_secs_f64()
    );
    assert_eq!(emitter_rate(&mut app, "fire"), 1200.0);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Replaces the asset behind `handle` with `scene` and lets the effect try it.
fn replace_asset(app: &mut App, handle: &Handle<IpsEffectAsset>, scene: EffectSpec) {
    let _ = app
        .world_mut()
        .resource_mut::<Assets<IpsEffectAsset>>()
        .insert(handle.id(), IpsEffectAsset(scene));
    for _ in 0..3 {
        app.update();
    }
}

/// A system that a reload removes while the clock stands still (no tick that frame) leaves the
/// registry at the next tick: the registry does not depend on removal events, which a frame
/// without a tick drops.
#[test]
fn a_system_removed_on_a_frame_without_a_tick_leaves_the_registry() {
    use bevy::time::TimeUpdateStrategy;
    let mut app = asset_app(config(3, DetectionMethod::Grid), None);
    let (_, handle) = spawn_added(&mut app, scene("fire"));
    go(&mut app);
    tick(&mut app, 10);
    assert_eq!(app.world().resource::<ParticleSystemRegistry>().len(), 1);
    app.insert_resource(TimeUpdateStrategy::ManualDuration(
        core::time::Duration::ZERO,
    ));
    let mut empty = scene("fire");
    empty.systems.clear();
    replace_asset(&mut app, &handle, empty);
    go(&mut app);
    tick(&mut app, 2);
    let registry = app.world().resource::<ParticleSystemRegistry>();
    assert_eq!(registry.len(), 0, "{:?}", registry.entries());
}

#[test]
fn a_refused_reload_leaves_the_world_as_its_twin_that_never_saw_it() {
    let start = || {
        let mut app = asset_app(config(8, DetectionMethod::Grid), None);
        let (effect, handle) = spawn_added(&mut app, scene("fire_and_rain"));
        go(&mut app);
        tick(&mut app, 30);
        (app, effect, handle)
    };
    let (mut twin, ..) = start();
    let (mut app, _, handle) = start();
    // Versions that change the method, the rules, a rate and drop a system, but end in a value
    // that cannot be taken: a cell too fine for the world, or a pool that cannot be reserved.
    let bad = |last: &dyn Fn(&mut EffectSpec)| {
        let mut s = scene("fire_and_rain");
        s.method = Some(DetectionMethod::Naive);
        s.rules.reverse();
        s.rules.pop();
        s.systems[0].emitter.as_mut().unwrap().0.rate = 5.0;
        s.systems.truncate(1);
        last(&mut s);
        s
    };
    let too_fine = bad(&|s: &mut EffectSpec| s.cell_size = Some(1e-6));
    let mut tries = vec![too_fine];
    if ParticlePool::try_new(ParticlePool::MAX_CAPACITY, Default::default()).is_err() {
        tries.push(bad(&|s: &mut EffectSpec| {
            s.systems[0].capacity = ParticlePool::MAX_CAPACITY
        }));
    } else {
        eprintln!(
            "this machine reserves {} particles: that case is skipped",
            u32::MAX
        );
    }
    let refused = tries.len() as u64;
    for s in tries {
        replace_asset(&mut app, &handle, s);
    }
    assert_eq!(app.world().resource::<EffectStats>().failures, refused);
    // The twin ran the same updates with nothing refused.
    for _ in 0..3 * refused {
        twin.update();
    }
    tick(&mut app, 60);
    tick(&mut twin, 60);
    assert_eq!(
        app.world().resource::<IpsTick>().0,
        twin.world().resource::<IpsTick>().0
    );
    assert_eq!(state_hash(app.world_mut()), state_hash(twin.world_mut()));
    assert_eq!(
        *app.world().resource::<DetectionMethod>(),
        DetectionMethod::Grid
    );
}

#[test]
fn a_reloaded_effect_keeps_its_rules_rank() {
    let mut app = asset_app(config(9, DetectionMethod::Grid), None);
    let (effect, handle) = spawn_added(&mut app, scene("fire_and_rain"));
    // A rule of the game's after the effect's.
    let mut game = ReactionRule::annihilate("fire", "rain");
    game.name = "game".into();
    app.world_mut().resource_mut::<ReactionRules>().add(game);
    let names = |app: &App| -> Vec<String> {
        let rules = app.world().resource::<ReactionRules>();
        rules.rules().iter().map(|r| r.name.clone()).collect()
    };
    let before = names(&app);
    assert_eq!(before.last().map(String::as_str), Some("game"));
    let mut s = scene("fire_and_rain");
    s.rules[0].name = "renamed".into();
    replace_asset(&mut app, &handle, s.clone());
    let after = names(&app);
    assert_eq!(after.len(), before.len());
    assert_eq!(
        after[0], "renamed",
        "the effect's rules stay first: {after:?}"
    );
    assert_eq!(after.last().map(String::as_str), Some("game"));
    let owned: Vec<String> = app
        .world()
        .resource::<ReactionRules>()
        .owned(effect)
        .map(|r| r.name.clone())
        .collect();
    assert_eq!(
        owned,
        s.rules.iter().map(|r| r.name.clone()).collect::<Vec<_>>()
    );
}

#[test]
fn a_reloaded_effect_changes_its_fields_and_keeps_their_heat() {
    use bevy_ips::fields::Fields;
    let mut app = asset_app(config(9, DetectionMethod::Grid), None);
    let (_, handle) = spawn_added(&mut app, scene("fire_and_snow_heat"));
    go(&mut app);
    tick(&mut app, 120);
    let heat = |app: &App| {
        let f = app.world().resource::<Fields>().get("heat").cloned();
        f.expect("the effect's field is there")
    };
    let before = heat(&app);
    assert!(
        before.max() > 20.0,
        "the fire warms the air: {}",
        before.max()
    );
    // A reload that only changes the conductivity: the heat stays where it was.
    let mut s = scene("fire_and_snow_heat");
    s.fields[0].conductivity *= 2.0;
    replace_asset(&mut app, &handle, s.clone());
    let after = heat(&app);
    assert_eq!(after.spec().conductivity, s.fields[0].conductivity);
    // (Three frames ran since: the heat moved a little, but it was not reset to the ambient.)
    assert!(
        after.max() > 0.5 * before.max(),
        "{} then {}",
        before.max(),
        after.max()
    );
    // A bad field is refused whole: the running field is untouched.
    let mut bad = s.clone();
    bad.fields[0].relaxation = f32::NAN;
    bad.fields[0].conductivity = 1.0;
    replace_asset(&mut app, &handle, bad);
    assert_eq!(heat(&app).spec().conductivity, s.fields[0].conductivity);
    // A version without the field removes it.
    let mut gone = s;
    gone.fields.clear();
    for p in &mut gone.systems {
        p.deposits.clear();
    }
    gone.rules
        .retain(|r| !matches!(r.trigger, bevy_ips::rules::Trigger::Field { .. }));
    replace_asset(&mut app, &handle, gone);
    assert!(app.world().resource::<Fields>().get("heat").is_none());
}

/// A reload that changes only the world's bounds or cell is checked against the fields before
/// anything changes: refused whole when a field cannot cover the new world, else the fields are
/// on the new bounds at once.
#[test]
fn a_reload_of_the_bounds_alone_is_checked_against_the_fields() {
    use bevy_ips::fields::{Fields, MAX_FIELD_CELLS};
    let mut app = asset_app(config(9, DetectionMethod::Grid), None);
    let base = scene("fire_and_snow_heat");
    let (effect, handle) = spawn_added(&mut app, base.clone());
    go(&mut app);
    tick(&mut app, 30);
    // The field's cells are the interaction grid's.
    assert!(base.fields[0].cell_size.is_none());
    let field_cell = app.world().resource::<IpsConfig>().cell_size;
    // Bounds the interaction grid can take but the field not: more than its cell budget.
    let side = field_cell * (MAX_FIELD_CELLS as f32).sqrt() * 1.5;
    let mut huge = base.clone();
    huge.bounds = Rect::new(0.0, 0.0, side, side);
    let failures = app.world().resource::<EffectStats>().failures;
    replace_asset(&mut app, &handle, huge);
    let stats = app.world().resource::<EffectStats>();
    assert_eq!(stats.failures, failures + 1, "refused");
    let line = stats.last_error.clone().unwrap_or_default();
    assert!(line.contains("heat") && line.contains("cells"), "{line}");
    assert_eq!(app.world().resource::<IpsConfig>().bounds, base.bounds);
    let state = app.world().get::<bevy_ips::effects::EffectState>(effect);
    let applied = state.unwrap().applied();
    assert_eq!(applied.map(|s| s.bounds), Some(base.bounds));
    // A cell alone that the interaction grid can take but the field not: refused the same way.
    let area = base.bounds.width() * base.bounds.height();
    let fine = (area / (2.0 * MAX_FIELD_CELLS as f32)).sqrt();
    let mut finer = base.clone();
    finer.cell_size = Some(fine);
    replace_asset(&mut app, &handle, finer);
    let stats = app.world().resource::<EffectStats>();
    assert_eq!(
        stats.failures,
        failures + 2,
        "a cell-only reload is checked too"
    );
    assert_eq!(app.world().resource::<IpsConfig>().cell_size, field_cell);
    // Bounds moved by a few cells: taken, and the field is on them before the next tick.
    let mut moved = base.clone();
    let shift = Vec2::new(3.0 * field_cell, 0.0);
    moved.bounds = Rect::from_corners(base.bounds.min + shift, base.bounds.max + shift);
    replace_asset(&mut app, &handle, moved.clone());
    assert_eq!(app.world().resource::<IpsConfig>().bounds, moved.bounds);
    let g = *app
        .world()
        .resource::<Fields>()
        .get("heat")
        .unwrap()
        .geometry();
    assert!(
        (g.origin - moved.bounds.min).abs().max_element() < 0.5 * field_cell,
        "{g:?}"
    );
}

/// A reload that changes a force rule's stiffness changes the running rule and keeps every
/// particle (the liquid is not spawned again), and a bad one is refused whole.
#[test]
fn a_reload_that_stiffens_the_liquid_keeps_its_particles() {
    use bevy_ips::rules::forces::ForceRules;
    let mut app = asset_app(config(4, DetectionMethod::Grid), None);
    let (_, handle) = spawn_added(&mut app, scene("dam_break"));
    go(&mut app);
    tick(&mut app, 60);
    let ids = |app: &App| {
        let mut v = pool(app, "water").ids().to_vec();
        v.sort_unstable();
        v
    };
    let before = ids(&app);
    assert_eq!(before.len(), 3000);
    let stiffness = |app: &App| {
        let rules = app.world().resource::<ForceRules>();
        rules.rules()[0].pressure.unwrap().stiffness
    };
    let mut s = scene("dam_break");
    s.forces[0].pressure.as_mut().unwrap().stiffness *= 2.0;
    let want = s.forces[0].pressure.unwrap().stiffness;
    replace_asset(&mut app, &handle, s.clone());
    assert_eq!(stiffness(&app), want);
    assert_eq!(ids(&app), before, "the same particles, none spawned again");
    let mut bad = s;
    bad.forces[0].pressure.as_mut().unwrap().stiffness = -1.0;
    replace_asset(&mut app, &handle, bad);
    assert_eq!(stiffness(&app), want, "a bad reload is refused whole");
    assert_eq!(ids(&app), before);
}

#[test]
fn a_reload_adds_a_spawn_rule_and_an_emitter_s_motion_in_place() {
    use bevy_ips::rules::spawns::{SpawnRule, SpawnRules};
    let mut app = asset_app(config(4, DetectionMethod::Probabilistic), None);
    let (_, handle) = spawn_added(&mut app, scene("fire_and_snow"));
    go(&mut app);
    tick(&mut app, 30);
    let fire = |app: &mut App| {
        let mut q = app.world_mut().query::<(&Emitter, &EmitsInto)>();
        let registry = app.world().resource::<ParticleSystemRegistry>();
        let target = registry.entity(registry.index_of("fire").unwrap());
        q.iter(app.world())
            .find(|(_, into)| into.0 == target)
            .map(|(e, _)| e.clone())
            .unwrap()
    };
    let mut s = scene("fire_and_snow");
    let embers = SpawnRule::on_death("embers", "fire", "steam", 1);
    s.spawns.push(embers.on_birth());
    let (e, _) = s.systems[0].emitter.as_mut().unwrap();
    e.inherit_velocity = 0.5;
    e.per_distance = 2.0;
    e.space = SimulationSpace::Local;
    replace_asset(&mut app, &handle, s.clone());
    assert_eq!(app.world().resource::<SpawnRules>().rules().len(), 1);
    let e = fire(&mut app);
    assert_eq!((e.inherit_velocity, e.per_distance), (0.5, 2.0));
    assert_eq!(e.space, SimulationSpace::Local);
    // Every flame born from now on makes a puff of steam (or is counted as dropped).
    let counts = |app: &App| {
        let steam = pool(app, "steam").counters();
        (
            steam.spawned + steam.dropped,
            pool(app, "fire").counters().spawned,
        )
    };
    let before = counts(&app);
    tick(&mut app, 30);
    let after = counts(&app);
    let born = after.1 - before.1;
    assert!(born > 0);
    assert!(
        after.0 - before.0 >= born,
        "{born} flames born, {before:?} → {after:?}"
    );
    let mut bad = s;
    bad.spawns[0].emit = "stem".into();
    bad.systems[0].emitter.as_mut().unwrap().0.per_distance = 9.0;
    replace_asset(&mut app, &handle, bad);
    assert_eq!(
        fire(&mut app).per_distance,
        2.0,
        "a bad reload is refused whole"
    );
    assert_eq!(
        app.world().resource::<SpawnRules>().rules()[0].emit,
        "steam"
    );
}
