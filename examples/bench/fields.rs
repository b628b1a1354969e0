//! `bench --fields`: the cost of fields. A field's step alone at The Powder Toy's air grid (153 ×
//! 96 cells of 4 px under a 612 × 384 screen) and at the 2 × 1M soup's world at the thesis cell
//! (about 41k cells), in still air, in a wind and with heat lifting the air; then the whole tick
//! of the heat variant of fire and snow against the kernel version, at scale 10, timed in turns
//! in the same run.

use std::time::Instant;

use bevy::prelude::*;
use bevy_ips::config::THESIS_BOUNDS;
use bevy_ips::config::THESIS_CELL_SIZE;
use bevy_ips::fields::{AirSpec, FieldSpec, Fields};
use bevy_ips::prelude::*;

use super::cases::Case;
use super::report::json;
use super::run_group;
use super::runner::percentile;

/// Field steps timed for each size.
const FIELD_STEPS: usize = 2000;

/// Prints the rows (JSON lines with `--json`, else a short table).
pub fn run(as_json: bool) {
    let powder = Rect::new(0.0, 0.0, 612.0, 384.0);
    let soup = Rect {
        min: THESIS_BOUNDS.min * 10f32.sqrt(),
        max: THESIS_BOUNDS.max * 10f32.sqrt(),
    };
    let grids = [
        ("powder_toy_air", powder, 4.0),
        ("soup_2x1m_world", soup, THESIS_CELL_SIZE),
    ];
    for (air, (label, bounds, cell)) in [Air::Still, Air::Wind, Air::Lifted]
        .into_iter()
        .flat_map(|a| grids.map(|g| (a, g)))
    {
        let (cells, ms) = time_field_step(bounds, cell, air);
        let case = match air {
            Air::Still => "field_step",
            Air::Wind => "field_step_windy",
            Air::Lifted => "field_step_lifted",
        };
        let row = serde_json::json!({
            "case": case,
            "grid": label,
            "field_cells": cells,
            "median_ms": (ms * 1e5).round() / 1e5,
        });
        print_row(
            as_json,
            &row.to_string(),
            &format!("{case} {label}: {cells} cells, {ms:.4} ms a step"),
        );
    }
    let case = |scene| Case {
        scene,
        systems: 4,
        n: 1000,
        scale: 10.0,
        world_scale: 1.0,
        method: DetectionMethod::Probabilistic,
        warmup: 300,
        steps: 300,
        cell: THESIS_CELL_SIZE,
        dense: false,
    };
    let cases = [case("fire_and_snow_heat"), case("fire_and_snow")];
    let cells = heat_scene_cells();
    let rows = run_group(&cases, &[0, 1]);
    for r in &rows {
        let mut line: serde_json::Value = serde_json::from_str(&json(r)).expect("rows are JSON");
        line["case"] = "tick".into();
        line["field_cells"] = if r.case.scene.contains("heat") {
            cells
        } else {
            0
        }
        .into();
        let text = format!("{} at scale 10: {:.4} ms a tick", r.case.scene, r.median);
        print_row(as_json, &line.to_string(), &text);
    }
    if let [heat, kernel] = &rows[..] {
        let ratio = heat.median / kernel.median;
        let row =
            serde_json::json!({"case": "heat_over_kernel", "ratio": (ratio * 1e4).round() / 1e4});
        print_row(
            as_json,
            &row.to_string(),
            &format!("heat / kernel tick: {ratio:.3}"),
        );
    }
}

/// The cells of the heat scene's field (the thesis world at the thesis cell).
fn heat_scene_cells() -> usize {
    bevy_ips::testing::CellGeometry::new(THESIS_BOUNDS, THESIS_CELL_SIZE).cells()
}

/// The air a timed field step is in.
#[derive(Clone, Copy, PartialEq)]
enum Air {
    Still,
    /// A wind of a cell a second: every step carries the field.
    Wind,
    /// The wind, and the heat lifting the air.
    Lifted,
}

/// One field over `bounds` with cells of `cell`, a blob of heat in the middle, stepped at 60 Hz
/// with a diffusivity of a tenth of a cell² a tick and relaxation, in `air`: its cells and the
/// median ms of a step.
fn time_field_step(bounds: Rect, cell: f32, air: Air) -> (usize, f64) {
    let mut fields = Fields::default();
    fields
        .set_world(bounds, cell)
        .expect("the bench's worlds fit");
    let spec = FieldSpec::new("heat")
        .with_conductivity(0.1 * cell * cell * 60.0)
        .with_relaxation(0.2)
        .with_ambient(20.0);
    fields.add(spec).expect("the bench's field is valid");
    let wind = AirSpec::still().with_wind(Vec2::new(cell, 0.0));
    match air {
        Air::Still => {}
        Air::Wind => fields.set_air(wind).expect("the bench's air is valid"),
        // The blob's peak lifts its air about a cell a tick.
        Air::Lifted => fields
            .set_air(wind.lifted_by("heat", cell * 60.0 / 1e6, 1.0))
            .expect("the bench's air is valid"),
    }
    let heat = fields.get_mut("heat").expect("just added");
    heat.deposit(bounds.center(), 1e6 * cell * cell);
    let cells = heat.values().len();
    let mut ms: Vec<f64> = (0..FIELD_STEPS)
        .map(|_| {
            let t = Instant::now();
            fields.step(1.0 / 60.0);
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    (cells, percentile(&ms, 0.5))
}

fn print_row(as_json: bool, line: &str, text: &str) {
    if as_json {
        println!("{line}");
    } else {
        println!("{text}");
    }
}
