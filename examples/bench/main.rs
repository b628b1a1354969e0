//! The benchmark: the thesis's experiments (its tables 3.1–3.3, fire and rain, fire and snow) and
//! far beyond them, simulation only (no rendering), printed beside the thesis's own figures.
//!
//! ```text
//! cargo run --release --example bench                      # the full sweep (minutes)
//! cargo run --release --example bench -- --quick           # under a minute
//! cargo run --release --example bench -- --empty           # the tick with no particle
//! cargo run --release --example bench -- --forces --json   # the liquid and the sand
//! cargo run --release --example bench -- --motion --json   # what local space costs
//! cargo run --release --example bench -- --fireworks       # trails and bursts, drawn
//! cargo run --release --example bench -- --json --scene soup2 --n 100000 --method grid
//! cargo run --release --example bench -- --csv out.csv --plot docs/soup.png
//! ```
//!
//! Filters: `--scene NAME` (soup2, soup3, random_emissions, fire_and_rain, fire_and_snow),
//! `--method NAME`, `--n N`, `--scale S`, `--steps K`, `--world-scale W`, `--quick`. Output: a
//! markdown table on stdout, `--csv FILE`, `--json` (one object per line per measurement),
//! `--plot FILE.png` (ms per step against particles per system, log-log, per method: the
//! thesis's figures 3.1/3.2 for this run). Progress goes to stderr.
//!
//! The cases that differ only in the method are timed together, taking turns five steps at a
//! time (each turn begins with one untimed step), so that the ratios between methods hold when
//! the machine's speed changes during the run.
//!
//! The thesis's figures are frames per second *including drawing* on a desktop GPU (Ryzen 5 3600,
//! RX 580); ours are *simulation* milliseconds per step on this machine. Compare shapes and
//! ratios, not absolute values.

mod cases;
mod empty;
mod fields;
#[cfg(all(feature = "render", feature = "effects"))]
mod fireworks;
mod forces;
mod motion;
mod plot;
#[cfg(feature = "render")]
mod render;
mod report;
mod runner;
mod sandpile;

use std::process::ExitCode;

use bevy_ips::prelude::*;
use bevy_ips_examples::cli::{Cli, Long};

use cases::{Case, cases};
use plot::plot;
use report::{csv, json, table};
use runner::{Row, Running, prepare};

struct Args {
    scene: Option<String>,
    method: Option<DetectionMethod>,
    n: Option<usize>,
    scale: Option<f32>,
    steps: Option<u64>,
    world_scale: Option<f32>,
    cell: Option<f32>,
    dense: bool,
    empty: bool,
    fields: bool,
    forces: bool,
    render: bool,
    fireworks: bool,
    motion: bool,
    quick: bool,
    json: bool,
    csv: Option<String>,
    plot: Option<String>,
}

const USAGE: &str = "\
Usage: bench [OPTIONS]

Measures every detection method on the thesis's scenes and beyond (simulation only).

Options:
  --scene NAME      only soup2, soup3, random_emissions, fire_and_rain or fire_and_snow
  --method NAME     only this method
  --n N             only this many particles per system
  --scale S         only this scale (fire and rain, fire and snow)
  --steps K         timed steps per case
  --world-scale W   the world's scale for the filtered cases (the dense soups, which have
                    worlds of their own, are left out unless --dense is given too)
  --cell SIZE       the grid cell of every case (default: the thesis's 1/24; the dense cases
                    run with it and with the particles' diameter, 0.01)
  --dense           only the dense soups (many particles a cell, the thesis world)
  --quick           a sub-minute subset
  --empty           only the empty tick: the plugin with no particle, its tick and the
                    whole update around it (the cost a game pays before any particle)
  --fields          only the fields: a field's step at 153 x 96 and about 41k cells, and the
                    heat scene's tick against the kernel version's at scale 10
  --forces          only the liquid: the dam break at 5k, 20k and 100k particles (1, 2 and 3
                    solver iterations in one step at 20k, 1 in 3 substeps, the default's 1 to 4
                    substeps, and 2 on one thread; --quick: 2k), the settled dam break after
                    20 s (the default, 2 and 3 iterations in one step, 1 in 3 substeps), the
                    sand pile's slope (--n N: only the dam break at N, the same solvers)
  --motion          only local space: the probabilistic soup at 2 x 100k (--quick: 2 x 10k)
                    with its particles in their emitters' local space, the emitters swaying
                    and turning, against the same soup in world space
  --render          only the renderer's CPU side per frame, with no window: the tick, the
                    extraction and the upload of the probabilistic soup at 2 x 10k, 2 x 100k
                    and 2 x 1M (--n N: only 2 x N; --quick: 2 x 10k), the bytes uploaded
                    per particle, and a plain memory copy of those bytes timed beside each
                    frame (over_copy: the extraction against it; needs the render feature and
                    a GPU adapter, software or not)
  --fireworks       only the fireworks file at about 100 rockets in flight with 64-segment
                    ribbon trails and 200 sparks a burst: the tick plus the extraction
                    (needs the render feature and a GPU adapter)
  --json            one JSON object per line per measurement instead of the table
  --csv FILE        also write the table as CSV
  --plot FILE       also plot ms per step against particles per system (PNG)
  --help            print this and exit";

/// The scenes the bench knows.
const SCENES: [&str; 5] = [
    "soup2",
    "soup3",
    "random_emissions",
    "fire_and_rain",
    "fire_and_snow",
];

/// Reads the command line; a bad option prints one line and exits with code 2.
fn parse() -> Args {
    let mut cli = Cli::from_env("bench", USAGE);
    let mut a = Args {
        scene: None,
        method: None,
        n: None,
        scale: None,
        steps: None,
        world_scale: None,
        cell: None,
        dense: false,
        empty: false,
        fields: false,
        forces: false,
        render: false,
        fireworks: false,
        motion: false,
        quick: false,
        json: false,
        csv: None,
        plot: None,
    };
    while let Some(arg) = cli.next_arg() {
        match arg {
            Long("scene") => a.scene = Some(cli.raw("scene")),
            Long("method") => a.method = Some(cli.method("method")),
            Long("n") => a.n = Some(cli.positive("n", 16e6) as usize),
            Long("scale") => a.scale = Some(cli.positive("scale", 1000.0) as f32),
            Long("steps") => a.steps = Some(cli.positive("steps", 1e6) as u64),
            Long("world-scale") => a.world_scale = Some(cli.positive("world-scale", 1000.0) as f32),
            Long("cell") => a.cell = Some(cli.positive("cell", 1000.0) as f32),
            Long("dense") => a.dense = true,
            Long("empty") => a.empty = true,
            Long("fields") => a.fields = true,
            Long("forces") => a.forces = true,
            Long("render") => a.render = true,
            Long("fireworks") => a.fireworks = true,
            Long("motion") => a.motion = true,
            Long("quick") => a.quick = true,
            Long("json") => a.json = true,
            Long("csv") => a.csv = Some(cli.raw("csv")),
            Long("plot") => a.plot = Some(cli.raw("plot")),
            other => {
                let other = other.unexpected();
                cli.fail(other)
            }
        }
    }
    if let Some(s) = &a.scene
        && !SCENES.contains(&s.as_str())
    {
        cli.fail(format!(
            "unknown bench scene '{s}' (known: {})",
            SCENES.join(", ")
        ));
    }
    a
}

fn main() -> ExitCode {
    let args = parse();
    if args.empty {
        empty::run(args.json);
        return ExitCode::SUCCESS;
    }
    if args.fields {
        fields::run(args.json);
        return ExitCode::SUCCESS;
    }
    if args.forces {
        forces::run(args.quick, args.n, args.json);
        return ExitCode::SUCCESS;
    }
    if args.motion {
        motion::run(args.quick, args.json);
        return ExitCode::SUCCESS;
    }
    if args.fireworks {
        #[cfg(all(feature = "render", feature = "effects"))]
        {
            fireworks::run(args.quick, args.json);
            return ExitCode::SUCCESS;
        }
        #[cfg(not(all(feature = "render", feature = "effects")))]
        {
            eprintln!("bench: --fireworks needs the `render` and `effects` features");
            return ExitCode::from(2);
        }
    }
    if args.render {
        #[cfg(feature = "render")]
        {
            render::run(args.quick, args.n, args.json);
            return ExitCode::SUCCESS;
        }
        #[cfg(not(feature = "render"))]
        {
            eprintln!("bench: --render needs the `render` feature (--features render)");
            return ExitCode::from(2);
        }
    }
    let cases = cases(&args);
    if cases.is_empty() {
        eprintln!("bench: no measurement matches the filters");
        return ExitCode::from(2);
    }
    let mut rows = Vec::with_capacity(cases.len());
    for group in groups(&cases) {
        for row in run_group(&cases, &group) {
            if args.json {
                println!("{}", json(&row));
            }
            rows.push(row);
        }
    }
    if !args.json {
        println!("{}", table(&rows));
    }
    if let Some(path) = &args.csv
        && let Err(e) = std::fs::write(path, csv(&rows))
    {
        eprintln!("bench: cannot write {path}: {e}");
        return ExitCode::from(1);
    }
    if let Some(path) = &args.plot
        && let Err(e) = plot(&rows, path)
    {
        eprintln!("bench: cannot plot {path}: {e}");
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}

/// Timed steps a case runs before the next case of its group takes a turn.
const ROUND: u64 = 5;

/// The cases that differ only in the method, as lists of indices into `cases`, in order: they
/// are timed together, taking turns, so that a change of the machine's speed during the run
/// (other work beside it) falls on every method alike and the ratios between them hold.
fn groups(cases: &[Case]) -> Vec<Vec<usize>> {
    let key = |c: &Case| {
        (
            c.scene,
            c.n,
            c.scale.to_bits(),
            c.world_scale.to_bits(),
            c.cell.to_bits(),
            c.dense,
        )
    };
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (i, c) in cases.iter().enumerate() {
        match groups.iter_mut().find(|g| key(&cases[g[0]]) == key(c)) {
            Some(g) => g.push(i),
            None => groups.push(vec![i]),
        }
    }
    groups
}

/// Runs one group: every case prepared, then [`ROUND`] steps of each in turn until all are done.
pub(crate) fn run_group(cases: &[Case], group: &[usize]) -> Vec<Row> {
    let mut running: Vec<Result<Running, Box<Row>>> = group
        .iter()
        .map(|&i| {
            let case = &cases[i];
            eprintln!(
                "[{}/{}] {}{} n={} scale={} cell={} method={} ...",
                i + 1,
                cases.len(),
                case.scene,
                if case.dense { " dense" } else { "" },
                case.n,
                case.scale,
                case.cell,
                case.method.name()
            );
            prepare(case)
        })
        .collect();
    let live = running.iter().filter(|r| r.is_ok()).count();
    while running.iter().any(|r| r.as_ref().is_ok_and(|r| !r.done())) {
        for r in running.iter_mut().flatten() {
            if !r.done() {
                r.advance(ROUND, live > 1);
            }
        }
    }
    running
        .into_iter()
        .map(|r| r.map_or_else(|row| *row, Running::finish))
        .collect()
}
