//! The single-batch particle renderer (feature `render`): every particle of every system in one
//! instanced draw call per view.
//!
//! The render world's types are in `world` (what extraction makes and preparation keeps on the
//! GPU) and the main world's side in `settings`; every phase imports them and they import no
//! phase, so the files import one way (a test keeps it so). One private file per job:
//! `extract` packs the pools, each in its own order in one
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
mod liquid;
pub(crate) mod looks;
#[cfg(any(test, feature = "testing"))]
pub(crate) mod mirror;
mod order;
mod overlay;
mod pack;
mod stage;
pub use liquid::{LiquidCamera, MAX_LIQUID_LAYERS};
pub use overlay::FieldOverlay;
pub mod images;
mod pipeline;
mod prepare;
mod queue;
mod settings;
pub(crate) mod textures;
pub(crate) mod world;

pub use settings::{ParticleRenderSettings, ParticleRenderStats, RenderPhase};

use bevy::camera::ScalingMode;
use bevy::core_pipeline::core_2d::Transparent2d;
use bevy::diagnostic::{Diagnostic, DiagnosticPath, Diagnostics, RegisterDiagnostic};
use bevy::prelude::*;
use bevy::render::render_phase::AddRenderCommand;
use bevy::render::render_resource::SpecializedRenderPipelines;
use bevy::render::{ExtractSchedule, Render, RenderApp, RenderSystems};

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
        // The eases, a library the particle shader imports (`bevy_ips::ease`), kept loaded.
        let eases = shaders.add(Shader::from_wgsl(
            include_str!("ease.wgsl"),
            "bevy_ips/render/ease.wgsl",
        ));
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
        app.insert_resource(EaseShader(eases))
            .insert_resource(world::ParticleMasks(masks.clone()))
            .init_resource::<images::ImageLayers>()
            .register_type::<images::ParticleImage>()
            .add_systems(PostUpdate, images::update_image_layers);
        overlay::setup(app, overlay_shader);
        let liquid_shader =
            app.world_mut()
                .resource_mut::<Assets<Shader>>()
                .add(Shader::from_wgsl(
                    include_str!("liquid/liquid.wgsl"),
                    "bevy_ips/render/liquid.wgsl",
                ));
        liquid::setup(app, liquid_shader);
        let render_app = app.sub_app_mut(RenderApp);
        render_app
            .insert_resource(stats)
            .insert_resource(pipeline::ParticleShader(shader))
            .insert_resource(world::ParticleMasks(masks))
            .init_resource::<world::ExtractedParticles>()
            .init_resource::<world::ParticleGpu>()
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

/// The eases' shader library (`bevy_ips::ease`), held so that it stays loaded for the shaders
/// that import it (the particles', a game's own).
#[derive(Resource)]
pub struct EaseShader(pub Handle<Shader>);
