//! `bench --render`: the renderer's CPU side, per frame, with no window. The app is a game's
//! (Bevy's default plugins with the renderer, no window and no camera), so each frame runs the
//! simulation tick and then the render world's own extract and prepare systems, the code the
//! windowed examples run: the pools into instances, and their upload to the GPU buffer
//! (`queue.write_buffer`). Nothing is drawn (no view), so the rows are the CPU's cost alone.
//!
//! Rows: the probabilistic soup at the bench's density (two systems of N each), with the median
//! over the timed frames of the tick, the extraction, the preparation (the upload), their sum
//! per particle, and the bytes uploaded per particle. The compute pool has every core (Bevy's
//! default keeps one for IO and one for async work).
//!
//! Beside each frame the bench times a plain memory copy of as many bytes as the frame uploaded
//! (`copy_from_slice` between two buffers, in halves on the compute pool's threads), so each row
//! also says what the extraction costs against a copy in the same minute of the same machine:
//! `copy_ns_per_particle` and `over_copy` (`ns_per_particle` / `copy_ns_per_particle`). On a
//! shared host whose speed moves between hours, that ratio is what holds.

use core::time::Duration;

use bevy::prelude::*;
use bevy::render::pipelined_rendering::PipelinedRenderingPlugin;
use bevy::time::TimeUpdateStrategy;
use bevy::window::ExitCondition;
use bevy_ips::DEFAULT_TIMESTEP;
use bevy_ips::effects::EffectSpec;
use bevy_ips::prelude::*;
use bevy_ips::render::{ParticleRenderStats, RenderPhase};
use bevy_ips::scenes::SceneParams;

use super::cases::soup_world_scale;
use super::runner::percentile;

/// Frames before timing (the pools fill, the GPU buffer is sized).
const WARM_FRAMES: usize = 10;

/// One size's measurement.
pub struct RenderRow {
    pub particles: usize,
    pub frames: usize,
    pub tick_ms: f64,
    pub extract_ms: f64,
    pub prepare_ms: f64,
    pub bytes_per_particle: f64,
    /// A plain copy of the uploaded bytes, ms (median, timed beside the frames).
    pub copy_ms: f64,
}

impl RenderRow {
    /// Extract + prepare (upload) per particle per frame.
    pub fn ns_per_particle(&self) -> f64 {
        (self.extract_ms + self.prepare_ms) * 1e6 / self.particles.max(1) as f64
    }

    /// The copy of the uploaded bytes, per particle.
    pub fn copy_ns_per_particle(&self) -> f64 {
        self.copy_ms * 1e6 / self.particles.max(1) as f64
    }

    /// The extraction and upload against the copy.
    pub fn over_copy(&self) -> f64 {
        self.ns_per_particle() / self.copy_ns_per_particle().max(1e-9)
    }

    /// A frame's CPU: tick + extract + prepare.
    pub fn frame_ms(&self) -> f64 {
        self.tick_ms + self.extract_ms + self.prepare_ms
    }

    pub fn json(&self) -> serde_json::Value {
        let r = |v: f64, d: f64| (v * d).round() / d;
        serde_json::json!({
            "case": "render",
            "scene": "soup2",
            "method": "probabilistic",
            "particles": self.particles,
            "frames": self.frames,
            "tick_ms": r(self.tick_ms, 1e3),
            "extract_ms": r(self.extract_ms, 1e3),
            "prepare_ms": r(self.prepare_ms, 1e3),
            "frame_ms": r(self.frame_ms(), 1e3),
            "ns_per_particle": r(self.ns_per_particle(), 1e2),
            "bytes_per_particle": r(self.bytes_per_particle, 1e2),
            "copy_ns_per_particle": r(self.copy_ns_per_particle(), 1e2),
            "over_copy": r(self.over_copy(), 1e2),
        })
    }
}

/// Measures each size and prints the rows (JSON lines with `--json`, else a table).
pub fn run(quick: bool, only_n: Option<usize>, as_json: bool) {
    let sizes: Vec<usize> = match (only_n, quick) {
        (Some(n), _) => vec![n],
        (None, true) => vec![10_000],
        (None, false) => vec![10_000, 100_000, 1_000_000],
    };
    let frames = if quick { 20 } else { 60 };
    let mut rows = Vec::new();
    for n in sizes {
        eprintln!("bench --render: 2 x {n} ...");
        let row = measure(n, frames);
        if as_json {
            println!("{}", row.json());
        }
        rows.push(row);
    }
    if !as_json {
        println!(
            "| particles | tick ms | extract ms | prepare ms | frame ms | ns/particle | bytes/particle | copy ns/particle | over copy |"
        );
        println!("|---|---|---|---|---|---|---|---|---|");
        for r in &rows {
            println!(
                "| {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.1} | {:.2} | {:.2} |",
                r.particles,
                r.tick_ms,
                r.extract_ms,
                r.prepare_ms,
                r.frame_ms(),
                r.ns_per_particle(),
                r.bytes_per_particle,
                r.copy_ns_per_particle(),
                r.over_copy()
            );
        }
    }
}

/// A game's app with the renderer and no window, the soup of 2 × `n` in it.
fn app(n: usize) -> App {
    let params = SceneParams {
        n,
        world_scale: soup_world_scale(n),
        ..default()
    };
    let scene = bevy_ips::scenes::scene("soup2", params).expect("the soup exists");
    app_with(scene, DetectionMethod::Probabilistic)
}

/// A game's app with the renderer and no window, `scene` in it, detecting by `method`.
pub(super) fn app_with(scene: EffectSpec, method: DetectionMethod) -> App {
    let config = scene.config(IpsConfig {
        seed: 1,
        method,
        ..default()
    });
    let window = WindowPlugin {
        primary_window: None,
        exit_condition: ExitCondition::DontExit,
        close_when_requested: false,
        ..default()
    };
    // Bevy's default leaves the compute pool the cores after one IO and one async thread (one
    // thread on two cores); a game that simulates and extracts gives it every core, as the
    // simulation bench does.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut pools = bevy::app::TaskPoolOptions::default();
    pools.compute.min_threads = cores;
    pools.compute.max_threads = cores;
    // One frame runs the tick, then the render world, in turn (no pipelining), so the phases of
    // one frame are timed apart.
    let plugins = DefaultPlugins
        .set(window)
        .set(bevy::app::TaskPoolPlugin {
            task_pool_options: pools,
        })
        .disable::<PipelinedRenderingPlugin>();
    #[cfg(feature = "winit")]
    let plugins = plugins.disable::<bevy::winit::WinitPlugin>();
    let mut app = App::new();
    app.add_plugins(plugins)
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
            DEFAULT_TIMESTEP,
        )))
        .insert_resource(Time::<Fixed>::from_seconds(DEFAULT_TIMESTEP))
        .add_plugins(IpsPlugin::default().with_config(config));
    app.finish();
    app.cleanup();
    scene.spawn_in(app.world_mut());
    app
}

/// One frame, then a wait for the GPU to finish it. Without a GPU the device is a software one
/// (llvmpipe) whose copy of the upload into the particle buffer runs on the same cores, where
/// it would overlap the next frame's tick and extraction; with a real GPU it is the GPU's own
/// transfer. Waiting keeps the rows the CPU cost of the crate's code.
pub(super) fn frame(app: &mut App) {
    app.update();
    let device = app
        .sub_app(bevy::render::RenderApp)
        .world()
        .resource::<bevy::render::renderer::RenderDevice>();
    let wait = bevy::render::render_resource::PollType::Wait {
        submission_index: None,
        timeout: None,
    };
    if let Err(e) = device.poll(wait) {
        eprintln!("bench --render: waiting for the GPU failed: {e}");
    }
}

/// The medians over `frames` frames of 2 × `n`.
fn measure(n: usize, frames: usize) -> RenderRow {
    let mut app = app(n);
    for _ in 0..WARM_FRAMES {
        frame(&mut app);
    }
    let stats = app.world().resource::<ParticleRenderStats>().clone();
    let (mut tick, mut extract, mut prepare, mut bytes) = (vec![], vec![], vec![], vec![]);
    let mut copy = ReferenceCopy::default();
    let mut copies = vec![];
    let mut particles = 0;
    for _ in 0..frames {
        frame(&mut app);
        copies.push(copy.time(stats.last_upload_bytes() as usize));
        tick.push(app.world().resource::<IpsStats>().tick_ms());
        extract.push(stats.last_ms(RenderPhase::Extract));
        prepare.push(stats.last_ms(RenderPhase::Prepare));
        let uploaded = stats.last_upload_instances().max(1);
        particles = particles.max(stats.last_upload_instances() as usize);
        bytes.push(stats.last_upload_bytes() as f64 / uploaded as f64);
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        percentile(&v, 0.5)
    };
    RenderRow {
        particles,
        frames,
        tick_ms: median(tick),
        extract_ms: median(extract),
        prepare_ms: median(prepare),
        bytes_per_particle: median(bytes),
        copy_ms: median(copies),
    }
}

/// Two buffers for the reference copy, kept between frames.
#[derive(Default)]
pub(super) struct ReferenceCopy {
    from: Vec<u8>,
    to: Vec<u8>,
}

impl ReferenceCopy {
    /// Copies `bytes` bytes from one buffer to the other, split over the compute pool's threads
    /// as the extraction is: ms.
    pub(super) fn time(&mut self, bytes: usize) -> f64 {
        if self.from.len() != bytes {
            self.from = (0..bytes).map(|i| i as u8).collect();
            self.to = vec![0; bytes];
        }
        let pool = bevy::tasks::ComputeTaskPool::get();
        let piece = bytes.div_ceil(pool.thread_num().max(1)).max(1);
        let started = std::time::Instant::now();
        pool.scope(|scope| {
            for (to, from) in self.to.chunks_mut(piece).zip(self.from.chunks(piece)) {
                scope.spawn(async move { to.copy_from_slice(from) });
            }
        });
        let ms = started.elapsed().as_secs_f64() * 1e3;
        std::hint::black_box(&self.to);
        ms
    }
}
