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
//! `--list-methods` (print each method and whether it is exact or probabilistic, then exit).
//! A bad option, or a method that makes no sense for the scene, prints one line to stderr and
//! exits with code 2.

use core::time::Duration;
use std::process::ExitCode;

use bevy_ips::prelude::*;
use bevy_ips::scenes::{SCENE_NAMES, Scene, SceneParams};
use bevy_ips::sim::{DeathCause, state_hash_hex};
use bevy_ips::{DEFAULT_TIMESTEP, IpsSystems};
use bevy_ips::{headless_app, run_ticks};

struct Args {
    scene: String,
    method: Option<DetectionMethod>,
    scale: f32,
    list_methods: bool,
    n: usize,
    steps: u64,
    seed: u64,
    world_scale: f32,
}

fn parse() -> Result<Args, String> {
    let mut a = Args {
        scene: String::new(),
        method: None,
        scale: 1.0,
        list_methods: false,
        n: 1000,
        steps: 600,
        seed: 0,
        world_scale: 1.0,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = |name: &str| it.next().ok_or_else(|| format!("{name} needs a value"));
        match flag.as_str() {
            "--scene" => a.scene = value("--scene")?,
            "--method" => {
                let m = value("--method")?;
                a.method = Some(DetectionMethod::from_name(&m).ok_or_else(|| {
                    let names: Vec<&str> = DetectionMethod::ALL.iter().map(|m| m.name()).collect();
                    format!("unknown method '{m}' (known: {})", names.join(", "))
                })?);
            }
            "--scale" => a.scale = number(&value("--scale")?, "--scale")?,
            "--list-methods" => a.list_methods = true,
            "--n" => a.n = number(&value("--n")?, "--n")?,
            "--steps" => a.steps = number(&value("--steps")?, "--steps")?,
            "--seed" => a.seed = number(&value("--seed")?, "--seed")?,
            "--world-scale" => a.world_scale = number(&value("--world-scale")?, "--world-scale")?,
            other => return Err(format!("unknown option '{other}'")),
        }
    }
    if a.list_methods {
        return Ok(a);
    }
    if a.scene.is_empty() {
        return Err(format!(
            "--scene is required (one of {})",
            SCENE_NAMES.join(", ")
        ));
    }
    if a.n == 0 {
        return Err("--n must be at least 1".into());
    }
    if !(a.scale.is_finite() && a.scale > 0.0) {
        return Err(format!("--scale must be > 0, got {}", a.scale));
    }
    if !(a.world_scale.is_finite() && a.world_scale > 0.0) {
        return Err(format!("--world-scale must be > 0, got {}", a.world_scale));
    }
    Ok(a)
}

fn number<T: std::str::FromStr>(s: &str, name: &str) -> Result<T, String> {
    s.parse()
        .map_err(|_| format!("{name}: '{s}' is not a valid number"))
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> ExitCode {
    let args = match parse() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("headless: {e}");
            return ExitCode::from(2);
        }
    };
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
    let scene = match Scene::by_name(&args.scene, params) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("headless: {e}");
            return ExitCode::from(2);
        }
    };
    let method = args.method.unwrap_or_else(|| scene.default_method());
    if let Err(e) = scene.supports(method) {
        eprintln!("headless: {e}");
        return ExitCode::from(2);
    }
    let config = scene.config(IpsConfig {
        seed: args.seed,
        method,
        ..Default::default()
    });
    let mut app = headless_app(config, Duration::from_secs_f64(DEFAULT_TIMESTEP));
    scene.spawn_in(app.world_mut());

    let mut step_ms = Vec::with_capacity(args.steps as usize);
    let mut set_ms: Vec<Vec<f64>> = vec![Vec::new(); 5];
    run_ticks(&mut app, args.steps, |app| {
        let stats = app.world().resource::<IpsStats>();
        step_ms.push(stats.set_ms.iter().sum());
        for (k, v) in set_ms.iter_mut().enumerate() {
            v.push(stats.set_ms[k]);
        }
    });

    let hash = state_hash_hex(app.world_mut());
    let stats = app.world().resource::<IpsStats>();
    let map = |f: &dyn Fn(&bevy_ips::stats::SystemStats) -> String| {
        let items: Vec<String> = stats
            .systems
            .iter()
            .map(|s| format!("\"{}\":{}", s.name, f(s)))
            .collect();
        format!("{{{}}}", items.join(","))
    };
    let alive = map(&|s| s.alive.to_string());
    let spawned = map(&|s| s.counters.spawned.to_string());
    let dropped = map(&|s| s.counters.dropped.to_string());
    let died = map(&|s| {
        let causes: Vec<String> = DeathCause::ALL
            .iter()
            .map(|c| format!("\"{}\":{}", c.name(), s.died(*c)))
            .collect();
        format!("{{{}}}", causes.join(","))
    });
    let transforms: Vec<String> = stats
        .transforms
        .iter()
        .map(|t| format!("\"{}>{}\":{}", t.from, t.to, t.total))
        .collect();
    let reactions: Vec<String> = stats
        .reactions
        .iter()
        .map(|r| format!("\"{}\":{}", r.name, r.total))
        .collect();
    let sets: Vec<String> = IpsSystems::ALL
        .iter()
        .zip(set_ms.iter_mut())
        .map(|(s, v)| format!("\"{}\":{:.4}", s.name(), median(v)))
        .collect();
    println!(
        "{{\"scene\":\"{}\",\"method\":\"{}\",\"n\":{},\"scale\":{},\"steps\":{},\"seed\":{},\"world_scale\":{},\"alive\":{alive},\"spawned\":{spawned},\"died\":{died},\"dropped\":{dropped},\"contacts\":{},\"reactions\":{{{}}},\"transforms\":{{{}}},\"state_hash\":\"{hash}\",\"ms_per_step\":{:.4},\"ms_per_set\":{{{}}}}}",
        args.scene,
        method.name(),
        args.n,
        args.scale,
        args.steps,
        args.seed,
        args.world_scale,
        stats.total_contacts,
        reactions.join(","),
        transforms.join(","),
        median(&mut step_ms),
        sets.join(","),
    );
    ExitCode::SUCCESS
}
