//! Running one case: a headless app, warm-up, timed steps, contacts, alive and memory.

use core::time::Duration;

use bevy::prelude::*;
use bevy_ips::DEFAULT_TIMESTEP;
use bevy_ips::prelude::*;
use bevy_ips::scenes::{Scene, SceneParams};
use bevy_ips::sim::SpawnOrderScratch;
use bevy_ips::stats::simulation_bytes;
use bevy_ips::{headless_app, run_ticks};

use super::cases::Case;

/// Pair tests above which naive is skipped (its cost is then estimated, not measured).
pub const NAIVE_MAX_PAIRS: f64 = 2e9;
/// Above this many pair tests a step, naive is measured over a few steps only.
pub const NAIVE_FEW_STEPS_ABOVE: f64 = 5e8;

#[derive(Clone, Debug)]
pub struct Row {
    pub case: Case,
    pub median: f64,
    pub min: f64,
    pub max: f64,
    pub contacts: u64,
    pub alive: usize,
    pub bytes_per_particle: f64,
    pub draw_order_ms: f64,
    pub skipped: Option<String>,
}

pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

pub fn run(case: &Case) -> Row {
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
            cell_size: case.cell,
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
                draw_order_ms: f64::NAN,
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
        draw_order_ms: draw_order_ms(&mut app),
        skipped: None,
    }
}

/// Pair tests the naive method would do in one step (all pairs of the rules' system pairs).
pub fn naive_pairs(app: &App) -> f64 {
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

/// Every buffer that grows with particles or contacts ([`simulation_bytes`]) per live particle.
pub fn bytes_per_particle(app: &mut App) -> f64 {
    let world = app.world_mut();
    let alive: usize = world
        .query::<&ParticlePool>()
        .iter(world)
        .map(ParticlePool::len)
        .sum();
    let bytes = simulation_bytes(world);
    if alive == 0 {
        0.0
    } else {
        bytes as f64 / alive as f64
    }
}

/// Milliseconds to put every pool in spawn order (what the renderer draws by), the median of
/// five.
pub fn draw_order_ms(app: &mut App) -> f64 {
    let world = app.world_mut();
    let (mut order, mut scratch) = (Vec::new(), SpawnOrderScratch::default());
    let mut ms: Vec<f64> = (0..5)
        .map(|_| {
            let start = std::time::Instant::now();
            for pool in world.query::<&ParticlePool>().iter(world) {
                pool.spawn_order_into(&mut order, &mut scratch);
            }
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    ms[2]
}
