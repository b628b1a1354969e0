//! The single-batch particle renderer (feature `render`): every particle of every system in one
//! instanced draw call per view.
//!
//! One private file per job: `extract` packs the pools, each in its own order in one
//! sequential pass (`pack`: 20 bytes a particle, the tick's state, beside a small per-system
//! table), straight into the upload's staging memory (`stage`), and only in a frame where
//! something drawn changed (a frame between ticks uploads only its lag), with the drawing order
//! beside it (`order`: each system in spawn order, kept between frames and made again only for
//! a pool whose indices changed); `prepare` keeps both in persistent storage buffers
//! (reallocated only when the total capacity grows; the order uploaded only when it changed),
//! writes the frame uniform and makes the bind groups; `queue` adds one `Transparent2d` item
//! per view; `draw` binds and issues `draw(0..3, range)` per draw group, the vertex shader
//! reading the particle of each slot through the order and drawing it back along its velocity
//! by the frame's lag; and `pipeline` holds the specialised pipeline. The masks (`textures`)
//! are one texture array, so the batch stays single whatever textures the systems use.
//!
//! Everything is set up in [`Plugin::finish`] and only when the app has a `RenderApp`, so an app
//! without a renderer (headless, tests) runs the simulation unchanged.

mod draw;
pub(crate) mod extract;
pub(crate) mod looks;
#[cfg(any(test, feature = "testing"))]
pub(crate) mod mirror;
mod order;
mod overlay;
mod pack;
mod stage;
pub use overlay::FieldOverlay;
pub mod images;
mod pipeline;
mod prepare;
mod queue;
pub(crate) mod textures;

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use bevy::camera::ScalingMode;
use bevy::core_pipeline::core_2d::Transparent2d;
use bevy::diagnostic::{Diagnostic, DiagnosticPath, Diagnostics, RegisterDiagnostic};
use bevy::prelude::*;
use bevy::render::render_phase::AddRenderCommand;
use bevy::render::render_resource::SpecializedRenderPipelines;
use bevy::render::{ExtractSchedule, Render, RenderApp, RenderSystems};

/// Particles drawn and particle draw calls issued, counted by the draw command in the render
/// world, and the CPU time of extraction and upload, readable from the main world (also
/// published as the [`DRAWS`], [`INSTANCES`], [`EXTRACT_MS`] and [`PREPARE_MS`] diagnostics).
#[derive(Resource, Clone, Default, Debug)]
pub struct ParticleRenderStats(Arc<RenderCounters>);

#[derive(Default, Debug)]
struct RenderCounters {
    draws: AtomicU64,
    instances: AtomicU64,
    last_draws: AtomicU64,
    last_instances: AtomicU64,
    frames: AtomicU64,
    /// Nanoseconds of the last frame's extraction and upload, and their sums since the start.
    last_extract_ns: AtomicU64,
    last_prepare_ns: AtomicU64,
    total_extract_ns: AtomicU64,
    total_prepare_ns: AtomicU64,
    /// Bytes of particle data the last frame uploaded, and instances it uploaded.
    last_upload_bytes: AtomicU64,
    last_upload_instances: AtomicU64,
}

/// A phase of the renderer's CPU side that [`ParticleRenderStats`] times.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RenderPhase {
    /// Copying the pools into instance data (the render world's `ExtractSchedule`).
    Extract,
    /// Uploading the instances to the GPU buffer (`PrepareResources`).
    Prepare,
}

impl ParticleRenderStats {
    /// Particle draw calls issued in the last rendered frame (one per view with particles).
    pub fn draws(&self) -> u64 {
        self.0.last_draws.load(Ordering::Relaxed)
    }

    /// Particles drawn in the last rendered frame (summed over views).
    pub fn instances(&self) -> u64 {
        self.0.last_instances.load(Ordering::Relaxed)
    }

    /// Frames the renderer has completed.
    pub fn frames(&self) -> u64 {
        self.0.frames.load(Ordering::Relaxed)
    }

    /// Milliseconds `phase` took in the last rendered frame.
    pub fn last_ms(&self, phase: RenderPhase) -> f64 {
        let (last, _) = self.phase(phase);
        last.load(Ordering::Relaxed) as f64 * 1e-6
    }

    /// Mean milliseconds a frame of `phase` since the renderer started.
    pub fn mean_ms(&self, phase: RenderPhase) -> f64 {
        let (_, total) = self.phase(phase);
        let frames = self.frames().max(1);
        total.load(Ordering::Relaxed) as f64 * 1e-6 / frames as f64
    }

    fn phase(&self, phase: RenderPhase) -> (&AtomicU64, &AtomicU64) {
        let c = &self.0;
        match phase {
            RenderPhase::Extract => (&c.last_extract_ns, &c.total_extract_ns),
            RenderPhase::Prepare => (&c.last_prepare_ns, &c.total_prepare_ns),
        }
    }

    /// Records that `phase` took `elapsed` this frame.
    pub(crate) fn record_phase(&self, phase: RenderPhase, elapsed: core::time::Duration) {
        let ns = elapsed.as_nanos().min(u64::MAX as u128) as u64;
        let (last, total) = self.phase(phase);
        last.store(ns, Ordering::Relaxed);
        total.fetch_add(ns, Ordering::Relaxed);
    }

    /// Bytes of particle data the last prepared frame wrote to the GPU (0 when it wrote none).
    pub fn last_upload_bytes(&self) -> u64 {
        self.0.last_upload_bytes.load(Ordering::Relaxed)
    }

    /// Particles the last prepared frame wrote to the GPU (drawn or not: a frame with no camera
    /// uploads them too).
    pub fn last_upload_instances(&self) -> u64 {
        self.0.last_upload_instances.load(Ordering::Relaxed)
    }

    /// Records this frame's upload.
    pub(crate) fn record_upload(&self, instances: u64, bytes: u64) {
        self.0.last_upload_bytes.store(bytes, Ordering::Relaxed);
        self.0
            .last_upload_instances
            .store(instances, Ordering::Relaxed);
    }

    pub(crate) fn record_draw(&self, instances: u32) {
        self.0.draws.fetch_add(1, Ordering::Relaxed);
        self.0
            .instances
            .fetch_add(instances as u64, Ordering::Relaxed);
    }

    /// Ends a frame: the counts so far become "last frame".
    pub(crate) fn end_frame(&self) {
        let c = &self.0;
        c.last_draws
            .store(c.draws.swap(0, Ordering::Relaxed), Ordering::Relaxed);
        c.last_instances
            .store(c.instances.swap(0, Ordering::Relaxed), Ordering::Relaxed);
        c.frames.fetch_add(1, Ordering::Relaxed);
    }
}

/// How the particles are drawn.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Resource)]
pub struct ParticleRenderSettings {
    /// The base z of the particles among other 2D items (sprites, meshes): each system is drawn
    /// at this plus its [`ParticleLayer`](crate::sim::ParticleLayer)'s z.
    pub z: f32,
    /// Draw each particle where it was `1 − overstep` of a tick ago, `overstep` being
    /// `Time<Fixed>::overstep_fraction()`: between its last two ticks' positions, so a 60 Hz
    /// simulation moves smoothly on a 144 Hz display (the picture is at most one tick behind
    /// the simulation). The position is taken back along the particle's velocity, which is the
    /// last tick's step for a particle moving freely and within `a·dt²/2` of it under a force
    /// (a fraction of a pixel at game speeds); it costs no memory. A particle is never drawn
    /// before its birth place. On by default when the simulation runs in `FixedUpdate`
    /// ([`IpsPlugin`](crate::IpsPlugin) turns it off for any other schedule, whose ticks are
    /// frames).
    pub interpolate: bool,
}

impl Default for ParticleRenderSettings {
    fn default() -> Self {
        Self {
            z: 0.0,
            interpolate: true,
        }
    }
}

impl ParticleRenderSettings {
    /// How far back in time, in seconds, this frame draws the particles: `(1 − overstep) · dt`
    /// with interpolation on, else 0. `fixed` is the simulation's clock.
    pub fn lag(&self, fixed: &Time<Fixed>) -> f32 {
        if !self.interpolate {
            return 0.0;
        }
        let dt = fixed.timestep().as_secs_f32();
        ((1.0 - fixed.overstep_fraction()) * dt).clamp(0.0, dt)
    }
}

/// A 2D camera that shows exactly `bounds` (the simulation world), letter-boxed to keep the
/// aspect, and keeps showing it when the window is resized (the seed program broke on resize).
pub fn world_camera(bounds: Rect) -> impl Bundle {
    (
        Camera2d,
        Projection::Orthographic(OrthographicProjection {
            scaling_mode: ScalingMode::AutoMin {
                min_width: bounds.width(),
                min_height: bounds.height(),
            },
            ..OrthographicProjection::default_2d()
        }),
        Transform::from_translation(bounds.center().extend(0.0)),
    )
}

/// The particle renderer. [`IpsPlugin`](crate::IpsPlugin) adds it when the `render` feature is
/// on; it does nothing in an app without a renderer.
#[derive(Default)]
pub struct IpsRenderPlugin;

impl Plugin for IpsRenderPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<ParticleRenderStats>()
            .init_resource::<ParticleRenderSettings>()
            .register_type::<ParticleRenderSettings>()
            .init_resource::<FieldOverlay>()
            .register_type::<FieldOverlay>()
            .register_diagnostic(Diagnostic::new(DRAWS))
            .register_diagnostic(Diagnostic::new(INSTANCES))
            .register_diagnostic(Diagnostic::new(EXTRACT_MS).with_suffix(" ms"))
            .register_diagnostic(Diagnostic::new(PREPARE_MS).with_suffix(" ms"))
            .add_systems(Last, publish_render_diagnostics);
    }

    fn finish(&self, app: &mut App) {
        if app.get_sub_app(RenderApp).is_none() {
            return;
        }
        let Some(mut shaders) = app.world_mut().get_resource_mut::<Assets<Shader>>() else {
            return;
        };
        let shader = shaders.add(Shader::from_wgsl(
            include_str!("particles.wgsl"),
            "bevy_ips/render/particles.wgsl",
        ));
        let overlay_shader = shaders.add(Shader::from_wgsl(
            include_str!("overlay/overlay.wgsl"),
            "bevy_ips/render/overlay.wgsl",
        ));
        let Some(mut image_assets) = app.world_mut().get_resource_mut::<Assets<Image>>() else {
            return;
        };
        let masks = image_assets.add(images::mask_array());
        let stats = app.world().resource::<ParticleRenderStats>().clone();
        app.insert_resource(prepare::ParticleMasks(masks.clone()))
            .init_resource::<images::ImageLayers>()
            .register_type::<images::ParticleImage>()
            .add_systems(PostUpdate, images::update_image_layers);
        overlay::setup(app, overlay_shader);
        let render_app = app.sub_app_mut(RenderApp);
        render_app
            .insert_resource(stats)
            .insert_resource(pipeline::ParticleShader(shader))
            .insert_resource(prepare::ParticleMasks(masks))
            .init_resource::<extract::ExtractedParticles>()
            .init_resource::<prepare::ParticleGpu>()
            .init_resource::<SpecializedRenderPipelines<pipeline::ParticlePipeline>>()
            .add_render_command::<Transparent2d, draw::DrawParticles>()
            .add_systems(
                bevy::render::RenderStartup,
                (
                    pipeline::init_particle_pipeline,
                    queue::spawn_batch_entities,
                ),
            )
            .add_systems(ExtractSchedule, extract::extract_particles)
            .add_systems(
                Render,
                (
                    prepare::prepare_particle_buffer.in_set(RenderSystems::PrepareResources),
                    prepare::prepare_particle_bind_groups.in_set(RenderSystems::PrepareBindGroups),
                    queue::queue_particles.in_set(RenderSystems::Queue),
                    end_frame.in_set(RenderSystems::Cleanup),
                ),
            );
    }
}

fn end_frame(stats: Res<ParticleRenderStats>) {
    stats.end_frame();
}

/// Particle draw calls in the last rendered frame, as a Bevy diagnostic.
pub const DRAWS: DiagnosticPath = DiagnosticPath::const_new("ips/render/draws");
/// Particles drawn in the last rendered frame, as a Bevy diagnostic.
pub const INSTANCES: DiagnosticPath = DiagnosticPath::const_new("ips/render/instances");

/// Milliseconds the last frame spent extracting the pools into instance data.
pub const EXTRACT_MS: DiagnosticPath = DiagnosticPath::const_new("ips/render/extract_ms");
/// Milliseconds the last frame spent uploading the instances.
pub const PREPARE_MS: DiagnosticPath = DiagnosticPath::const_new("ips/render/prepare_ms");

fn publish_render_diagnostics(stats: Res<ParticleRenderStats>, mut diagnostics: Diagnostics) {
    diagnostics.add_measurement(&DRAWS, || stats.draws() as f64);
    diagnostics.add_measurement(&INSTANCES, || stats.instances() as f64);
    diagnostics.add_measurement(&EXTRACT_MS, || stats.last_ms(RenderPhase::Extract));
    diagnostics.add_measurement(&PREPARE_MS, || stats.last_ms(RenderPhase::Prepare));
}
