//! `bench --forces`: the liquid. The dam break of `assets/effects/dam_break.ips.ron` resized so
//! that runs compare: a block 40 particles wide and N/40 tall at a spacing of one diameter, in a
//! box 80 diameters wide and twice the block's height (the world's edges, where the water stops),
//! gravity down, 60 Hz; 300 ticks to warm up, then 300 timed. Per row: the median tick, its
//! force pass's parts, the mean compression over the last 100 timed ticks (`density_error`), the
//! fastest particle, the neighbours a particle lists (the median tick's mean: what the passes
//! cost grows with), and the solver's iterations and substeps (the least, the most and the mean
//! taken). Then the settled dam break (20
//! simulated seconds: how flat the surface is, how still the water) and the sand pile's slope.

use core::time::Duration;

use bevy::prelude::*;
use bevy_ips::IpsSystems;
use bevy_ips::effects::EffectSpec;
use bevy_ips::prelude::*;
use bevy_ips::rules::forces::{ForceSolver, ForceStats, measure_compression};
use bevy_ips::scenes::{SceneParams, scene};
use bevy_ips::sim::EmitterShape;
use bevy_ips::testing::{headless_app, run_ticks};
use serde_json::{Value, json};

use super::runner::percentile;

const WARM: u64 = 300;
const TIMED: u64 = 300;
/// The block's width in particles and the box's in diameters.
const COLUMNS: u32 = 40;
const BOX_WIDTH: f32 = 80.0;

/// A solver: (iterations, substeps, most substeps).
type Solver = (u32, u32, u32);

/// The crate's default solver (two iterations, one to four substeps as the water's stress
/// asks), read from `ForceSolver::default()` so the rows named for it cannot drift from it.
fn default_solver() -> Solver {
    let s = ForceSolver::default();
    (s.iterations, s.substeps, s.max_substeps)
}

/// The solvers the 20k dam break is timed with: fixed steps, then the default.
fn solvers() -> [Solver; 5] {
    [(1, 1, 1), (2, 1, 1), (3, 1, 1), (1, 3, 3), default_solver()]
}

/// Prints every row (JSON lines with `--json`, else a table).
pub fn run(quick: bool, only: Option<usize>, as_json: bool) {
    let mut rows = Vec::new();
    if let Some(n) = only {
        rows.extend(solvers().map(|solver| timed_row(n, solver, false)));
        rows.push(timed_row(n, (2, 1, 1), true));
        print_rows(&rows, as_json);
        return;
    }
    let one_step = (2, 1, 1);
    let sizes: Vec<(usize, Vec<Solver>)> = if quick {
        vec![(2_000, vec![one_step, default_solver()])]
    } else {
        vec![
            (5_000, vec![one_step, default_solver()]),
            (20_000, solvers().to_vec()),
            (100_000, vec![one_step]),
        ]
    };
    for (n, solvers) in sizes {
        for solver in solvers {
            rows.push(timed_row(n, solver, false));
        }
    }
    // The 20k row again on one thread: what the second thread gives, in the same run.
    rows.push(timed_row(
        if quick { 2_000 } else { 20_000 },
        (2, 1, 1),
        true,
    ));
    for solver in [default_solver(), (2, 1, 1), (3, 1, 1), (1, 3, 3)] {
        rows.push(settled_row(
            if quick { 2_000 } else { 5_000 },
            solver,
            quick,
        ));
    }
    rows.push(super::sandpile::slope_row(quick));
    print_rows(&rows, as_json);
}

fn print_rows(rows: &[Value], as_json: bool) {
    for row in rows {
        if as_json {
            println!("{row}");
        } else {
            println!("{}", line(row));
        }
    }
}

fn line(row: &Value) -> String {
    let fields: Vec<String> = row
        .as_object()
        .map(|o| o.iter().map(|(k, v)| format!("{k}={v}")).collect())
        .unwrap_or_default();
    fields.join("  ")
}

/// The dam break with `n` particles, in its box.
pub fn dam_break(n: usize) -> EffectSpec {
    let mut spec = scene("dam_break", SceneParams::default()).expect("the shipped dam break");
    let water = &mut spec.systems[0];
    let d = water.template.size.max;
    let rows = n.div_ceil(COLUMNS as usize) as f32;
    water.capacity = n;
    if let Some((e, at)) = &mut water.emitter {
        e.shape = EmitterShape::Lattice {
            columns: COLUMNS,
            spacing: d,
        };
        *at = Vec2::new(COLUMNS as f32 * 0.5 * d, 0.5 * d);
    }
    spec.bounds = Rect::new(0.0, 0.0, BOX_WIDTH * d, 2.0 * rows * d);
    spec
}

/// An app running `spec` at 60 Hz with `iterations` in each of `substeps` to `max_substeps`.
fn app_of(spec: &EffectSpec, (iterations, substeps, max_substeps): Solver) -> App {
    let config = spec.config(IpsConfig {
        method: spec.default_method(),
        timestep: Some(1.0 / 60.0),
        ..default()
    });
    let mut app = headless_app(config, Duration::from_secs_f64(1.0 / 60.0));
    spec.clone().spawn_in(app.world_mut());
    let solver = app.world().resource::<ForceSolver>();
    let solver = ForceSolver {
        iterations,
        substeps,
        max_substeps,
        ..*solver
    };
    app.insert_resource(solver);
    app
}

/// One timed row (on one thread when `serial`).
fn timed_row(n: usize, solver: Solver, serial: bool) -> Value {
    let spec = dam_break(n);
    let mut app = app_of(&spec, solver);
    if serial {
        app.insert_resource(bevy_ips::Execution {
            serial,
            ..default()
        });
    }
    run_ticks(&mut app, WARM, |_| {});
    let (mut tick, mut parts, mut integrate) = (vec![], vec![vec![]; 4], vec![]);
    let (mut compression, mut max_speed, mut each) = (vec![], 0.0f32, vec![]);
    let mut taken = 0u64;
    let mut done = 0;
    run_ticks(&mut app, WARM + TIMED, |app| {
        let stats = app.world().resource::<IpsStats>();
        tick.push(stats.tick_ms());
        integrate.push(stats.set_ms(IpsSystems::Integrate));
        let f = app.world().resource::<ForceStats>();
        for (k, v) in parts.iter_mut().enumerate() {
            v.push(f.ms[k]);
        }
        max_speed = max_speed.max(f.max_speed);
        each.push(f.neighbours_each());
        taken += u64::from(f.substeps);
        done += 1;
        if done > TIMED - 100
            && let Some(c) = measure_compression(app.world_mut())
        {
            compression.push(c as f64);
        }
    });
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        percentile(v, 0.5)
    };
    let ms = median(&mut tick);
    let split: serde_json::Map<String, Value> = ForceStats::PARTS
        .iter()
        .zip(parts.iter_mut())
        .map(|(name, v)| (name.to_string(), round(median(v), 4)))
        .collect();
    let mean = compression.iter().sum::<f64>() / compression.len().max(1) as f64;
    json!({
        "case": if serial { "dam_break_one_thread" } else { "dam_break" },
        "particles": n,
        "iterations": solver.0,
        "substeps": solver.1,
        "max_substeps": solver.2,
        "substeps_mean": round(taken as f64 / done.max(1) as f64, 2),
        "median_ms": round(ms, 4),
        "ns_per_particle": round(ms * 1e6 / n as f64, 1),
        "density_error": round(mean, 4),
        "max_speed": round(max_speed as f64, 1),
        "neighbours_each": round(median(&mut each), 1),
        "force_ms": split,
        "integrate_ms": round(median(&mut integrate), 4),
    })
}

/// The dam break after 20 simulated seconds: the spread of the surface (the standard deviation
/// of the highest particle in each column one diameter wide, in radii), the mean speed as a share
/// of the dam's fall speed (`sqrt(2 g h)` for the block's height `h`), particles outside the box.
fn settled_row(n: usize, solver: Solver, quick: bool) -> Value {
    let spec = dam_break(n);
    let mut app = app_of(&spec, solver);
    let seconds = if quick { 5 } else { 20 };
    let mut taken = 0u64;
    run_ticks(&mut app, 60 * seconds, |app| {
        taken += u64::from(app.world().resource::<ForceStats>().substeps);
    });
    let d = spec.systems[0].template.size.max;
    let g = spec.systems[0].acceleration.map_or(0.0, |a| a.0.length());
    let fall = (2.0 * g * spec.bounds.height() * 0.5).sqrt();
    let mut q = app.world_mut().query::<&ParticlePool>();
    let pool = q.iter(app.world()).next().expect("the water");
    let b = spec.bounds;
    let outside = pool.positions().iter().filter(|p| !b.contains(**p)).count();
    let mut top = vec![f32::NEG_INFINITY; (b.width() / d).ceil() as usize];
    for p in pool.positions() {
        let c = (((p.x - b.min.x) / d) as usize).min(top.len() - 1);
        top[c] = top[c].max(p.y);
    }
    let top: Vec<f64> = top
        .iter()
        .filter(|t| t.is_finite())
        .map(|&t| t as f64)
        .collect();
    let mean_top = top.iter().sum::<f64>() / top.len().max(1) as f64;
    let var = top.iter().map(|t| (t - mean_top).powi(2)).sum::<f64>() / top.len().max(1) as f64;
    let speed = pool
        .velocities()
        .iter()
        .map(|v| v.length() as f64)
        .sum::<f64>()
        / pool.len().max(1) as f64;
    let each = app.world().resource::<ForceStats>().neighbours_each();
    json!({
        "case": "dam_break_settled",
        "particles": n,
        "iterations": solver.0,
        "substeps": solver.1,
        "max_substeps": solver.2,
        "substeps_mean": round(taken as f64 / (60 * seconds) as f64, 2),
        "seconds": seconds,
        "surface_sd_radii": round(var.sqrt() / (0.5 * d as f64), 3),
        "mean_speed_of_fall": round(speed / fall as f64, 4),
        "outside": outside,
        "neighbours_each": round(each, 1),
    })
}

pub fn round(v: f64, digits: i32) -> Value {
    let k = 10f64.powi(digits);
    ((v * k).round() / k).into()
}
