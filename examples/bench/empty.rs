//! `bench --empty`: what the simulation costs a game before a particle exists. A headless app
//! with the plugin and nothing else, ticked at 60 Hz: the tick as the per-set clock sees it
//! (`tick_ms`, what `stress --n 0` reports) and the whole `App::update` around it (`frame_ms`:
//! Bevy's own schedules too), medians over the timed ticks.

use std::time::Instant;

use bevy::prelude::*;
use bevy_ips::DEFAULT_TIMESTEP;
use bevy_ips::prelude::*;
use bevy_ips::testing::headless_app;

use super::runner::percentile;

/// Ticks before timing, and ticks timed.
const WARM: u64 = 200;
const TIMED: usize = 2000;

/// Prints the row (JSON with `--json`, else a line).
pub fn run(as_json: bool) {
    let frame = core::time::Duration::from_secs_f64(DEFAULT_TIMESTEP);
    let mut app = headless_app(IpsConfig::thesis(), frame);
    for _ in 0..WARM {
        app.update();
    }
    let (mut tick, mut whole) = (Vec::with_capacity(TIMED), Vec::with_capacity(TIMED));
    for _ in 0..TIMED {
        let t = Instant::now();
        app.update();
        whole.push(t.elapsed().as_secs_f64() * 1e3);
        tick.push(app.world().resource::<IpsStats>().tick_ms());
    }
    for v in [&mut tick, &mut whole] {
        v.sort_by(f64::total_cmp);
    }
    let (tick, whole) = (percentile(&tick, 0.5), percentile(&whole, 0.5));
    let row = serde_json::json!({
        "case": "empty_tick",
        "ticks": TIMED,
        "tick_ms": (tick * 1e5).round() / 1e5,
        "frame_ms": (whole * 1e5).round() / 1e5,
    });
    if as_json {
        println!("{row}");
    } else {
        println!("empty tick: {tick:.4} ms (the whole update: {whole:.4} ms)");
    }
}
