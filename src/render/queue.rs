//! Queue: one `Transparent2d` item per view and draw group (one in all when every system shares
//! a layer).

use bevy::camera::visibility::RenderLayers;
use bevy::core_pipeline::core_2d::Transparent2d;
use bevy::ecs::system::SystemParam;
use bevy::math::FloatOrd;
use bevy::prelude::*;
use bevy::render::render_phase::{DrawFunctions, PhaseItemExtraIndex, ViewSortedRenderPhases};
use bevy::render::render_resource::{PipelineCache, SpecializedRenderPipelines};
use bevy::render::sync_world::MainEntity;
use bevy::render::view::{ExtractedView, Msaa};

use super::draw::DrawParticles;
use super::liquid::LiquidCamera;
use super::pipeline::{ParticlePipeline, ParticlePipelineKey};
use super::world::ParticleGpu;
use super::world::{ExtractedParticles, GroupIndex, MAX_GROUPS, ParticleBatchEntities};

/// `RenderStartup`: spawns the group entities.
pub fn spawn_batch_entities(mut commands: Commands) {
    let entities = (0..MAX_GROUPS)
        .map(|k| commands.spawn(GroupIndex(k)).id())
        .collect();
    commands.insert_resource(ParticleBatchEntities(entities));
}

/// The particle pipeline, its specialisations and the 2D draw functions.
#[derive(SystemParam)]
pub(crate) struct ParticlePipelines<'w> {
    draw_functions: Res<'w, DrawFunctions<Transparent2d>>,
    pipeline: Res<'w, ParticlePipeline>,
    specialized: ResMut<'w, SpecializedRenderPipelines<ParticlePipeline>>,
    pipeline_cache: Res<'w, PipelineCache>,
}

impl ParticlePipelines<'_> {
    /// The pipeline for `key`, specialised once.
    fn specialize(
        &mut self,
        key: ParticlePipelineKey,
    ) -> bevy::render::render_resource::CachedRenderPipelineId {
        let (cache, pipeline) = (&self.pipeline_cache, &self.pipeline);
        self.specialized.specialize(cache, pipeline, key)
    }
}

/// `Queue`: one item per view that has a 2D transparent phase.
pub fn queue_particles(
    mut pipelines: ParticlePipelines,
    gpu: Res<ParticleGpu>,
    extracted: Res<ExtractedParticles>,
    batch: Res<ParticleBatchEntities>,
    mut phases: ResMut<ViewSortedRenderPhases<Transparent2d>>,
    views: Query<(
        &ExtractedView,
        &Msaa,
        Option<&RenderLayers>,
        Option<&LiquidCamera>,
    )>,
) {
    if extracted.live == 0 || gpu.masks.is_none() {
        return;
    }
    let draw = pipelines.draw_functions.read().id::<DrawParticles>();
    let seen_by_default = RenderLayers::default();
    for (view, msaa, view_layers, liquid) in &views {
        let Some(phase) = phases.get_mut(&view.retained_view_entity) else {
            continue;
        };
        let mut key = ParticlePipelineKey {
            format: view.target_format,
            samples: msaa.samples(),
            multiply: false,
            life_words: false,
            liquid: liquid.is_some(),
            ribbon: false,
        };
        // Both shaders are specialised from the first frame, so that a system with life words
        // spawned later is drawn at once, not after its pipeline compiles.
        let plain = pipelines.specialize(key);
        key.life_words = true;
        let with_life = pipelines.specialize(key);
        key.life_words = extracted.has_life_words();
        let premultiplied = if key.life_words { with_life } else { plain };
        let view_layers = view_layers.unwrap_or(&seen_by_default);
        // This frame's groups: `Queue` runs before `Prepare` moves them to the GPU side.
        for (k, group) in extracted.groups.iter().enumerate().take(MAX_GROUPS) {
            // A liquid group is drawn only by its layer's offscreen camera, which draws
            // nothing else.
            let seen = match liquid {
                Some(c) => group.liquid == Some(c.slot),
                None => group.liquid.is_none() && group.layers.intersects(view_layers),
            };
            if !seen {
                continue;
            }
            // The plain groups' pipeline, or the one for the group's blend and ribbons (each
            // specialised once).
            let pipeline = match (group.multiply, group.ribbon) {
                (false, false) => premultiplied,
                (multiply, ribbon) => pipelines.specialize(ParticlePipelineKey {
                    multiply,
                    ribbon,
                    ..key
                }),
            };
            phase.add_transient(Transparent2d {
                sort_key: FloatOrd(group.z),
                entity: (batch.0[k], MainEntity::from(Entity::PLACEHOLDER)),
                pipeline,
                draw_function: draw,
                batch_range: 0..1,
                extracted_index: usize::MAX,
                extra_index: PhaseItemExtraIndex::None,
                indexed: false,
            });
        }
    }
}
