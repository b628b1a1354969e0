//! `bench --motion`: what local space costs. The probabilistic soup at 2 × 100k (the bench's
//! density) with every particle in its emitter's local space, the emitters swaying (a
//! translation) or swaying and turning, against the same soup and the same motion in world
//! space, in one run, the cases taking turns: the local rows' `over_world` is their median tick
//! over the world row's.

use std::time::Instant;

use bevy::prelude::*;
use bevy_ips::prelude::*;
use bevy_ips::scenes::SceneParams;
use bevy_ips::sim::SimulationSpace;
use bevy_ips::testing::headless_app;
use bevy_ips::{DEFAULT_TIMESTEP, IpsSystems};

use super::cases::soup_world_scale;
use super::runner::percentile;

/// Particles per system (`--quick`: 10k).
const N: usize = 100_000;
/// Ticks before timing, and ticks timed.
const WARM: u64 = 20;
const TIMED: usize = 500;

/// How the soup's emitters move each tick.
#[derive(Clone, Copy, PartialEq)]
enum Sway {
    Translate,
    TranslateAndTurn,
}

/// Ticks a case runs in a turn: the cases take turns, so that a drift of the machine's speed
/// falls on all of them alike.
const TURN: usize = 5;

/// Prints the rows (JSON with `--json`, else lines).
pub fn run(quick: bool, as_json: bool) {
    let n = if quick { 10_000 } else { N };
    let cases = [
        ("world", SimulationSpace::World, Sway::TranslateAndTurn),
        ("local_translate", SimulationSpace::Local, Sway::Translate),
        (
            "local_rotate",
            SimulationSpace::Local,
            Sway::TranslateAndTurn,
        ),
        (
            "world_again",
            SimulationSpace::World,
            Sway::TranslateAndTurn,
        ),
    ];
    let mut apps: Vec<App> = cases
        .iter()
        .map(|&(_, space, sway)| soup_app(n, space, sway))
        .collect();
    let mut ms: Vec<Vec<f64>> = vec![Vec::with_capacity(TIMED); cases.len()];
    for _ in 0..TIMED / TURN {
        for (app, times) in apps.iter_mut().zip(&mut ms) {
            times.extend((0..TURN).map(|_| timed_tick(app)));
        }
    }
    let mut world_ms = None;
    for ((name, ..), (app, mut times)) in cases.iter().zip(apps.iter_mut().zip(ms)) {
        times.sort_by(f64::total_cmp);
        let ms = percentile(&times, 0.5);
        let anchored: usize = app
            .world_mut()
            .query::<&ParticlePool>()
            .iter(app.world())
            .map(|p| p.anchored())
            .sum();
        let base = *world_ms.get_or_insert(ms);
        let row = serde_json::json!({
            "case": format!("soup2_{name}"),
            "particles": 2 * n,
            "anchored": anchored,
            "median_ms": (ms * 1e4).round() / 1e4,
            "over_world": (ms / base * 1e4).round() / 1e4,
        });
        if as_json {
            println!("{row}");
        } else {
            println!(
                "{name}: {ms:.3} ms a tick ({anchored} anchored), {:.3}× world",
                ms / base
            );
        }
    }
}

/// One tick of `app`, ms (the per-set clock's, or the whole update if that is shorter).
fn timed_tick(app: &mut App) -> f64 {
    let t = Instant::now();
    app.update();
    let whole = t.elapsed().as_secs_f64() * 1e3;
    app.world().resource::<IpsStats>().tick_ms().min(whole)
}

/// The probabilistic soup at 2 × `n` in `space`, its emitters moved by `sway`, warmed up.
fn soup_app(n: usize, space: SimulationSpace, sway: Sway) -> App {
    let params = SceneParams {
        n,
        scale: 1.0,
        world_scale: soup_world_scale(n),
    };
    let mut scene = bevy_ips::scenes::scene("soup2", params).expect("the soup exists");
    for s in &mut scene.systems {
        if let Some((e, _)) = &mut s.emitter {
            e.space = space;
        }
    }
    let config = scene.config(IpsConfig {
        method: DetectionMethod::Probabilistic,
        ..IpsConfig::thesis()
    });
    let mut app = headless_app(
        config,
        core::time::Duration::from_secs_f64(DEFAULT_TIMESTEP),
    );
    scene.spawn_in(app.world_mut());
    app.add_systems(
        IpsSchedule,
        (move |q: Query<&mut Transform, With<Emitter>>, time: Res<Time>| {
            sway_emitters(q, &time, sway)
        })
        .before(IpsSystems::Emit),
    );
    for _ in 0..WARM {
        app.update();
    }
    app
}

/// A slow sway (a few thousandths of the world a second), and a turn of a few degrees.
fn sway_emitters(mut q: Query<&mut Transform, With<Emitter>>, time: &Time, sway: Sway) {
    let t = time.elapsed_secs();
    for mut tr in &mut q {
        tr.translation.x = 0.01 * (2.0 * t).sin();
        if sway == Sway::TranslateAndTurn {
            tr.rotation = Quat::from_rotation_z(0.02 * (3.0 * t).sin());
        }
    }
}
