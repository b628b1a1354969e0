//! The sand pile's slope for `bench --forces`: `assets/effects/sandpile.ips.ron` poured out and
//! settled, then a line fitted on each flank to the highest grain of each column one diameter
//! wide (the columns between a fifth and four fifths of the pile's height, so neither the peak
//! nor the foot), on one thread and on every thread.

use core::time::Duration;

use bevy::prelude::*;
use bevy_ips::prelude::*;
use bevy_ips::scenes::{SceneParams, scene};
use bevy_ips::testing::{headless_app, run_ticks};
use serde_json::{Value, json};

use super::forces::round;

/// The pile's slope angles in degrees (left flank, right flank) after `seconds`, on one thread
/// when `serial`.
pub fn pile_angles(seconds: u64, serial: bool) -> (f64, f64) {
    let spec = scene("sandpile", SceneParams::default()).expect("the shipped sand pile");
    let config = spec.config(IpsConfig {
        method: spec.default_method(),
        timestep: Some(1.0 / 60.0),
        ..default()
    });
    let mut app = headless_app(config, Duration::from_secs_f64(1.0 / 60.0));
    app.insert_resource(bevy_ips::Execution {
        serial,
        ..default()
    });
    let d = spec.systems[0].template.size.max;
    let floor = spec.bounds.min.y;
    spec.spawn_in(app.world_mut());
    run_ticks(&mut app, 60 * seconds, |_| {});
    let mut q = app.world_mut().query::<&ParticlePool>();
    let pool = q.iter(app.world()).next().expect("the sand");
    slopes(pool.positions(), d, floor)
}

/// The slope angle of each flank of the pile of grains at `positions`.
fn slopes(positions: &[Vec2], d: f32, floor: f32) -> (f64, f64) {
    let lo = positions.iter().map(|p| p.x).fold(f32::INFINITY, f32::min);
    let hi = positions
        .iter()
        .map(|p| p.x)
        .fold(f32::NEG_INFINITY, f32::max);
    let cols = (((hi - lo) / d) as usize + 1).max(1);
    let mut top = vec![f32::NEG_INFINITY; cols];
    for p in positions {
        let c = (((p.x - lo) / d) as usize).min(cols - 1);
        top[c] = top[c].max(p.y - floor);
    }
    let peak = (0..cols)
        .max_by(|&a, &b| top[a].total_cmp(&top[b]))
        .unwrap_or(0);
    let h = top[peak];
    let flank = |range: Vec<usize>| {
        let pts: Vec<(f64, f64)> = range
            .into_iter()
            .filter(|&c| top[c] > 0.2 * h && top[c] < 0.8 * h)
            .map(|c| (c as f64 * d as f64, top[c] as f64))
            .collect();
        fit_angle(&pts)
    };
    (
        flank((0..peak).collect()),
        flank((peak + 1..cols).collect()),
    )
}

/// The angle (degrees, 0..90) of the least-squares line through `pts`.
fn fit_angle(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    if n < 2.0 {
        return f64::NAN;
    }
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    (sxy / sxx).abs().atan().to_degrees()
}

/// The `bench --forces` row: the angles 3 s after the pouring ends (13.3 s), and (not quick)
/// at 60 s, which shows how far the pile has crept since.
pub fn slope_row(quick: bool) -> Value {
    let seconds = if quick { 6 } else { 16 };
    let (l1, r1) = pile_angles(seconds, true);
    let (l2, r2) = pile_angles(seconds, false);
    let later = (!quick).then(|| {
        let (l, r) = pile_angles(60, false);
        [round(l, 1), round(r, 1)]
    });
    json!({
        "case": "sandpile",
        "seconds": seconds,
        "angle_deg_one_thread": [round(l1, 1), round(r1, 1)],
        "angle_deg_all_threads": [round(l2, 1), round(r2, 1)],
        "angle_deg_at_60_s": later,
    })
}
