//! Running one case: a headless app, warm-up, timed steps, contacts, alive and memory.

use core::time::Duration;

use bevy::prelude::*;
use bevy_ips::DEFAULT_TIMESTEP;
use bevy_ips::prelude::*;
use bevy_ips::scenes::SceneParams;
use bevy_ips::sim::SpawnOrderScratch;
use bevy_ips::stats::simulation_bytes;
use bevy_ips::testing::{headless_app, run_ticks};

use super::cases::Case;

/// Pair tests above which naive is skipped (its cost is then estimated, not measured).
pub const NAIVE_MAX_PAIRS: f64 = 2e9;
/// Above this many pair tests a step, naive is measured over a few steps only.
pub const NAIVE_FEW_STEPS_ABOVE: f64 = 5e8;

#[derive(Clone, Debug)]
pub struct Row {
    pub case: Case,
    pub median: f64,
    /// The mean step: unlike the median it counts the steps that re-sort a kept grid.
    pub mean: f64,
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

/// One case under way: its app, warmed up, and the step times measured so far.
pub struct Running {
    case: Case,
    app: App,
    /// Timed steps still to run.
    left: u64,
    contacts_before: u64,
    ms: Vec<f64>,
}

/// A case ready to time, or its row when it is skipped (naive above [`NAIVE_MAX_PAIRS`]).
pub fn prepare(case: &Case) -> Result<Running, Box<Row>> {
    let params = SceneParams {
        n: case.n.max(1),
        scale: case.scale,
        world_scale: case.world_scale,
    };
    let scene = bevy_ips::scenes::scene(case.scene, params).expect("bench scenes exist");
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
    let mut steps = case.steps;
    if case.method == DetectionMethod::Naive {
        let pairs = naive_pairs(&app);
        if pairs > NAIVE_MAX_PAIRS {
            let alive = app.world().resource::<IpsStats>().alive();
            return Err(Box::new(Row {
                case: case.clone(),
                median: f64::NAN,
                mean: f64::NAN,
                min: f64::NAN,
                max: f64::NAN,
                contacts: 0,
                alive,
                bytes_per_particle: f64::NAN,
                draw_order_ms: f64::NAN,
                skipped: Some(format!("skipped: {pairs:.1e} pair tests a step")),
            }));
        }
        app.world_mut().insert_resource(DetectionMethod::Naive);
        if pairs > NAIVE_FEW_STEPS_ABOVE {
            steps = steps.min(3);
        }
    }
    let contacts_before = app.world().resource::<IpsStats>().total_contacts;
    Ok(Running {
        case: Case {
            steps,
            ..case.clone()
        },
        app,
        left: steps,
        contacts_before,
        ms: Vec::with_capacity(steps as usize),
    })
}

impl Running {
    /// Whether every timed step has run.
    pub fn done(&self) -> bool {
        self.left == 0
    }

    /// Runs up to `steps` more timed steps. After another case ran (`switched`), one untimed
    /// step first, so that no timed step pays for the other case's use of the caches.
    pub fn advance(&mut self, steps: u64, switched: bool) {
        if switched {
            self.app.update();
            // The untimed step's contacts are not this case's measurement.
            self.contacts_before += self.last_contacts();
        }
        let steps = steps.min(self.left);
        for _ in 0..steps {
            self.app.update();
            self.ms
                .push(self.app.world().resource::<IpsStats>().tick_ms());
        }
        self.left -= steps;
    }

    /// The contacts of the last step.
    fn last_contacts(&self) -> u64 {
        self.app.world().resource::<IpsStats>().contacts
    }

    /// The case's row: median, mean, min and max step, contacts, alive, memory.
    pub fn finish(mut self) -> Row {
        self.ms.sort_by(f64::total_cmp);
        let stats = self.app.world().resource::<IpsStats>();
        let alive = stats.alive();
        let contacts = stats.total_contacts - self.contacts_before;
        let ms = &self.ms;
        Row {
            median: percentile(ms, 0.5),
            mean: ms.iter().sum::<f64>() / ms.len().max(1) as f64,
            min: ms.first().copied().unwrap_or(0.0),
            max: ms.last().copied().unwrap_or(0.0),
            contacts,
            alive,
            bytes_per_particle: bytes_per_particle(&mut self.app),
            draw_order_ms: draw_order_ms(&mut self.app),
            skipped: None,
            case: self.case,
        }
    }
}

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
