//! The bench's output: the markdown table beside the thesis's figures, JSON lines and CSV.

use std::fmt::Write as _;

use super::cases::Case;
use super::runner::Row;

/// The thesis's measured tables (FPS including drawing), kept in the project.
const THESIS_CSV: &str = include_str!("../../assets/thesis_tables.csv");

/// The thesis's FPS for a case, as "min" or "min–max".
pub fn thesis(case: &Case) -> String {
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

pub fn fmt_ms(v: f64) -> String {
    if v.is_nan() {
        "—".into()
    } else if v < 1.0 {
        format!("{v:.3}")
    } else {
        format!("{v:.2}")
    }
}

/// Nanoseconds of the whole step per contact found (NaN without contacts).
pub fn ns_per_contact(r: &Row) -> f64 {
    let per_step = r.contacts as f64 / r.case.steps.max(1) as f64;
    if per_step > 0.0 {
        r.median * 1e6 / per_step
    } else {
        f64::NAN
    }
}

fn fmt_ns(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.1}")
    } else {
        "—".into()
    }
}

pub fn table(rows: &[Row]) -> String {
    let mut s = String::new();
    s.push_str("Simulation only, milliseconds per step on this machine (median; min–max for random emissions). ");
    s.push_str("The thesis column is its FPS *including drawing* on a desktop GPU, for comparison of shape, not value.\n\n");
    s.push_str("| scene | systems | N | scale | world | method | steps | median ms | min–max ms | steps/s | cell | contacts/step | ns/contact | alive | B/particle | draw order ms | thesis FPS |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        let c = &r.case;
        let steps_per_s = if r.median > 0.0 {
            1000.0 / r.median
        } else {
            f64::INFINITY
        };
        let _ = writeln!(
            s,
            "| {}{} | {} | {} | {} | {:.2} | {} | {} | {} | {} | {} | {:.4} | {} | {} | {} | {} | {} | {} |",
            c.scene,
            if c.dense { " dense" } else { "" },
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
            c.cell,
            if r.skipped.is_some() {
                "—".into()
            } else {
                let per_step = r.contacts as f64 / c.steps as f64;
                let decimals = if per_step < 10.0 { 1 } else { 0 };
                format!("{per_step:.decimals$}")
            },
            fmt_ns(ns_per_contact(r)),
            r.alive,
            if r.bytes_per_particle.is_nan() {
                "—".into()
            } else {
                format!("{:.1}", r.bytes_per_particle)
            },
            fmt_ms(r.draw_order_ms),
            thesis(c),
        );
    }
    s
}

pub fn json(r: &Row) -> String {
    let c = &r.case;
    // Four decimals; a non-finite figure (a skipped case) is null.
    let num = |v: f64| v.is_finite().then(|| (v * 1e4).round() / 1e4);
    let mut line = serde_json::json!({
        "scene": c.scene,
        "systems": c.systems,
        "n": c.n,
        "scale": c.scale,
        "world_scale": num(c.world_scale as f64),
        "method": c.method.name(),
        "steps": c.steps,
        "cell": num(c.cell as f64),
        "dense": c.dense,
        "median_ms": num(r.median),
        "mean_ms": num(r.mean),
        "min_ms": num(r.min),
        "max_ms": num(r.max),
        "contacts": r.contacts,
        "contacts_per_step": num(r.contacts as f64 / c.steps.max(1) as f64),
        "ns_per_contact": num(ns_per_contact(r)),
        "alive": r.alive,
        "bytes_per_particle": num(r.bytes_per_particle),
        "draw_order_ms": num(r.draw_order_ms),
    });
    if let Some(s) = &r.skipped {
        line["skipped"] = s.clone().into();
    }
    line.to_string()
}

pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "scene,dense,cell,systems,n,scale,world_scale,method,steps,median_ms,min_ms,max_ms,contacts,alive,bytes_per_particle,draw_order_ms,thesis_fps\n",
    );
    for r in rows {
        let c = &r.case;
        let _ = writeln!(
            s,
            "{},{},{:.4},{},{},{},{:.4},{},{},{:.4},{:.4},{:.4},{},{},{:.2},{:.4},{}",
            c.scene,
            c.dense,
            c.cell,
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
            r.draw_order_ms,
            thesis(c),
        );
    }
    s
}
