//! The headless runner: runs one scene without a window and prints, as its last line, a JSON
//! summary (counts by system and cause, state hash, median milliseconds per step).
//!
//! ```text
//! cargo run --release --example headless -- --scene fire --steps 600 --seed 1
//! cargo run --release --example headless -- --scene soup2 --n 10000 --world-scale 2
//! ```
//!
//! Options: `--scene NAME` (required), `--method NAME` (default `grid`, or `independent` for a
//! scene without interactions), `--n N` (particles per system: soup and random emissions,
//! default 1000), `--scale S` (multiplies pool capacities and emission rates, default 1),
//! `--steps K` (default 600), `--seed S` (default 0), `--world-scale W` (default 1),
//! `--hz H` (ticks per simulated second, default 60), `--cell SIZE` (the grid cell), `--threads N` (compute threads, default
//! all cores), `--simd off` (only the baseline loops), `--list-methods` (print each method and
//! whether it is exact or probabilistic, then exit). The JSON line carries `peak_rss_mb`, the
//! process's peak resident memory (Linux; `null` elsewhere).
//! A bad option, or a method that makes no sense for the scene, prints one line to stderr and
//! exits with code 2.

use core::time::Duration;
use std::process::ExitCode;

use bevy::prelude::*;
use bevy_ips::effects::EffectSpec;
use bevy_ips::effects::{effect_to_ron, parse_effect_bytes};
use bevy_ips::fields::Fields;
use bevy_ips::prelude::*;
use bevy_ips::rules::IpsReaction;
use bevy_ips::rules::forces::{ForceRules, ForceStats, measure_compression};
use bevy_ips::scenes::{SceneParams, scene_names};
use bevy_ips::sim::{DeathCause, state_hash_hex};
use bevy_ips::stats::ParticleSystemStats;
use bevy_ips::testing::{headless_app, headless_app_on_threads, run_ticks};
use bevy_ips::{DEFAULT_TIMESTEP, IpsSystems};
use serde_json::{Map, Value, json};

use bevy_ips_examples::cli::{Cli, Long};

const USAGE: &str = "\
Usage: headless (--scene NAME | --effect FILE) [OPTIONS]

Runs one scene without a window and prints a JSON summary as its last line.

Options:
  --scene NAME        fire, rain, snow, soup2, soup3, random_emissions, random_emissions3,
                      fire_and_rain, fire_and_snow, shelter (this or --effect)
  --effect FILE       an effect file (.ips.ron) instead of a named scene
  --save FILE         write the scene or effect as an effect file, then run it
  --method NAME       naive, grid, adaptive, probabilistic, independent (default: grid, or
                      independent for a scene without interactions)
  --n N               particles per system, soup and random emissions (default 1000;
                      named scenes only)
  --scale S           multiplies pool capacities and emission rates (default 1; named
                      scenes only)
  --steps K           ticks to run (default 600, at most 10000000)
  --seed S            the seed (default 0)
  --world-scale W     multiplies both half-extents of the world (default 1)
  --hz H              ticks per simulated second, 0.001 to 100000 (default 60); --steps
                      stays a tick count
  --cell SIZE         the grid cell in world units (default 1/24, the thesis's)
  --threads N         compute threads (default: every core)
  --simd on|off       off: run only the baseline loops, not the AVX2 ones (default on)
  --list-methods      print each method and whether it is exact, then exit
  --help              print this and exit";

/// The most particles per system, scale and world scale the runner accepts (a pool of the
/// resulting size must still fit in memory).
const MAX_N: f64 = 16_000_000.0;
const MAX_SCALE: f64 = 1000.0;
/// The fastest tick rate and the most threads the runner accepts.
const MAX_HZ: f64 = 100_000.0;
/// The slowest tick rate (a tick of 1000 s; much longer ones overflow `Duration`).
const MIN_HZ: f64 = 0.001;
/// The most steps a run takes (each step's time is kept for the median).
const MAX_STEPS: u64 = 10_000_000;
const MAX_THREADS: f64 = 1024.0;

struct Args {
    scene: String,
    /// An effect file to run instead of a named scene.
    effect: Option<String>,
    /// Where to write the scene or effect as an effect file before running.
    save: Option<String>,
    method: Option<DetectionMethod>,
    scale: f32,
    /// Whether `--n` or `--scale` was given (named scenes only).
    sized: bool,
    list_methods: bool,
    n: usize,
    steps: u64,
    seed: u64,
    world_scale: f32,
    hz: f64,
    cell: Option<f32>,
    threads: Option<usize>,
    simd: bool,
}

/// Reads the command line; a bad option prints one line and exits with code 2.
fn parse() -> Args {
    let mut cli = Cli::from_env("headless", USAGE);
    let mut a = Args {
        scene: String::new(),
        effect: None,
        save: None,
        method: None,
        scale: 1.0,
        sized: false,
        list_methods: false,
        n: 1000,
        steps: 600,
        seed: 0,
        world_scale: 1.0,
        hz: 1.0 / DEFAULT_TIMESTEP,
        cell: None,
        threads: None,
        simd: true,
    };
    while let Some(arg) = cli.next_arg() {
        match arg {
            Long("scene") => a.scene = cli.raw("scene"),
            Long("effect") => a.effect = Some(cli.raw("effect")),
            Long("save") => a.save = Some(cli.raw("save")),
            Long("method") => a.method = Some(cli.method("method")),
            Long("scale") => {
                a.scale = cli.positive("scale", MAX_SCALE) as f32;
                a.sized = true;
            }
            Long("list-methods") => a.list_methods = true,
            Long("n") => {
                a.n = cli.positive("n", MAX_N) as usize;
                a.sized = true;
            }
            Long("steps") => a.steps = cli.count("steps", MAX_STEPS),
            Long("seed") => a.seed = cli.value("seed"),
            Long("world-scale") => a.world_scale = cli.positive("world-scale", MAX_SCALE) as f32,
            Long("hz") => a.hz = cli.in_range("hz", MIN_HZ, MAX_HZ),
            Long("cell") => a.cell = Some(cli.positive("cell", MAX_SCALE) as f32),
            Long("threads") => a.threads = Some(cli.positive("threads", MAX_THREADS) as usize),
            Long("simd") => {
                a.simd = match cli.raw("simd").as_str() {
                    "on" => true,
                    "off" => false,
                    other => cli.fail(format!("--simd must be on or off, got '{other}'")),
                }
            }
            other => {
                let other = other.unexpected();
                cli.fail(other)
            }
        }
    }
    if !a.list_methods && a.scene.is_empty() && a.effect.is_none() {
        let known: Vec<&str> = scene_names().collect();
        cli.fail(format!(
            "--scene NAME (one of {}) or --effect FILE is required",
            known.join(", ")
        ));
    }
    if a.effect.is_some() && !a.scene.is_empty() {
        cli.fail("--scene and --effect are alternatives: give one");
    }
    if a.effect.is_some() && a.sized {
        cli.fail(
            "--n and --scale size a named scene; an effect file sets its own capacities and rates",
        );
    }
    if a.n == 0 {
        cli.fail("--n must be at least 1");
    }
    if a.n as f64 * a.scale as f64 > MAX_N {
        cli.fail(format!(
            "--n {} times --scale {} must be at most {MAX_N} particles per system",
            a.n, a.scale
        ));
    }
    if a.threads == Some(0) {
        cli.fail("--threads must be at least 1");
    }
    a
}

/// Milliseconds to four decimals, as a JSON number.
fn rounded(ms: f64) -> Value {
    ((ms * 1e4).round() / 1e4).into()
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The process's peak resident memory in MiB (`VmHWM` in `/proc/self/status`), where the system
/// reports it.
fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some((kib / 1024.0 * 10.0).round() / 10.0)
}

fn main() -> ExitCode {
    let args = parse();
    if args.list_methods {
        for m in DetectionMethod::DETECTING {
            let kind = if m.is_exact() {
                "exact"
            } else {
                "probabilistic"
            };
            println!("{} {kind}", m.name());
        }
        return ExitCode::SUCCESS;
    }
    let params = SceneParams {
        n: args.n,
        scale: args.scale,
        world_scale: args.world_scale,
    };
    let scene = match load_scene(&args, params) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("headless: {e}");
            return ExitCode::from(2);
        }
    };
    if let Some(out) = &args.save
        && let Err(e) = std::fs::write(out, effect_to_ron(&scene))
    {
        eprintln!("headless: --save {out}: {e}");
        return ExitCode::from(2);
    }
    let scene_name = scene.name.clone();
    let method = args.method.unwrap_or_else(|| scene.default_method());
    if let Err(e) = scene.supports(method) {
        eprintln!("headless: {e}");
        return ExitCode::from(2);
    }
    let timestep = 1.0 / args.hz;
    let mut config = scene.config(IpsConfig {
        seed: args.seed,
        method,
        timestep: Some(timestep),
        ..Default::default()
    });
    if let Some(cell) = args.cell {
        config.cell_size = cell;
    }
    if let Err(e) = config.validate() {
        eprintln!("headless: {e}");
        return ExitCode::from(2);
    }
    let config_cell = config.cell_size;
    let frame = Duration::from_secs_f64(timestep);
    let mut app = match args.threads {
        Some(t) => headless_app_on_threads(config, frame, t),
        None => headless_app(config, frame),
    };
    app.insert_resource(bevy_ips::Execution {
        baseline_simd: !args.simd,
        ..Default::default()
    });
    if let Err(e) = scene.try_spawn_in(app.world_mut()) {
        eprintln!("headless: {e}");
        return ExitCode::from(2);
    }
    // Gameplay's ears: every reaction message of the rules that notify, read as a game would.
    app.init_resource::<Heard>().add_systems(
        Last,
        |mut reader: MessageReader<IpsReaction>, mut heard: ResMut<Heard>| {
            heard.0 += reader.read().count() as u64;
        },
    );

    let mut step_ms = Vec::with_capacity(args.steps as usize);
    let mut set_ms: Vec<Vec<f64>> = vec![Vec::new(); IpsSystems::ALL.len()];
    run_ticks(&mut app, args.steps, |app| {
        let stats = app.world().resource::<IpsStats>();
        step_ms.push(stats.tick_ms());
        for (k, v) in set_ms.iter_mut().enumerate() {
            v.push(stats.set_ms[k]);
        }
    });

    let hash = state_hash_hex(app.world_mut());
    // The liquids' compression and the fastest particle the force rules left (null without
    // force rules).
    let density_error = measure_compression(app.world_mut()).map(|e| rounded(e as f64));
    let forced = !app.world().resource::<ForceRules>().rules().is_empty();
    let force_stats = app.world().resource::<ForceStats>();
    let max_speed = forced.then(|| rounded(force_stats.max_speed as f64));
    // The neighbours a particle listed in the last tick: what the force passes cost grows with.
    let neighbours_each = forced.then(|| rounded(force_stats.neighbours_each()));
    // The substeps the last tick took (more while a liquid is deep or struck).
    let substeps = forced.then_some(force_stats.substeps);
    let stats = app.world().resource::<IpsStats>();
    let per_system = |f: &dyn Fn(&ParticleSystemStats) -> Value| -> Map<String, Value> {
        stats
            .systems
            .iter()
            .map(|s| (s.name.clone(), f(s)))
            .collect()
    };
    let died = per_system(&|s| {
        let causes: Map<String, Value> = DeathCause::ALL
            .iter()
            .map(|c| (c.name().to_string(), s.died(*c).into()))
            .collect();
        causes.into()
    });
    let reactions: Map<String, Value> = stats
        .reactions
        .iter()
        .map(|r| (r.name.clone(), r.total.into()))
        .collect();
    let transforms: Map<String, Value> = stats
        .transforms
        .iter()
        .map(|t| (format!("{}>{}", t.from, t.to), t.total.into()))
        .collect();
    let sets: Map<String, Value> = IpsSystems::ALL
        .iter()
        .zip(set_ms.iter_mut())
        .map(|(s, v)| (s.name().to_string(), rounded(median(v))))
        .collect();
    let fields: Map<String, Value> = app
        .world()
        .get_resource::<Fields>()
        .map(|f| {
            f.iter()
                .map(|f| {
                    let v = json!({"total": rounded(f.total()), "max": rounded(f.max() as f64)});
                    (f.name().to_string(), v)
                })
                .collect()
        })
        .unwrap_or_default();
    // The air, where there are fields: the wind and the strongest updraft heat made.
    let air = app
        .world()
        .get_resource::<Fields>()
        .filter(|f| !f.is_empty())
        .map(|f| {
            let up = f.updraft().map_or(0.0, |u| u.max() as f64);
            json!({"wind": [f.wind().x, f.wind().y], "max_updraft": rounded(up)})
        });
    let line = json!({
        "scene": &*scene_name,
        "method": method.name(),
        // An effect file sets its own sizes: null there.
        "n": args.effect.is_none().then_some(args.n),
        "scale": args.effect.is_none().then_some(args.scale),
        "steps": args.steps,
        "seed": args.seed,
        "world_scale": args.world_scale,
        "hz": args.hz,
        "cell": format!("{config_cell}").parse::<f64>().unwrap_or(f64::NAN),
        "threads": args.threads,
        "simd": args.simd,
        "alive": per_system(&|s| s.alive.into()),
        "spawned": per_system(&|s| s.counters.spawned.into()),
        "died": died,
        "dropped": per_system(&|s| s.counters.dropped.into()),
        "contacts": stats.total_contacts,
        "messages": app.world().resource::<Heard>().0,
        "collider_hits": stats.collider_hits.1,
        "reactions": reactions,
        "transforms": transforms,
        "fields": fields,
        "air": air,
        "state_hash": hash,
        "density_error": density_error,
        "max_speed": max_speed,
        "neighbours_each": neighbours_each,
        "substeps": substeps,
        "ms_per_step": rounded(median(&mut step_ms)),
        "mean_ms_per_step": rounded(step_ms.iter().sum::<f64>() / step_ms.len().max(1) as f64),
        "ms_per_set": sets,
        "peak_rss_mb": peak_rss_mb(),
    });
    println!("{line}");
    ExitCode::SUCCESS
}

/// Reaction messages heard.
#[derive(Resource, Default)]
struct Heard(u64);

/// The named scene, or the effect file read and checked (an unreadable or invalid file is one
/// line naming the file and the place).
fn load_scene(args: &Args, params: SceneParams) -> Result<EffectSpec, String> {
    let Some(path) = &args.effect else {
        return bevy_ips::scenes::scene(&args.scene, params);
    };
    let bytes = std::fs::read(path).map_err(|e| format!("{path}: {e}"))?;
    parse_effect_bytes(path, bytes).map_err(|e| e.to_string())
}
