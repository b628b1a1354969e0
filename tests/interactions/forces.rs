//! Force rules: one state under every exact method, thread count and SIMD level; stable at the
//! usual tick rates; a liquid at rest stays at rest; where water meets lava the reaction and the
//! push work together.

use bevy_ips::Execution;
use bevy_ips::rules::forces::{ForceSolver, ForceStats};
use bevy_ips::testing::run_ticks;

use super::*;

/// The shipped dam break with `n` particles in `columns`, in a world tall enough for them.
fn dam_break(n: usize, columns: u32) -> EffectSpec {
    let mut spec = bevy_ips::scenes::scene("dam_break", SceneParams::default()).unwrap();
    let water = &mut spec.systems[0];
    let d = water.template.size.max;
    water.capacity = n;
    if let Some((e, at)) = &mut water.emitter {
        e.shape = EmitterShape::Lattice {
            columns,
            spacing: d,
        };
        *at = Vec2::new(
            spec.bounds.min.x + columns as f32 * 0.5 * d,
            spec.bounds.min.y + 0.5 * d,
        );
    }
    let rows = n.div_ceil(columns as usize) as f32;
    spec.bounds.max.y = spec.bounds.min.y + 2.0 * rows * d;
    spec
}

fn hash(spec: &EffectSpec, method: DetectionMethod, ticks: u64, exec: Execution) -> u64 {
    run_scene_hash_with(spec.clone(), method, 5, ticks, exec)
}

/// Big enough that the passes split over the compute pool (more than two chunks); in one step a
/// tick and in substeps (each with its own neighbour search).
#[test]
fn a_liquid_has_one_state_under_every_exact_method_thread_count_and_simd() {
    for (n, substeps, ticks) in [(40_000, 1, 12), (20_000, 3, 6)] {
        let mut spec = dam_break(n, 200);
        spec.force_solver = Some(ForceSolver {
            substeps,
            ..default()
        });
        let base = hash(&spec, DetectionMethod::Grid, ticks, Execution::default());
        for (method, exec, what) in other_paths() {
            let h = hash(&spec, method, ticks, exec);
            assert_eq!(h, base, "{what}, {substeps} substeps");
        }
    }
}

/// `spec` spawned in an app under `grid` at `hz` ticks a second with `seed`.
fn running(spec: &EffectSpec, hz: f64, seed: u64) -> App {
    let mut app = app_with(spec.config(IpsConfig {
        seed,
        timestep: Some(1.0 / hz),
        method: DetectionMethod::Grid,
        ..IpsConfig::thesis()
    }));
    app.insert_resource(Time::<Fixed>::from_hz(hz));
    spec.clone().spawn_in(app.world_mut());
    app
}

/// The dam's fall speed, `sqrt(2 g h)` for the block's height.
fn fall_speed(spec: &EffectSpec, n: usize, columns: u32) -> f32 {
    let water = &spec.systems[0];
    let g = water.acceleration.unwrap().0.length();
    let h = n.div_ceil(columns as usize) as f32 * water.template.size.max;
    (2.0 * g * h).sqrt()
}

#[test]
fn the_dam_break_is_stable_at_30_60_and_120_hz() {
    let (n, columns) = (2000, 40);
    let spec = dam_break(n, columns);
    let fall = fall_speed(&spec, n, columns);
    for hz in [30.0, 60.0, 120.0] {
        let mut app = running(&spec, hz, 0);
        let mut fastest = 0.0f32;
        let ticks = (4.0 * hz) as u64;
        run_ticks(&mut app, ticks, |app| {
            fastest = fastest.max(app.world().resource::<ForceStats>().max_speed);
        });
        let water = pool(&app, "water");
        assert_eq!(water.len(), n, "{hz} Hz: nothing lost");
        assert_eq!(water.counters().died_of(DeathCause::Invalid), 0);
        assert!(
            fastest < 3.0 * fall,
            "{hz} Hz: a particle at {fastest} (the fall is {fall})"
        );
        let b = spec.bounds;
        assert!(
            water.positions().iter().all(|p| b.contains(*p)),
            "{hz} Hz: in the box"
        );
    }
}

/// A column of liquid at rest keeps its height within one particle radius over 10,000 ticks.
#[test]
fn a_column_of_liquid_at_rest_keeps_its_height() {
    let (n, columns) = (200, 10);
    let mut spec = dam_break(n, columns);
    // The box as wide as the column: nothing to flow into.
    let d = spec.systems[0].template.size.max;
    spec.bounds.max.x = spec.bounds.min.x + columns as f32 * d;
    for hz in [60.0, 120.0] {
        let mut app = running(&spec, hz, 0);
        let top = |app: &App| {
            pool(app, "water")
                .positions()
                .iter()
                .map(|p| p.y)
                .fold(f32::MIN, f32::max)
        };
        tick(&mut app, (5.0 * hz) as u64);
        let settled = top(&app);
        let (mut low, mut high) = (settled, settled);
        for _ in 0..100 {
            tick(&mut app, 100);
            (low, high) = (low.min(top(&app)), high.max(top(&app)));
        }
        assert!(
            high - low <= 0.5 * d,
            "{hz} Hz: the top moved between {low} and {high} (settled at {settled})"
        );
    }
}

#[test]
fn water_meeting_lava_turns_to_stone_and_steam_and_the_rest_push() {
    let spec = bevy_ips::scenes::scene("lava_and_water", SceneParams::default()).unwrap();
    let mut app = running(&spec, 60.0, 3);
    tick(&mut app, 600);
    let stats = app.world().resource::<IpsStats>();
    let met = stats.reactions_of("water+lava");
    assert!(met > 50, "water met lava {met} times");
    assert_eq!(pool(&app, "stone").counters().spawned, met);
    assert!(
        stats.reactions_of("water boils") > 0,
        "the heat boils water"
    );
    // Every contact that did not react pushes: no water sits inside the lava.
    let (water, lava) = (pool(&app, "water"), pool(&app, "lava"));
    let deepest = water
        .positions()
        .iter()
        .flat_map(|w| lava.positions().iter().map(move |l| w.distance(*l)))
        .fold(f32::MAX, f32::min);
    assert!(
        deepest > 2.0,
        "a drop {deepest} from a lava particle's centre"
    );
}

/// Gameplay asks how many drops are in a shape: the right half of the floor fills as the dam
/// breaks.
#[test]
fn a_bucket_on_the_floor_fills_as_the_dam_breaks() {
    use bevy_ips::rules::colliders::IpsCollider;
    let spec = bevy_ips::scenes::scene("dam_break", SceneParams::default()).unwrap();
    let bucket = IpsCollider::rect("bucket", Vec2::new(160.0, 60.0));
    let at = GlobalTransform::from_translation(Vec3::new(400.0, -300.0, 0.0));
    let mut app = running(&spec, 60.0, 0);
    tick(&mut app, 1);
    assert_eq!(bucket.count_inside(pool(&app, "water"), &at), 0);
    tick(&mut app, 150);
    let filled = bucket.count_inside(pool(&app, "water"), &at);
    let by_hand = pool(&app, "water")
        .positions()
        .iter()
        .filter(|p| (p.x - 400.0).abs() <= 160.0 && (p.y + 300.0).abs() <= 60.0)
        .count();
    assert!(filled > 100, "{filled} drops in the bucket");
    assert_eq!(filled, by_hand);
}

/// A cup of three colliders, one particle thick (6 px), with its floor at `y = -100`.
fn cup() -> Vec<(bevy_ips::rules::colliders::IpsCollider, Transform)> {
    use bevy_ips::rules::colliders::IpsCollider;
    let at = |x: f32, y: f32| Transform::from_xyz(x, y, 0.0);
    vec![
        (
            IpsCollider::rect("cup", Vec2::new(90.0, 3.0)),
            at(0.0, -100.0),
        ),
        (
            IpsCollider::rect("cup", Vec2::new(3.0, 70.0)),
            at(-87.0, -30.0),
        ),
        (
            IpsCollider::rect("cup", Vec2::new(3.0, 70.0)),
            at(87.0, -30.0),
        ),
    ]
}

/// Water dropped from 350 px above into a cup (it lands at about 13 px a tick, twice the walls'
/// thickness) stays in the cup, and goes with it when the game moves the cup.
#[test]
fn water_poured_into_a_cup_stays_in_and_moves_with_it() {
    use bevy_ips::rules::colliders::{ColliderOutcome, ColliderRule, IpsCollider};
    let mut spec = dam_break(300, 20);
    spec.bounds = IpsConfig::default().bounds;
    if let Some((_, at)) = &mut spec.systems[0].emitter {
        *at = Vec2::new(0.0, 250.0);
    }
    spec.colliders = cup();
    let hold = ColliderOutcome::Bounce { restitution: 0.0 };
    spec.collider_rules = vec![ColliderRule::new("cup holds water", "water", "cup", hold)];
    let mut app = running(&spec, 60.0, 0);
    let inside = |app: &App, dx: f32| {
        let w = pool(app, "water");
        let n = w.positions().iter();
        n.filter(|p| (p.x - dx).abs() < 84.0 && p.y > -97.0 && p.y < 200.0)
            .count()
    };
    let mut lowest = f32::MAX;
    for _ in 0..240 {
        tick(&mut app, 1);
        let w = pool(&app, "water");
        let y = w.positions().iter().map(|p| p.y).fold(f32::MAX, f32::min);
        lowest = lowest.min(y);
    }
    assert!(lowest > -100.0, "a drop went through the floor to {lowest}");
    assert_eq!(inside(&app, 0.0), 300, "every drop in the cup");
    // The game moves the cup 60 px to the right, half a pixel a tick.
    for _ in 0..120 {
        let world = app.world_mut();
        let mut q = world.query_filtered::<&mut Transform, With<IpsCollider>>();
        for mut t in q.iter_mut(world) {
            t.translation.x += 0.5;
        }
        tick(&mut app, 1);
    }
    tick(&mut app, 60);
    assert!(
        inside(&app, 60.0) >= 295,
        "{} of 300 moved with the cup",
        inside(&app, 60.0)
    );
}

/// The mean speed of `spec`'s water after `seconds` at 60 Hz, as a share of `fall`.
fn speed_after(spec: &EffectSpec, seconds: f64, fall: f32) -> f32 {
    let mut app = running(spec, 60.0, 0);
    tick(&mut app, (60.0 * seconds) as u64);
    let water = pool(&app, "water");
    let speeds = water.velocities().iter().map(|v| v.length());
    speeds.sum::<f32>() / water.len() as f32 / fall
}

/// A dam four times as deep as it is wide, released: after 20 s its mean speed is below 1% of
/// its fall speed, with the default solver (which takes more substeps while the water is deep)
/// and in three fixed substeps of one iteration.
#[test]
fn a_deep_dam_comes_to_rest() {
    let (n, columns) = (1600, 20);
    let mut spec = dam_break(n, columns);
    let d = spec.systems[0].template.size.max;
    spec.bounds.max.x = spec.bounds.min.x + 2.0 * columns as f32 * d;
    let fall = fall_speed(&spec, n, columns);
    let three = ForceSolver {
        iterations: 1,
        substeps: 3,
        max_substeps: 3,
        ..default()
    };
    for solver in [ForceSolver::default(), three] {
        spec.force_solver = Some(solver);
        let speed = speed_after(&spec, 20.0, fall);
        assert!(speed < 0.01, "{solver:?}: mean speed {speed} of the fall");
    }
}
