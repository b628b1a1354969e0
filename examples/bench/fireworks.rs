//! `bench --fireworks`: the fireworks effect (`assets/effects/fireworks.ips.ron`: rockets that
//! leave ribbon trails, a spawn rule while alive, and burst on death) at the size the motion
//! issue names: about 100 rockets in flight, each trail 64 segments (a point a tick for 65
//! ticks), 200 sparks a burst. The app is `bench --render`'s (the renderer, no window), so each
//! frame runs the tick and the render world's extraction and upload; the row is the median of
//! the tick plus the extraction, beside a plain copy of the bytes uploaded.

use bevy_ips::effects::{EffectSpec, parse_effect};
use bevy_ips::prelude::*;
use bevy_ips::render::{ParticleRenderStats, RenderPhase};

use super::render::{ReferenceCopy, app_with, frame};
use super::runner::percentile;

/// Rockets in flight at once (the emitter's rate times their mean lifetime).
const ROCKETS: f32 = 100.0;
/// Sparks a burst.
const SPARKS: u32 = 200;

/// The fireworks file, made the size.
fn scene() -> EffectSpec {
    let text = include_str!("../../assets/effects/fireworks.ips.ron");
    let mut spec = parse_effect("fireworks.ips.ron", text).expect("the fireworks file reads");
    for preset in &mut spec.systems {
        match &*preset.system.name {
            "rocket" => {
                preset.capacity = 2 * ROCKETS as usize;
                let lifetime = preset.template.lifetime.mean();
                if let Some((emitter, _)) = &mut preset.emitter {
                    emitter.set_rate(ROCKETS / lifetime).expect("a rate");
                }
            }
            "trail" => preset.capacity = 80 * ROCKETS as usize,
            "spark" => preset.capacity = 400 * ROCKETS as usize,
            _ => {}
        }
    }
    for rule in &mut spec.spawns {
        if rule.name == "burst" {
            rule.count = SPARKS;
        }
    }
    spec
}

/// Measures the fireworks and prints the row (a JSON line with `--json`, else a table).
pub fn run(quick: bool, as_json: bool) {
    let (warm, frames) = if quick { (120, 40) } else { (240, 120) };
    eprintln!("bench --fireworks: {warm} frames to fill, {frames} timed ...");
    // The method the file names (and the example runs it with): `independent`, since nothing in
    // it meets anything.
    let scene = scene();
    let method = scene.default_method();
    let mut app = app_with(scene, method);
    for _ in 0..warm {
        frame(&mut app);
    }
    let stats = app.world().resource::<ParticleRenderStats>().clone();
    let mut copy = ReferenceCopy::default();
    let (mut sum, mut tick, mut extract, mut copies) = (vec![], vec![], vec![], vec![]);
    let mut alive = [vec![], vec![], vec![]];
    for _ in 0..frames {
        frame(&mut app);
        let ips = app.world().resource::<IpsStats>();
        let (t, e) = (ips.tick_ms(), stats.last_ms(RenderPhase::Extract));
        tick.push(t);
        extract.push(e);
        sum.push(t + e);
        for (k, name) in ["rocket", "trail", "spark"].into_iter().enumerate() {
            alive[k].push(ips.system(name).map_or(0.0, |s| s.alive as f64));
        }
        copies.push(copy.time(stats.last_upload_bytes() as usize));
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        percentile(&v, 0.5)
    };
    let [rockets, trail, sparks] = alive.map(median);
    let (sum, tick, extract, copy) = (median(sum), median(tick), median(extract), median(copies));
    let row = serde_json::json!({
        "case": "fireworks",
        "method": method.name(),
        "frames": frames,
        "rockets": rockets,
        "trail_points": trail,
        "sparks": sparks,
        "tick_ms": (tick * 1e3).round() / 1e3,
        "extract_ms": (extract * 1e3).round() / 1e3,
        "tick_plus_extract_ms": (sum * 1e3).round() / 1e3,
        "copy_ms": (copy * 1e3).round() / 1e3,
        "over_copy": ((extract / copy.max(1e-9)) * 1e2).round() / 1e2,
    });
    if as_json {
        println!("{row}");
    } else {
        println!(
            "| rockets | trail points | sparks | tick ms | extract ms | tick + extract ms | copy ms |"
        );
        println!("|---|---|---|---|---|---|---|");
        println!(
            "| {rockets} | {trail} | {sparks} | {tick:.3} | {extract:.3} | {sum:.3} | {copy:.3} |"
        );
    }
}
