//! The benchmark: the thesis's experiments (its tables 3.1–3.3, fire and rain, fire and snow) and
//! far beyond them, simulation only (no rendering), printed beside the thesis's own figures.
//!
//! ```text
//! cargo run --release --example bench                      # the full sweep (minutes)
//! cargo run --release --example bench -- --quick           # under a minute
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
//! The thesis's figures are frames per second *including drawing* on a desktop GPU (Ryzen 5 3600,
//! RX 580); ours are *simulation* milliseconds per step on this machine. Compare shapes and
//! ratios, not absolute values.

use core::time::Duration;
use std::fmt::Write as _;
use std::process::ExitCode;

use bevy::prelude::*;
use bevy_ips::DEFAULT_TIMESTEP;
use bevy_ips::detect::{ContactSet, ParticleGrid};
use bevy_ips::prelude::*;
use bevy_ips::scenes::{Scene, SceneParams};
use bevy_ips::{headless_app, run_ticks};

/// The thesis's measured tables (FPS including drawing), kept in the project.
const THESIS_CSV: &str = include_str!("../assets/thesis_tables.csv");

/// Soup sizes of tables 3.1/3.2, and beyond.
const SOUP_N: [usize; 8] = [100, 200, 500, 1000, 2000, 5000, 10000, 20000];
const SOUP_BEYOND: [usize; 2] = [100_000, 1_000_000];
/// Random-emission sizes of table 3.3.
const RANDOM_N: [usize; 6] = [100, 500, 1000, 2000, 5000, 10000];
/// Pair tests above which naive is skipped (its cost is then estimated, not measured).
const NAIVE_MAX_PAIRS: f64 = 2e9;
/// Above this many pair tests a step, naive is measured over a few steps only.
const NAIVE_FEW_STEPS_ABOVE: f64 = 5e7;

#[derive(Clone, Debug)]
struct Case {
    scene: &'static str,
    systems: usize,
    n: usize,
    scale: f32,
    world_scale: f32,
    method: DetectionMethod,
    warmup: u64,
    steps: u64,
}

#[derive(Clone, Debug)]
struct Row {
    case: Case,
    median: f64,
    min: f64,
    max: f64,
    contacts: u64,
    alive: usize,
    bytes_per_particle: f64,
    skipped: Option<String>,
}

struct Args {
    scene: Option<String>,
    method: Option<DetectionMethod>,
    n: Option<usize>,
    scale: Option<f32>,
    steps: Option<u64>,
    world_scale: Option<f32>,
    quick: bool,
    json: bool,
    csv: Option<String>,
    plot: Option<String>,
}

fn parse() -> Result<Args, String> {
    let mut a = Args {
        scene: None,
        method: None,
        n: None,
        scale: None,
        steps: None,
        world_scale: None,
        quick: false,
        json: false,
        csv: None,
        plot: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = |name: &str| it.next().ok_or_else(|| format!("{name} needs a value"));
        let num = |s: String, name: &str| -> Result<f64, String> {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v > 0.0)
                .ok_or_else(|| format!("{name}: '{s}' is not a positive number"))
        };
        match flag.as_str() {
            "--scene" => a.scene = Some(value("--scene")?),
            "--method" => {
                let m = value("--method")?;
                a.method = Some(
                    DetectionMethod::from_name(&m)
                        .ok_or_else(|| format!("unknown method '{m}'"))?,
                );
            }
            "--n" => a.n = Some(num(value("--n")?, "--n")? as usize),
            "--scale" => a.scale = Some(num(value("--scale")?, "--scale")? as f32),
            "--steps" => a.steps = Some(num(value("--steps")?, "--steps")? as u64),
            "--world-scale" => {
                a.world_scale = Some(num(value("--world-scale")?, "--world-scale")? as f32)
            }
            "--quick" => a.quick = true,
            "--json" => a.json = true,
            "--csv" => a.csv = Some(value("--csv")?),
            "--plot" => a.plot = Some(value("--plot")?),
            other => return Err(format!("unknown option '{other}'")),
        }
    }
    if let Some(s) = &a.scene
        && ![
            "soup2",
            "soup3",
            "random_emissions",
            "fire_and_rain",
            "fire_and_snow",
        ]
        .contains(&s.as_str())
    {
        return Err(format!("unknown bench scene '{s}'"));
    }
    Ok(a)
}

/// The soup world scale that keeps the thesis's density at N = 10000.
fn soup_world_scale(n: usize) -> f32 {
    if n > 20_000 {
        (n as f32 / 10_000.0).sqrt()
    } else {
        1.0
    }
}

/// A soup measurement at constant density.
fn soup_case(
    scene: &'static str,
    systems: usize,
    n: usize,
    method: DetectionMethod,
    steps: u64,
) -> Case {
    Case {
        scene,
        systems,
        n,
        scale: 1.0,
        world_scale: soup_world_scale(n),
        method,
        warmup: 2,
        steps,
    }
}

fn cases(a: &Args) -> Vec<Case> {
    let mut out = Vec::new();
    let all_methods = [
        DetectionMethod::Independent,
        DetectionMethod::Naive,
        DetectionMethod::Grid,
        DetectionMethod::Adaptive,
        DetectionMethod::Probabilistic,
    ];
    // Enough steps for a steady median on a noisy machine, within a second or so a case.
    let soup_steps = |n: usize| match n {
        1_000_000.. => 20,
        100_000.. => 60,
        _ => 30,
    };
    let (soup_n, random_n, scales): (Vec<usize>, Vec<usize>, Vec<f32>) = if a.quick {
        (vec![100, 1000, 5000], vec![1000], vec![1.0])
    } else {
        (
            SOUP_N.iter().chain(&SOUP_BEYOND).copied().collect(),
            RANDOM_N.to_vec(),
            vec![1.0, 10.0, 100.0],
        )
    };
    for systems in [2, 3] {
        let scene = if systems == 2 { "soup2" } else { "soup3" };
        for &n in &soup_n {
            if systems == 3 && n > 20_000 {
                continue;
            }
            for m in all_methods {
                let steps = if a.quick { 10 } else { soup_steps(n) };
                out.push(soup_case(scene, systems, n, m, steps));
            }
        }
    }
    for &n in &random_n {
        for m in all_methods {
            out.push(Case {
                scene: "random_emissions",
                systems: 2,
                n,
                scale: 1.0,
                world_scale: 1.0,
                method: m,
                warmup: if a.quick { 60 } else { 300 },
                steps: if a.quick { 60 } else { 300 },
            });
        }
    }
    for scene in ["fire_and_rain", "fire_and_snow"] {
        for &scale in &scales {
            for m in all_methods {
                out.push(Case {
                    scene,
                    systems: if scene == "fire_and_rain" { 2 } else { 4 },
                    n: 0,
                    scale,
                    world_scale: 1.0,
                    method: m,
                    warmup: if a.quick { 120 } else { 600 },
                    steps: if a.quick { 30 } else { 120 },
                });
            }
        }
    }
    out.retain(|c| {
        a.scene.as_ref().is_none_or(|s| s == c.scene)
            && a.method.is_none_or(|m| m == c.method)
            && a.n.is_none_or(|n| n == c.n || c.n == 0)
            && a.scale.is_none_or(|s| s == c.scale)
    });
    // A size asked for that the sweep does not have: measure it too.
    if let Some(n) = a.n
        && !out.iter().any(|c| c.n == n)
    {
        for systems in [2, 3] {
            let scene = if systems == 2 { "soup2" } else { "soup3" };
            if a.scene.as_ref().is_some_and(|s| s != scene) || (a.scene.is_none() && systems == 3) {
                continue;
            }
            for m in all_methods {
                if a.method.is_some_and(|x| x != m) {
                    continue;
                }
                out.push(soup_case(scene, systems, n, m, soup_steps(n)));
            }
        }
    }
    for c in &mut out {
        if let Some(s) = a.steps {
            c.steps = s;
        }
        if let Some(w) = a.world_scale {
            c.world_scale = w;
        }
    }
    out
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn run(case: &Case) -> Row {
    let params = SceneParams {
        n: case.n.max(1),
        scale: case.scale,
        world_scale: case.world_scale,
    };
    let scene = Scene::by_name(case.scene, params).expect("bench scenes exist");
    // Naive warms up with an exact method of the same result, then switches (methods switch at
    // run time), so that its cost is measured without waiting minutes for the scene to fill.
    let warm_method = if case.method == DetectionMethod::Naive {
        DetectionMethod::Adaptive
    } else {
        case.method
    };
    let mut app = headless_app(
        scene.config(IpsConfig {
            seed: 1,
            method: warm_method,
            ..default()
        }),
        Duration::from_secs_f64(DEFAULT_TIMESTEP),
    );
    scene.spawn_in(app.world_mut());
    run_ticks(&mut app, case.warmup, |_| {});
    let alive_now = app.world().resource::<IpsStats>().alive();
    let mut steps = case.steps;
    if case.method == DetectionMethod::Naive {
        let pairs = naive_pairs(&app);
        if pairs > NAIVE_MAX_PAIRS {
            return Row {
                case: case.clone(),
                median: f64::NAN,
                min: f64::NAN,
                max: f64::NAN,
                contacts: 0,
                alive: alive_now,
                bytes_per_particle: f64::NAN,
                skipped: Some(format!("skipped: {pairs:.1e} pair tests a step")),
            };
        }
        app.world_mut().insert_resource(DetectionMethod::Naive);
        if pairs > NAIVE_FEW_STEPS_ABOVE {
            steps = steps.min(3);
        }
    }
    let contacts_before = app.world().resource::<IpsStats>().total_contacts;
    let mut ms = Vec::with_capacity(steps as usize);
    let target = case.warmup + steps;
    run_ticks(&mut app, target, |app| {
        ms.push(
            app.world()
                .resource::<IpsStats>()
                .set_ms
                .iter()
                .sum::<f64>(),
        );
    });
    ms.sort_by(f64::total_cmp);
    let stats = app.world().resource::<IpsStats>();
    let alive = stats.alive();
    let contacts = stats.total_contacts - contacts_before;
    Row {
        case: Case {
            steps,
            ..case.clone()
        },
        median: percentile(&ms, 0.5),
        min: ms.first().copied().unwrap_or(0.0),
        max: ms.last().copied().unwrap_or(0.0),
        contacts,
        alive,
        bytes_per_particle: bytes_per_particle(&mut app),
        skipped: None,
    }
}

/// Pair tests the naive method would do in one step (all pairs of the rules' system pairs).
fn naive_pairs(app: &App) -> f64 {
    let stats = app.world().resource::<IpsStats>();
    let n: Vec<f64> = stats.systems.iter().map(|s| s.alive as f64).collect();
    let mut pairs = 0.0;
    for i in 0..n.len() {
        for j in i + 1..n.len() {
            pairs += n[i] * n[j];
        }
    }
    pairs
}

/// Bytes of pool storage, grid and contact tables per live particle.
fn bytes_per_particle(app: &mut App) -> f64 {
    let world = app.world_mut();
    let mut q = world.query::<&ParticlePool>();
    let (mut bytes, mut alive) = (0usize, 0usize);
    for p in q.iter(world) {
        bytes += p.storage_bytes();
        alive += p.len();
    }
    bytes += world.resource::<ParticleGrid>().bytes();
    bytes += world.resource::<ContactSet>().bytes();
    if alive == 0 {
        0.0
    } else {
        bytes as f64 / alive as f64
    }
}

/// The thesis's FPS for a case, as "min" or "min–max".
fn thesis(case: &Case) -> String {
    let scene = match case.scene {
        "soup2" | "soup3" => "soup",
        "random_emissions" => "random_emissions",
        "fire_and_rain" if case.scale == 1.0 => "fire_and_rain",
        _ => return "—".into(),
    };
    let n = if scene == "fire_and_rain" {
        "5000/2000".to_string()
    } else {
        case.n.to_string()
    };
    for line in THESIS_CSV.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() == 7
            && f[1] == scene
            && f[2] == case.systems.to_string()
            && f[3] == n
            && f[4] == case.method.name()
        {
            return if f[5] == f[6] {
                f[5].to_string()
            } else {
                format!("{}–{}", f[5], f[6])
            };
        }
    }
    "—".into()
}

fn fmt_ms(v: f64) -> String {
    if v.is_nan() {
        "—".into()
    } else if v < 1.0 {
        format!("{v:.3}")
    } else {
        format!("{v:.2}")
    }
}

fn table(rows: &[Row]) -> String {
    let mut s = String::new();
    s.push_str("Simulation only, milliseconds per step on this machine (median; min–max for random emissions). ");
    s.push_str("The thesis column is its FPS *including drawing* on a desktop GPU, for comparison of shape, not value.\n\n");
    s.push_str("| scene | systems | N | scale | world | method | steps | median ms | min–max ms | steps/s | contacts/step | alive | B/particle | thesis FPS |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        let c = &r.case;
        let steps_per_s = if r.median > 0.0 {
            1000.0 / r.median
        } else {
            f64::INFINITY
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.2} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            c.scene,
            c.systems,
            if c.n == 0 {
                "—".to_string()
            } else {
                c.n.to_string()
            },
            c.scale,
            c.world_scale,
            c.method.name(),
            c.steps,
            r.skipped.clone().unwrap_or_else(|| fmt_ms(r.median)),
            if r.skipped.is_some() {
                "—".into()
            } else {
                format!("{}–{}", fmt_ms(r.min), fmt_ms(r.max))
            },
            if r.skipped.is_some() {
                "—".into()
            } else {
                format!("{steps_per_s:.0}")
            },
            if r.skipped.is_some() {
                "—".into()
            } else {
                format!("{:.0}", r.contacts as f64 / c.steps as f64)
            },
            r.alive,
            if r.bytes_per_particle.is_nan() {
                "—".into()
            } else {
                format!("{:.1}", r.bytes_per_particle)
            },
            thesis(c),
        );
    }
    s
}

fn json(r: &Row) -> String {
    let c = &r.case;
    let num = |v: f64| {
        if v.is_finite() {
            format!("{v:.4}")
        } else {
            "null".into()
        }
    };
    format!(
        "{{\"scene\":\"{}\",\"systems\":{},\"n\":{},\"scale\":{},\"world_scale\":{:.4},\"method\":\"{}\",\"steps\":{},\"median_ms\":{},\"min_ms\":{},\"max_ms\":{},\"contacts\":{},\"alive\":{},\"bytes_per_particle\":{}{}}}",
        c.scene,
        c.systems,
        c.n,
        c.scale,
        c.world_scale,
        c.method.name(),
        c.steps,
        num(r.median),
        num(r.min),
        num(r.max),
        r.contacts,
        r.alive,
        num(r.bytes_per_particle),
        r.skipped
            .as_ref()
            .map(|s| format!(",\"skipped\":\"{s}\""))
            .unwrap_or_default(),
    )
}

fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "scene,systems,n,scale,world_scale,method,steps,median_ms,min_ms,max_ms,contacts,alive,bytes_per_particle,thesis_fps\n",
    );
    for r in rows {
        let c = &r.case;
        let _ = writeln!(
            s,
            "{},{},{},{},{:.4},{},{},{:.4},{:.4},{:.4},{},{},{:.2},{}",
            c.scene,
            c.systems,
            c.n,
            c.scale,
            c.world_scale,
            c.method.name(),
            c.steps,
            r.median,
            r.min,
            r.max,
            r.contacts,
            r.alive,
            r.bytes_per_particle,
            thesis(c),
        );
    }
    s
}

/// The thesis's figures 3.1/3.2 for this run: ms per step against N, log-log, per method.
fn plot(rows: &[Row], path: &str) -> Result<(), Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        epaint_default_fonts::UBUNTU_LIGHT,
    )
    .map_err(|_| "font")?;
    let root = BitMapBackend::new(path, (1400, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 2));
    let colors = [BLACK, RED, BLUE, RGBColor(0, 150, 0), MAGENTA];
    for (panel, (systems, scene)) in panels.iter().zip([(2, "soup2"), (3, "soup3")]) {
        let pts: Vec<&Row> = rows
            .iter()
            .filter(|r| r.case.scene == scene && r.median.is_finite() && r.median > 0.0)
            .collect();
        if pts.is_empty() {
            continue;
        }
        let xmax = pts.iter().map(|r| r.case.n).max().unwrap_or(100) as f64 * 1.5;
        let ymin = pts.iter().map(|r| r.median).fold(f64::INFINITY, f64::min) / 1.5;
        let ymax = pts.iter().map(|r| r.median).fold(0.0, f64::max) * 1.5;
        let mut chart = ChartBuilder::on(panel)
            .caption(
                format!(
                    "Particle soup, {systems} systems (cf. thesis fig. 3.{})",
                    systems - 1
                ),
                ("sans-serif", 24),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d((60.0..xmax).log_scale(), (ymin..ymax).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("particles per system")
            .y_desc("simulation ms per step")
            .label_style(("sans-serif", 15))
            .draw()?;
        for (k, m) in DetectionMethod::ALL.iter().enumerate() {
            let mut line: Vec<(f64, f64)> = pts
                .iter()
                .filter(|r| r.case.method == *m)
                .map(|r| (r.case.n as f64, r.median))
                .collect();
            line.sort_by(|a, b| a.0.total_cmp(&b.0));
            if line.is_empty() {
                continue;
            }
            let color = colors[k % colors.len()];
            chart
                .draw_series(LineSeries::new(line.clone(), color.stroke_width(2)))?
                .label(m.name())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            chart.draw_series(line.iter().map(|p| Circle::new(*p, 3, color.filled())))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", 15))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

fn main() -> ExitCode {
    let args = match parse() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("bench: {e}");
            return ExitCode::from(2);
        }
    };
    let cases = cases(&args);
    if cases.is_empty() {
        eprintln!("bench: no measurement matches the filters");
        return ExitCode::from(2);
    }
    let mut rows = Vec::with_capacity(cases.len());
    for (k, case) in cases.iter().enumerate() {
        eprintln!(
            "[{}/{}] {} n={} scale={} method={} ...",
            k + 1,
            cases.len(),
            case.scene,
            case.n,
            case.scale,
            case.method.name()
        );
        let row = run(case);
        if args.json {
            println!("{}", json(&row));
        }
        rows.push(row);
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
