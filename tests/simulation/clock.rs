//! The game's clock: the plugin keeps the game's fixed rate and bounds the ticks of one frame.

use super::*;
use bevy::time::TimeUpdateStrategy;
use bevy_ips::schedule::TickBudget;

/// A windowless app whose virtual clock advances by `frame` an update, with `Time<Fixed>` at
/// `hz` set by the game before the plugin is added.
fn game_at(hz: f64, frame: Duration, plugin: IpsPlugin) -> App {
    let mut app = App::new();
    app.add_plugins((bevy::app::TaskPoolPlugin::default(), bevy::time::TimePlugin))
        .insert_resource(TimeUpdateStrategy::ManualDuration(frame))
        .insert_resource(Time::<Fixed>::from_hz(hz))
        .add_plugins(plugin);
    app.finish();
    app.cleanup();
    presets::thesis::fire().spawn_in(app.world_mut());
    app
}

#[test]
fn a_game_at_50_hz_still_runs_at_50_hz_after_the_plugin() {
    let mut app = game_at(50.0, Duration::from_millis(20), IpsPlugin::default());
    assert_eq!(
        app.world().resource::<Time<Fixed>>().timestep(),
        Duration::from_millis(20),
        "the plugin left the game's rate alone"
    );
    // Two seconds of game time.
    for _ in 0..100 {
        app.update();
    }
    assert_eq!(
        app.world().resource::<Time<Fixed>>().timestep(),
        Duration::from_millis(20)
    );
    let ticks = app.world().resource::<IpsTick>().0;
    // The first update advances no time; 99 or 100 steps of 20 ms follow (60 Hz would give 118).
    assert!((98..=100).contains(&ticks), "{ticks} ticks in 2 s at 50 Hz");
    let fire = pool(&app, "fire");
    assert!(!fire.is_empty());
}

#[test]
fn the_plugin_sets_the_rate_only_when_asked() {
    let app = game_at(
        50.0,
        Duration::from_millis(20),
        IpsPlugin::default().with_timestep(Some(0.01)),
    );
    assert_eq!(
        app.world().resource::<Time<Fixed>>().timestep(),
        Duration::from_millis(10)
    );
}

#[test]
fn a_long_frame_runs_at_most_the_bound_and_counts_the_rest() {
    // Frames of 10 steps at 50 Hz (exact in nanoseconds), at most 3 ticks a frame.
    let plugin = IpsPlugin::default().with_max_ticks_per_frame(3);
    let mut app = game_at(50.0, Duration::from_millis(200), plugin);
    app.init_resource::<Steps>()
        .add_systems(FixedUpdate, |mut s: ResMut<Steps>| s.0 += 1);
    for _ in 0..6 {
        app.update();
    }
    let ticks = app.world().resource::<IpsTick>().0;
    let budget = app.world().resource::<TickBudget>().clone();
    // The first update advances no time; five frames of 10 steps follow.
    assert_eq!(ticks, 15, "3 ticks in each of 5 long frames");
    assert_eq!(budget.skipped_ticks(), 35);
    assert!((budget.skipped_seconds() - 35.0 * 0.02).abs() < 1e-6);
    // The stats report what the last tick saw (the skips of earlier frames at least).
    let stats = app.world().resource::<IpsStats>();
    assert!(stats.skipped_ticks >= 28, "{}", stats.skipped_ticks);
    // The rest of the game's FixedUpdate still ran every step.
    assert_eq!(app.world().resource::<Steps>().0, 50);
}

/// The game's own fixed steps.
#[derive(Resource, Default)]
struct Steps(u64);

/// Ticks a game's own system counted from inside the tick.
#[derive(Resource, Default)]
struct InTick(u64);

/// The tick runs in `IpsSchedule`, once a fixed step: a system the game adds there runs inside
/// the tick (between `Interact` and `Apply`, the place of rule systems), also when it was added
/// before the plugin.
#[test]
fn the_tick_runs_in_its_own_schedule_with_the_game_s_rule_systems() {
    use bevy_ips::IpsSchedule;
    use bevy_ips::rules::RuleSystems;
    let mut app = App::new();
    let count = |mut n: ResMut<InTick>, tick: Res<IpsTick>, mut seen: Local<u64>| {
        // Inside the tick: the tick has not advanced yet.
        assert_eq!(
            tick.0, *seen,
            "a rule system sees the tick before it advances"
        );
        *seen += 1;
        n.0 += 1;
    };
    app.init_resource::<InTick>()
        .add_systems(IpsSchedule, count.in_set(RuleSystems))
        .add_plugins((bevy::app::TaskPoolPlugin::default(), bevy::time::TimePlugin))
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(
            20,
        )))
        .insert_resource(Time::<Fixed>::from_hz(50.0))
        .add_plugins(IpsPlugin::default());
    app.finish();
    app.cleanup();
    for _ in 0..30 {
        app.update();
    }
    let ticks = app.world().resource::<IpsTick>().0;
    assert!(ticks >= 28, "{ticks} ticks");
    assert_eq!(
        app.world().resource::<InTick>().0,
        ticks,
        "once a tick, inside it"
    );
}
