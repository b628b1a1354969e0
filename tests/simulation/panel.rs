//! The panel driven as a user drives it: synthetic pointer and keyboard input through
//! `egui_kittest`, widgets found by their accessible labels, in the thesis's fire and snow, whose
//! counts change every tick. Each test checks what the edit did to the simulation, against a twin
//! app that was not edited where the effect is statistical.

use core::time::Duration;

use bevy::prelude::*;
use bevy_egui::egui;
use bevy_egui::egui::accesskit::Role;
use egui_kittest::kittest::{NodeT, Queryable};
use egui_kittest::{Harness, HarnessBuilder};

use bevy_ips::config::DetectionMethod;
use bevy_ips::detect::ParticleGrid;
use bevy_ips::effects::EffectSpec;
use bevy_ips::effects::IpsEffect;
use bevy_ips::effects::parse_effect;
use bevy_ips::effects::{ActiveSpec, reset_active_spec};
use bevy_ips::rules::colliders::ColliderRules;
use bevy_ips::rules::{ReactionCounts, ReactionRules};
use bevy_ips::scenes::SceneParams;
use bevy_ips::sim::{
    Acceleration, ColorOverLife, EmitsInto, Emitter, ParticlePool, ParticleSystem,
    ParticleTemplate, SimulationSpace,
};
use bevy_ips::stats::IpsStats;
use bevy_ips::testing::{headless_app, run_ticks};
use bevy_ips::ui::tuning_ui;
use bevy_ips::{DEFAULT_TIMESTEP, IpsConfig, IpsTick};

/// Fire and snow under the probabilistic method (as its example starts), one tick per update.
fn scene_app(seed: u64) -> App {
    scene_app_of("fire_and_snow", seed)
}

/// The scene `make` builds, probabilistic, one tick per update.
fn scene_app_of(name: &str, seed: u64) -> App {
    let scene = bevy_ips::scenes::scene(name, SceneParams::default()).unwrap();
    let config = scene.config(IpsConfig {
        seed,
        method: DetectionMethod::Probabilistic,
        ..IpsConfig::thesis()
    });
    let mut app = headless_app(config, Duration::from_secs_f64(DEFAULT_TIMESTEP));
    app.insert_resource(ActiveSpec(scene));
    reset_active_spec(app.world_mut());
    app
}

/// The panel over `app`, tall enough that no section needs scrolling.
fn panel(app: App) -> Harness<'static, App> {
    HarnessBuilder::default()
        .with_size(egui::vec2(460.0, 3000.0))
        .build_ui_state(|ui, app: &mut App| tuning_ui(ui, app.world_mut()), app)
}

/// `n` simulation ticks, the panel drawn after each.
fn ticks(h: &mut Harness<'static, App>, n: usize) {
    for _ in 0..n {
        h.state_mut().update();
        h.step();
    }
}

/// Lets egui take the queued input and settle (a click is seen on the next frame).
fn settle(h: &mut Harness<'static, App>) {
    h.run_steps(3);
}

/// Runs `app` for `n` ticks without a panel.
fn run(app: &mut App, n: usize) {
    for _ in 0..n {
        app.update();
    }
}

fn entity_of(world: &mut World, name: &str) -> Entity {
    world
        .query::<(Entity, &ParticleSystem)>()
        .iter(world)
        .find(|(_, s)| s.name == name)
        .map(|(e, _)| e)
        .unwrap_or_else(|| panic!("no system '{name}'"))
}

fn alive(app: &mut App, name: &str) -> usize {
    let e = entity_of(app.world_mut(), name);
    app.world().get::<ParticlePool>(e).unwrap().len()
}

fn emitter_of(app: &mut App, name: &str) -> Emitter {
    let target = entity_of(app.world_mut(), name);
    let world = app.world_mut();
    world
        .query::<(&Emitter, &EmitsInto)>()
        .iter(world)
        .find(|(_, into)| into.0 == target)
        .map(|(e, _)| e.clone())
        .unwrap()
}

/// Clicks the heading of the system section whose heading starts with `name`.
fn open_system(h: &mut Harness<'static, App>, name: &str) {
    let prefix = format!("{name} — ");
    h.get_by(|n| n.label().is_some_and(|l| l.starts_with(&prefix)))
        .click();
    settle(h);
}

/// Drags from `from` to `to` in three moves, as a hand would.
fn drag(h: &mut Harness<'static, App>, from: egui::Pos2, to: egui::Pos2) {
    h.hover_at(from);
    h.step();
    h.drag_at(from);
    h.step();
    for k in 1..=3 {
        h.hover_at(from.lerp(to, k as f32 / 3.0));
        h.step();
    }
    h.drop_at(to);
    settle(h);
}

/// Drags the slider labelled `label` to its right (`to_right`) or left end.
fn drag_slider(h: &mut Harness<'static, App>, label: &str, to_right: bool) {
    let rect = h.get_by_role_and_label(Role::Slider, label).rect();
    let (from, to) = if to_right {
        (rect.center(), rect.right_center() + egui::vec2(20.0, 0.0))
    } else {
        (rect.center(), rect.left_center() - egui::vec2(20.0, 0.0))
    };
    drag(h, from, to);
}

/// Clicks the number field labelled `label`, types `text` over its value and presses Enter.
fn type_into(h: &mut Harness<'static, App>, label: &str, text: &str) {
    h.get_by_role_and_label(Role::SpinButton, label).click();
    settle(h);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.get_by_role_and_label(Role::SpinButton, label)
        .type_text(text);
    h.step();
    h.key_press(egui::Key::Enter);
    settle(h);
}

fn has_slider(h: &Harness<'static, App>, label: &str) -> bool {
    h.query_by_role_and_label(Role::Slider, label).is_some()
}

#[test]
fn a_section_stays_open_while_its_counts_change() {
    let mut h = panel(scene_app(1));
    ticks(&mut h, 30);
    assert!(!has_slider(&h, "rate /s"), "every section starts closed");
    open_system(&mut h, "fire");
    assert!(has_slider(&h, "rate /s"), "clicking the fire row opens it");
    let mut headings = std::collections::HashSet::new();
    for _ in 0..100 {
        ticks(&mut h, 1);
        assert!(has_slider(&h, "rate /s"), "the fire section closed");
        let heading = h
            .get_by(|n| n.label().is_some_and(|l| l.starts_with("fire — ")))
            .accesskit_node()
            .label()
            .unwrap();
        headings.insert(heading);
    }
    assert!(
        headings.len() > 10,
        "the count in the heading changed: {headings:?}"
    );
    // A method switch and a reset keep it open too.
    h.state_mut().insert_resource(DetectionMethod::Grid);
    ticks(&mut h, 2);
    assert!(has_slider(&h, "rate /s"));
    h.get_by_label("reset").click();
    settle(&mut h);
    assert_eq!(h.state().world().resource::<IpsTick>().0, 0, "reset ran");
    ticks(&mut h, 2);
    assert!(has_slider(&h, "rate /s"), "the section survives the reset");
}

#[test]
fn sections_come_in_draw_order_then_name() {
    let mut h = panel(scene_app(1));
    ticks(&mut h, 1);
    let mut headings: Vec<(f32, String)> = h
        .get_all_by(|n| {
            n.label()
                .is_some_and(|l| l.contains(" — ") && l.contains(" / "))
        })
        .map(|n| (n.rect().top(), n.accesskit_node().label().unwrap()))
        .collect();
    headings.sort_by(|a, b| a.0.total_cmp(&b.0));
    let names: Vec<&str> = headings
        .iter()
        .map(|(_, l)| l.split(" — ").next().unwrap())
        .collect();
    // All four systems draw at order 0 except snow (see the presets): sorted by order, then name.
    let world = h.state_mut().world_mut();
    let mut expected: Vec<(i32, String)> = world
        .query::<&ParticleSystem>()
        .iter(world)
        .map(|s| (s.draw_order, s.name.to_string()))
        .collect();
    expected.sort();
    let expected: Vec<&str> = expected.iter().map(|(_, n)| n.as_str()).collect();
    assert_eq!(names, expected);
}

#[test]
fn dragging_the_rate_slider_raises_the_rate_and_the_population() {
    let mut twin = scene_app(2);
    let mut h = panel(scene_app(2));
    ticks(&mut h, 30);
    run(&mut twin, 30);
    let before = emitter_of(h.state_mut(), "fire").rate;
    open_system(&mut h, "fire");
    drag_slider(&mut h, "rate /s", true);
    let after = emitter_of(h.state_mut(), "fire").rate;
    assert!(after > 10.0 * before, "rate {before} -> {after}");
    ticks(&mut h, 90);
    run(&mut twin, 90);
    let (edited, plain) = (alive(h.state_mut(), "fire"), alive(&mut twin, "fire"));
    assert!(
        edited > plain + plain / 4,
        "fire alive {edited} vs {plain} unedited"
    );
}

#[test]
fn dragging_capacity_to_the_left_shrinks_the_pool() {
    let mut h = panel(scene_app(3));
    ticks(&mut h, 60);
    assert!(alive(h.state_mut(), "fire") > 100);
    open_system(&mut h, "fire");
    drag_slider(&mut h, "capacity", false);
    let e = entity_of(h.state_mut().world_mut(), "fire");
    assert_eq!(
        h.state().world().get::<ParticlePool>(e).unwrap().capacity(),
        1
    );
    // Live particles are kept, new ones refused: the fire burns down to one particle once the
    // longest-lived (10 s) are gone.
    ticks(&mut h, 640);
    assert!(alive(h.state_mut(), "fire") <= 1);
}

#[test]
fn typing_a_shorter_lifetime_leaves_less_fire_alive() {
    let mut twin = scene_app(4);
    let mut h = panel(scene_app(4));
    ticks(&mut h, 10);
    run(&mut twin, 10);
    open_system(&mut h, "fire");
    // The minimum cannot pass the maximum: lower the minimum first.
    type_into(&mut h, "lifetime s min", "0.2");
    type_into(&mut h, "lifetime s max", "0.5");
    let e = entity_of(h.state_mut().world_mut(), "fire");
    let lifetime = h
        .state()
        .world()
        .get::<ParticleTemplate>(e)
        .unwrap()
        .lifetime;
    assert_eq!((lifetime.min, lifetime.max), (0.2, 0.5));
    ticks(&mut h, 240);
    run(&mut twin, 240);
    let (edited, plain) = (alive(h.state_mut(), "fire"), alive(&mut twin, "fire"));
    assert!(
        2 * edited < plain,
        "fire alive {edited} vs {plain} unedited"
    );
}

#[test]
fn typing_a_downward_acceleration_makes_the_fire_fall() {
    let mut h = panel(scene_app(5));
    ticks(&mut h, 10);
    open_system(&mut h, "fire");
    type_into(&mut h, "acceleration y", "-4");
    let e = entity_of(h.state_mut().world_mut(), "fire");
    let accel = h.state().world().get::<Acceleration>(e).copied().unwrap();
    assert_eq!(accel.0.y, -4.0);
    let bounds_deaths = |h: &Harness<'static, App>| {
        let stats = h.state().world().resource::<IpsStats>();
        stats
            .system("fire")
            .unwrap()
            .died(bevy_ips::sim::DeathCause::Bounds)
    };
    let before = bounds_deaths(&h);
    ticks(&mut h, 60);
    assert!(
        bounds_deaths(&h) > before + 50,
        "fire falls out of the bottom of the world"
    );
}

#[test]
fn a_typed_nan_never_reaches_the_simulation() {
    let mut h = panel(scene_app(6));
    ticks(&mut h, 5);
    open_system(&mut h, "fire");
    type_into(&mut h, "acceleration y", "NaN");
    let e = entity_of(h.state_mut().world_mut(), "fire");
    // egui clamps what it parses into the field's range; whatever lands must be finite.
    let accel = h.state().world().get::<Acceleration>(e).copied();
    assert!(accel.is_none_or(|a| a.0.is_finite()), "{accel:?}");
    ticks(&mut h, 5);
    assert!(h.state().world().resource::<IpsStats>().is_balanced());
}

#[test]
fn a_refused_edit_is_shown_until_dismissed() {
    let mut h = panel(scene_app(6));
    ticks(&mut h, 1);
    let error = bevy_ips::IpsError::NotPositive {
        field: "ParticlePool::capacity",
        value: 0.0,
    };
    h.state_mut()
        .world_mut()
        .resource_mut::<bevy_ips::ui::PanelState>()
        .refusal = Some(error.to_string());
    settle(&mut h);
    let shown = |h: &Harness<'static, App>| {
        // A label's text is its accessible value.
        h.query_by(|n| {
            n.role() == Role::Label
                && n.value()
                    .is_some_and(|l| l.starts_with("refused:") && l.contains("capacity"))
        })
        .is_some()
    };
    assert!(shown(&h), "the refusal names the field");
    h.get_by_label("dismiss").click();
    settle(&mut h);
    assert!(!shown(&h));
}

#[test]
fn the_method_selector_switches_detection() {
    let mut h = panel(scene_app(7));
    // Long enough for snow to reach the fire.
    ticks(&mut h, 400);
    h.get_by_role_and_label(Role::ComboBox, "detection").click();
    settle(&mut h);
    h.get_by_label("naive").click();
    settle(&mut h);
    assert_eq!(
        *h.state().world().resource::<DetectionMethod>(),
        DetectionMethod::Naive
    );
    ticks(&mut h, 60);
    let contacts = h.state().world().resource::<IpsStats>().total_contacts;
    assert!(
        contacts > 0,
        "naive finds contacts (the probabilistic method finds none)"
    );
}

#[test]
fn the_grid_cell_slider_changes_the_grid() {
    let mut h = panel(scene_app(8));
    ticks(&mut h, 2);
    let before = h.state().world().resource::<IpsConfig>().cell_size;
    drag_slider(&mut h, "grid cell", true);
    let after = h.state().world().resource::<IpsConfig>().cell_size;
    assert!(after > 2.0 * before, "cell {before} -> {after}");
    ticks(&mut h, 1);
    let grid = h.state().world().resource::<ParticleGrid>().cell_size();
    assert_eq!(grid, after, "the grid is rebuilt with the new cell");
}

#[test]
fn a_typed_seed_and_reset_replay_that_seed() {
    let mut h = panel(scene_app(9));
    ticks(&mut h, 20);
    type_into(&mut h, "seed", "99");
    assert_eq!(h.state().world().resource::<IpsConfig>().seed, 99);
    h.get_by_label("reset").click();
    settle(&mut h);
    ticks(&mut h, 120);
    assert_eq!(h.state().world().resource::<IpsTick>().0, 120);
    let mut fresh = scene_app(99);
    run_ticks(&mut fresh, 120, |_| {});
    assert_eq!(fresh.world().resource::<IpsTick>().0, 120);
    let edited = bevy_ips::sim::state_hash(h.state_mut().world_mut());
    assert_eq!(edited, bevy_ips::sim::state_hash(fresh.world_mut()));
}

#[test]
fn a_rule_switched_off_stops_reacting() {
    let mut h = panel(scene_app(10));
    ticks(&mut h, 400);
    h.get_by(|n| n.label().is_some_and(|l| l.starts_with("Rules (")))
        .click();
    settle(&mut h);
    // The busiest rule so far (under this method some rules are idle).
    let stats = h.state().world().resource::<IpsStats>();
    let busiest = stats.reactions.iter().max_by_key(|r| r.total).unwrap();
    assert!(busiest.total > 0);
    let name = busiest.name.clone();
    let rules = h.state().world().resource::<ReactionRules>();
    let index = rules.rules().iter().position(|r| r.name == name).unwrap();
    let prefix = format!("{name} — ");
    h.get_by(|n| {
        n.label()
            .is_some_and(|l| l.starts_with(&prefix) && !l.ends_with("idle"))
    })
    .click();
    settle(&mut h);
    h.get_by_role_and_label(Role::CheckBox, "enabled").click();
    settle(&mut h);
    assert!(!h.state().world().resource::<ReactionRules>().rules()[index].enabled);
    let count =
        |h: &Harness<'static, App>| h.state().world().resource::<IpsStats>().reactions_of(&name);
    let before = count(&h);
    ticks(&mut h, 120);
    assert_eq!(count(&h), before, "a disabled rule reacts no more");
}

/// Fire and snow loaded from a copy of its effect file in a folder of its own (the asset source
/// `tmp`), one tick per update once loaded; returns the harness and the copy's path.
fn effect_panel(name: &str) -> (Harness<'static, App>, std::path::PathBuf) {
    effect_panel_of(
        name,
        "fire_and_snow.ips.ron",
        DetectionMethod::Probabilistic,
    )
}

/// [`effect_panel`] for the shipped effect file `effect`, under `method`.
fn effect_panel_of(
    name: &str,
    effect: &str,
    method: DetectionMethod,
) -> (Harness<'static, App>, std::path::PathBuf) {
    let dir = crate::common::temp_dir(name);
    let file = dir.join(effect);
    let shipped = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/effects");
    std::fs::copy(shipped.join(effect), &file).unwrap();
    let config = IpsConfig {
        method,
        ..IpsConfig::thesis()
    };
    let mut app = crate::common::asset_app(config, Some(&dir));
    let path = bevy::asset::AssetPath::from(effect.to_string()).with_source("tmp");
    let handle = app.world().resource::<AssetServer>().load(path);
    let effect = app
        .world_mut()
        .spawn(IpsEffect::new(handle).with_world())
        .id();
    crate::common::wait_applied(&mut app, effect);
    crate::common::go(&mut app);
    let mut h = panel(app);
    ticks(&mut h, 5);
    (h, file)
}

/// Whether a widget or a plain text (whose words are its value) says `text`.
fn has_label(h: &Harness<'static, App>, text: &str) -> bool {
    h.query_all_by(|n| n.label().is_some_and(|l| l == text) || n.value().is_some_and(|v| v == text))
        .next()
        .is_some()
}

#[test]
fn save_writes_the_tuned_rate_to_the_file_and_revert_restores_it() {
    let (mut h, file) = effect_panel("panel_save");
    assert!(!has_label(&h, "edited"), "nothing tuned yet");
    let save_at = h.get_by_role_and_label(Role::Button, "Save").rect();
    let before = emitter_of(h.state_mut(), "fire").rate;
    open_system(&mut h, "fire");
    drag_slider(&mut h, "rate /s", true);
    let tuned = emitter_of(h.state_mut(), "fire").rate;
    assert!(tuned > before * 2.0, "{before} -> {tuned}");
    ticks(&mut h, 1);
    assert!(
        has_label(&h, "edited"),
        "the panel says the effect differs from its file"
    );
    assert_eq!(
        h.get_by_role_and_label(Role::Button, "Save").rect(),
        save_at,
        "Save stays where it was when \"edited\" appears"
    );

    h.get_by_role_and_label(Role::Button, "Save").click();
    settle(&mut h);
    ticks(&mut h, 2);
    let text = std::fs::read_to_string(&file).unwrap();
    let saved = parse_effect("saved", &text).unwrap();
    let fire = saved
        .systems
        .iter()
        .find(|p| p.system.name == "fire")
        .unwrap();
    assert_eq!(
        fire.emitter.as_ref().unwrap().0.rate,
        tuned,
        "the file has the tuned rate"
    );
    assert!(!has_label(&h, "edited"), "saved: nothing left to save");

    // A change in the panel after the save, then Revert: back to the saved file.
    drag_slider(&mut h, "rate /s", false);
    assert_ne!(emitter_of(h.state_mut(), "fire").rate, tuned);
    ticks(&mut h, 1);
    assert!(has_label(&h, "edited"));
    h.get_by_role_and_label(Role::Button, "Revert").click();
    settle(&mut h);
    ticks(&mut h, 2);
    assert_eq!(emitter_of(h.state_mut(), "fire").rate, tuned);
    assert!(!has_label(&h, "edited"));
    let _ = std::fs::remove_dir_all(file.parent().unwrap());
}

#[test]
fn a_collider_rule_switched_off_stops_its_hits() {
    let scene = bevy_ips::scenes::scene("shelter", SceneParams::default()).unwrap();
    let config = scene.config(IpsConfig {
        method: DetectionMethod::Grid,
        ..IpsConfig::thesis()
    });
    let mut app = headless_app(config, Duration::from_secs_f64(DEFAULT_TIMESTEP));
    app.insert_resource(ActiveSpec(scene));
    reset_active_spec(app.world_mut());
    let mut h = panel(app);
    ticks(&mut h, 240);
    let roof = |h: &mut Harness<'static, App>| {
        let counts = h.state_mut().world().resource::<ReactionCounts>();
        counts
            .reactions
            .iter()
            .find(|r| r.name == "roof stops rain")
            .map_or(0, |r| r.total)
    };
    let before = roof(&mut h);
    assert!(before > 0, "the roof stops rain");
    h.get_by_label_contains("Colliders (").click();
    settle(&mut h);
    h.get_by_role_and_label(Role::CheckBox, "roof stops rain: rain hits roof")
        .click();
    settle(&mut h);
    let rules = h.state_mut().world().resource::<ColliderRules>();
    assert!(!rules.rules()[0].enabled, "switched off");
    let off = roof(&mut h);
    ticks(&mut h, 120);
    assert_eq!(roof(&mut h), off, "no roof hits while it is off");
}

#[test]
fn the_fields_section_sets_the_wind_and_a_fields_conductivity() {
    use bevy_ips::fields::Fields;
    let mut h = panel(scene_app_of("fire_and_snow_heat", 2));
    ticks(&mut h, 5);
    h.get_by(|n| n.label().is_some_and(|l| l.starts_with("Fields (1)")))
        .click();
    settle(&mut h);
    type_into(&mut h, "wind x", "3.5");
    type_into(&mut h, "heat: conductivity", "0.02");
    let fields = h.state().world().resource::<Fields>();
    assert_eq!(fields.wind(), Vec2::new(3.5, 0.0));
    assert_eq!(fields.get("heat").unwrap().spec().conductivity, 0.02);
    // The heat the fire gave the air stays through the edit (a reset would leave the ambient).
    assert!(fields.get("heat").unwrap().max() > -5.0);
    ticks(&mut h, 5);
    assert!(h.state().world().resource::<IpsStats>().is_balanced());
}

#[test]
fn the_fields_section_lifts_the_air_closes_the_edges_and_draws_a_field() {
    use bevy_ips::fields::{FieldEdges, Fields};
    use bevy_ips::render::FieldOverlay;
    let mut app = scene_app_of("smoke_in_wind", 2);
    // What the renderer adds; the headless app has none.
    app.init_resource::<FieldOverlay>();
    let mut h = panel(app);
    ticks(&mut h, 5);
    h.get_by(|n| n.label().is_some_and(|l| l.starts_with("Fields (1)")))
        .click();
    settle(&mut h);
    type_into(&mut h, "air lift", "0.01");
    for label in ["heat: draw", "heat: closed edges"] {
        h.get_by_label(label).click();
        settle(&mut h);
    }
    h.get_by_label("draw over the particles").click();
    settle(&mut h);
    let world = h.state().world();
    let fields = world.resource::<Fields>();
    assert_eq!(fields.air().lift, 0.01);
    assert_eq!(fields.get("heat").unwrap().spec().edges, FieldEdges::Closed);
    let overlay = world.resource::<FieldOverlay>();
    assert_eq!(overlay.field.as_deref(), Some("heat"));
    assert!(overlay.over_particles);
    h.get_by_label("heat: draw").click();
    settle(&mut h);
    assert_eq!(h.state().world().resource::<FieldOverlay>().field, None);
}

/// What the game does at run time is not an edit: in the shelter, the game moves the torch (a
/// collider of the effect) and an emitter every frame and drives a rate; the panel does not say
/// "edited", and a Save writes the file's places, not where the game had put them.
#[test]
fn what_the_game_moves_is_not_an_edit_and_save_keeps_the_file_s_places() {
    use bevy_ips::rules::colliders::IpsCollider;
    let (mut h, file) = effect_panel_of("panel_game", "shelter.ips.ron", DetectionMethod::Grid);
    let filed = parse_effect("file", &std::fs::read_to_string(&file).unwrap()).unwrap();
    for k in 0..30 {
        let world = h.state_mut().world_mut();
        let mut torches = world.query::<(&IpsCollider, &mut Transform)>();
        for (c, mut t) in torches.iter_mut(world) {
            if c.group == "torch" {
                t.translation.x += 3.0 + k as f32;
            }
        }
        let mut emitters =
            world.query_filtered::<&mut Transform, (With<Emitter>, Without<IpsCollider>)>();
        for mut t in emitters.iter_mut(world) {
            t.translation.y -= 1.0;
        }
        ticks(&mut h, 1);
        assert!(
            !has_label(&h, "edited"),
            "frame {k}: the game's moves are not edits"
        );
    }
    h.get_by_role_and_label(Role::Button, "Save").click();
    settle(&mut h);
    let saved = parse_effect("saved", &std::fs::read_to_string(&file).unwrap()).unwrap();
    assert_eq!(
        saved.colliders, filed.colliders,
        "the file's places of the colliders"
    );
    let places = |s: &EffectSpec| -> Vec<Vec2> {
        s.systems
            .iter()
            .filter_map(|p| p.emitter.as_ref().map(|e| e.1))
            .collect()
    };
    assert_eq!(
        places(&saved),
        places(&filed),
        "the file's places of the emitters"
    );
    // An edit in the panel is one.
    open_system(&mut h, "rain");
    drag_slider(&mut h, "rate /s", true);
    ticks(&mut h, 1);
    assert!(has_label(&h, "edited"), "the panel's edit");
    let _ = std::fs::remove_dir_all(file.parent().unwrap());
}

#[test]
fn the_panel_tunes_a_liquid_s_stiffness_and_its_solver() {
    use bevy_ips::rules::forces::{ForceRules, ForceSolver, ForceStats};
    let mut h = panel(scene_app_of("dam_break", 1));
    ticks(&mut h, 5);
    h.get_by(|n| n.label().is_some_and(|l| l.starts_with("Forces (1)")))
        .click();
    settle(&mut h);
    // What the pass did: the liquid's particles and the neighbours each listed.
    let did = h
        .query_all_by(|n| {
            n.value()
                .is_some_and(|v| v.starts_with("3000 particles · "))
        })
        .next()
        .and_then(|n| n.accesskit_node().value())
        .unwrap_or_default();
    let each: Option<f32> = did
        .split(" · ")
        .nth(1)
        .and_then(|s| s.strip_suffix(" neighbours each"))
        .and_then(|s| s.parse().ok());
    assert!(each.is_some_and(|e| e > 1.0), "the pass's line: {did}");
    h.get_by(|n| {
        n.label()
            .is_some_and(|l| l.starts_with("water — water · water"))
    })
    .click();
    settle(&mut h);
    type_into(&mut h, "stiffness", "12345");
    type_into(&mut h, "iterations", "3");
    type_into(&mut h, "substeps", "2");
    type_into(&mut h, "most substeps", "6");
    ticks(&mut h, 2);
    let world = h.state().world();
    let rule = &world.resource::<ForceRules>().rules()[0];
    assert_eq!(rule.pressure.unwrap().stiffness, 12345.0);
    let solver = world.resource::<ForceSolver>();
    let set = (solver.iterations, solver.substeps, solver.max_substeps);
    assert_eq!(set, (3, 2, 6));
    let taken = world.resource::<ForceStats>().substeps;
    assert!((2..=6).contains(&taken), "{taken} substeps");
    assert_eq!(alive(h.state_mut(), "water"), 3000, "the liquid is kept");
}

#[test]
fn the_panel_draws_a_system_as_a_liquid_and_tunes_its_surface() {
    use bevy_ips::sim::ParticleLiquid;
    let mut h = panel(scene_app_of("dam_break", 1));
    ticks(&mut h, 2);
    open_system(&mut h, "water");
    let liquid = |h: &Harness<'static, App>| {
        let world = h.state().world();
        let mut q = world.try_query::<&ParticleLiquid>().unwrap();
        q.iter(world).next().copied()
    };
    assert_eq!(liquid(&h).map(|l| l.threshold), Some(0.6), "the file's");
    type_into(&mut h, "surface at", "1.5");
    ticks(&mut h, 1);
    assert_eq!(liquid(&h).map(|l| l.threshold), Some(1.5));
    h.get_by_role_and_label(Role::CheckBox, "drawn as a liquid")
        .click();
    settle(&mut h);
    ticks(&mut h, 1);
    assert_eq!(liquid(&h), None, "drawn as particles again");
    h.get_by_role_and_label(Role::CheckBox, "drawn as a liquid")
        .click();
    settle(&mut h);
    ticks(&mut h, 1);
    assert_eq!(liquid(&h), Some(ParticleLiquid::default()));
}

#[test]
fn the_panel_draws_a_system_as_ribbons_and_sets_their_taper() {
    use bevy_ips::sim::ParticleRibbon;
    let mut h = panel(scene_app_of("fireworks", 1));
    ticks(&mut h, 2);
    open_system(&mut h, "trail");
    let ribbon = |h: &Harness<'static, App>| {
        let world = h.state().world();
        let mut q = world.try_query::<&ParticleRibbon>().unwrap();
        q.iter(world).next().copied()
    };
    assert_eq!(
        ribbon(&h),
        Some(ParticleRibbon { taper: 0.1 }),
        "the file's"
    );
    type_into(&mut h, "ends taper over", "0.4");
    ticks(&mut h, 1);
    assert_eq!(ribbon(&h), Some(ParticleRibbon { taper: 0.4 }));
    h.get_by_role_and_label(Role::CheckBox, "drawn as ribbons")
        .click();
    settle(&mut h);
    ticks(&mut h, 1);
    assert_eq!(ribbon(&h), None, "drawn as particles again");
    h.get_by_role_and_label(Role::CheckBox, "drawn as ribbons")
        .click();
    settle(&mut h);
    ticks(&mut h, 1);
    assert_eq!(ribbon(&h), Some(ParticleRibbon::default()));
}

#[test]
fn the_panel_sets_what_an_emitter_passes_on_and_its_rate_by_distance() {
    let mut h = panel(scene_app(1));
    ticks(&mut h, 2);
    open_system(&mut h, "fire");
    type_into(&mut h, "inherits its velocity ×", "0.5");
    type_into(&mut h, "per unit travelled", "3");
    ticks(&mut h, 1);
    let e = emitter_of(h.state_mut(), "fire");
    assert_eq!((e.inherit_velocity, e.per_distance), (0.5, 3.0));
    assert_eq!(e.space, SimulationSpace::World);
    h.get_by_role_and_label(Role::ComboBox, "particles live in")
        .click();
    settle(&mut h);
    h.get_by_label("local").click();
    settle(&mut h);
    ticks(&mut h, 1);
    let e = emitter_of(h.state_mut(), "fire");
    assert_eq!(e.space, SimulationSpace::Local);
    ticks(&mut h, 10);
    let target = entity_of(h.state_mut().world_mut(), "fire");
    let pool = h.state().world().get::<ParticlePool>(target).unwrap();
    assert!(pool.anchored() > 0, "new flames follow the emitter");
}

#[test]
fn the_panel_eases_a_way_between_two_colour_stops() {
    use bevy::math::curve::easing::EaseFunction;
    let mut h = panel(scene_app(1));
    ticks(&mut h, 2);
    open_system(&mut h, "fire");
    h.get_by_label("colour over life eases").click();
    settle(&mut h);
    h.get_by_role_and_label(Role::ComboBox, "colour over life ease 0")
        .click();
    settle(&mut h);
    h.get_by_label("CubicIn").click();
    settle(&mut h);
    ticks(&mut h, 1);
    let target = entity_of(h.state_mut().world_mut(), "fire");
    let curve = h.state().world().get::<ColorOverLife>(target).unwrap();
    let ways = curve.0.times.len() - 1;
    assert_eq!(curve.1.len(), ways, "one ease a way once one is picked");
    assert_eq!(curve.1[0], EaseFunction::CubicIn);
    assert!(curve.1[1..].iter().all(|e| *e == EaseFunction::Linear));
    assert!(curve.is_valid());
}

#[test]
fn the_panel_switches_a_spawn_rule_off_and_sets_its_count() {
    use bevy_ips::rules::spawns::{SpawnRule, SpawnRules};
    let mut app = scene_app(1);
    let rule = SpawnRule::on_death("embers", "fire", "steam", 2);
    app.world_mut()
        .resource_mut::<SpawnRules>()
        .add(rule)
        .unwrap();
    let mut h = panel(app);
    ticks(&mut h, 2);
    h.get_by(|n| n.label().is_some_and(|l| l.starts_with("Spawns (1)")))
        .click();
    settle(&mut h);
    h.get_by(|n| {
        n.label()
            .is_some_and(|l| l.starts_with("embers — fire dies"))
    })
    .click();
    settle(&mut h);
    type_into(&mut h, "particles each", "7");
    h.get_by_role_and_label(Role::CheckBox, "enabled").click();
    settle(&mut h);
    ticks(&mut h, 1);
    let rule = &h.state().world().resource::<SpawnRules>().rules()[0];
    assert_eq!((rule.count, rule.enabled), (7, false));
}
