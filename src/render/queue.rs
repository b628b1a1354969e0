//! Queue: one `Transparent2d` item per view for the whole batch.

use bevy::core_pipeline::core_2d::Transparent2d;
use bevy::math::FloatOrd;
use bevy::prelude::*;
use bevy::render::render_phase::{DrawFunctions, PhaseItemExtraIndex, ViewSortedRenderPhases};
use bevy::render::render_resource::{PipelineCache, SpecializedRenderPipelines};
use bevy::render::sync_world::MainEntity;
use bevy::render::view::{ExtractedView, Msaa};

use super::draw::DrawParticles;
use super::extract::ExtractedParticles;
use super::pipeline::{ParticlePipeline, ParticlePipelineKey};
use super::prepare::ParticleGpu;

/// The render-world entity the batch's phase items point at.
#[derive(Resource)]
pub struct ParticleBatchEntity(pub Entity);

/// `RenderStartup`: spawns the batch entity.
pub fn spawn_batch_entity(mut commands: Commands) {
    let e = commands.spawn_empty().id();
    commands.insert_resource(ParticleBatchEntity(e));
}

/// `Queue`: one item per view that has a 2D transparent phase.
#[allow(clippy::too_many_arguments)]
pub fn queue_particles(
    draw_functions: Res<DrawFunctions<Transparent2d>>,
    pipeline: Res<ParticlePipeline>,
    mut pipelines: ResMut<SpecializedRenderPipelines<ParticlePipeline>>,
    pipeline_cache: Res<PipelineCache>,
    gpu: Res<ParticleGpu>,
    extracted: Res<ExtractedParticles>,
    batch: Res<ParticleBatchEntity>,
    mut phases: ResMut<ViewSortedRenderPhases<Transparent2d>>,
    views: Query<(&ExtractedView, &Msaa)>,
) {
    if gpu.count == 0 || gpu.masks.is_none() {
        return;
    }
    let draw = draw_functions.read().id::<DrawParticles>();
    for (view, msaa) in &views {
        let Some(phase) = phases.get_mut(&view.retained_view_entity) else {
            continue;
        };
        let key = ParticlePipelineKey {
            format: view.target_format,
            samples: msaa.samples(),
        };
        let id = pipelines.specialize(&pipeline_cache, &pipeline, key);
        phase.add_transient(Transparent2d {
            sort_key: FloatOrd(extracted.z),
            entity: (batch.0, MainEntity::from(Entity::PLACEHOLDER)),
            pipeline: id,
            draw_function: draw,
            batch_range: 0..1,
            extracted_index: usize::MAX,
            extra_index: PhaseItemExtraIndex::None,
            indexed: false,
        });
    }
}
