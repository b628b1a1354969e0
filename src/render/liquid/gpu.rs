//! The liquid look's surface pass: per liquid layer and game view, one full-screen triangle
//! that reads the layer's summed disks and draws where the sum reaches the threshold.

use bevy::core_pipeline::core_2d::Transparent2d;
use bevy::ecs::system::lifetimeless::{Read, SRes};
use bevy::ecs::system::{SystemParam, SystemParamItem};
use bevy::math::FloatOrd;
use bevy::prelude::*;
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_phase::{
    DrawFunctions, PhaseItem, PhaseItemExtraIndex, RenderCommand, RenderCommandResult,
    SetItemPipeline, TrackedRenderPass, ViewSortedRenderPhases,
};
use bevy::render::render_resource::binding_types::{sampler, texture_2d, uniform_buffer};
use bevy::render::render_resource::{
    BindGroup, BindGroupEntries, BindGroupLayoutDescriptor, BindGroupLayoutEntries, FilterMode,
    PipelineCache, RenderPipelineDescriptor, Sampler, SamplerBindingType, SamplerDescriptor,
    ShaderStages, SpecializedRenderPipeline, SpecializedRenderPipelines, TextureFormat,
    TextureSampleType, UniformBuffer,
};
use bevy::render::renderer::{RenderDevice, RenderQueue};
use bevy::render::sync_world::MainEntity;
use bevy::render::texture::GpuImage;
use bevy::render::view::{ExtractedView, Msaa};

use super::super::draw::SetParticleViewBindGroup;
use super::{LiquidCamera, MAX_LIQUID_LAYERS};

/// The surface shader's handle.
#[derive(Resource, Clone)]
pub struct LiquidShader(pub Handle<Shader>);

/// This frame's liquid layers: z (with the base z), threshold, the image of summed disks.
#[derive(Resource, Default)]
pub struct ExtractedLiquids(pub Vec<(f32, f32, AssetId<Image>)>);

/// The surface pipeline's layouts and shader.
#[derive(Resource, Clone)]
pub struct LiquidPipeline {
    view_layout: BindGroupLayoutDescriptor,
    sum_layout: BindGroupLayoutDescriptor,
    shader: Handle<Shader>,
}

/// `RenderStartup`: the surface pass's layouts.
pub fn init_liquid_pipeline(mut commands: Commands, shader: Res<LiquidShader>) {
    let sum_layout = BindGroupLayoutDescriptor::new(
        "ips_liquid_sum_layout",
        &BindGroupLayoutEntries::sequential(
            ShaderStages::FRAGMENT,
            (
                texture_2d(TextureSampleType::Float { filterable: true }),
                sampler(SamplerBindingType::Filtering),
                uniform_buffer::<Vec4>(false),
            ),
        ),
    );
    commands.insert_resource(LiquidPipeline {
        view_layout: super::super::pipeline::view_layout(),
        sum_layout,
        shader: shader.0.clone(),
    });
}

impl SpecializedRenderPipeline for LiquidPipeline {
    /// The view's colour format and sample count.
    type Key = (TextureFormat, u32);

    fn specialize(&self, key: Self::Key) -> RenderPipelineDescriptor {
        let layout = vec![self.view_layout.clone(), self.sum_layout.clone()];
        super::super::pipeline::over_view_pipeline("ips_liquid_pipeline", layout, &self.shader, key)
    }
}

/// One layer's uniform (threshold in x) and bind group, made again when its image changes.
#[derive(Default)]
struct LayerGpu {
    uniform: UniformBuffer<Vec4>,
    group: Option<(BindGroup, bevy::render::render_resource::TextureViewId)>,
}

/// The layers' GPU side.
#[derive(Resource, Default)]
pub struct LiquidGpu {
    layers: Vec<LayerGpu>,
    sampler: Option<Sampler>,
}

/// `PrepareBindGroups`: each layer's threshold, and its bind group over its image's view.
pub fn prepare_liquids(
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
    cache: Res<PipelineCache>,
    pipeline: Res<LiquidPipeline>,
    liquids: Res<ExtractedLiquids>,
    images: Res<RenderAssets<GpuImage>>,
    mut gpu: ResMut<LiquidGpu>,
) {
    let gpu = &mut *gpu;
    gpu.layers.resize_with(liquids.0.len(), LayerGpu::default);
    let sampler = gpu.sampler.get_or_insert_with(|| {
        device.create_sampler(&SamplerDescriptor {
            label: Some("ips_liquid_sampler"),
            mag_filter: FilterMode::Linear,
            min_filter: FilterMode::Linear,
            ..default()
        })
    });
    for (layer, &(_, threshold, image)) in gpu.layers.iter_mut().zip(&liquids.0) {
        layer.uniform.set(Vec4::new(threshold, 0.0, 0.0, 0.0));
        layer.uniform.write_buffer(&device, &queue);
        let Some(view) = images.get(image).map(|i| &i.texture_view) else {
            layer.group = None;
            continue;
        };
        if layer.group.as_ref().is_some_and(|g| g.1 == view.id()) {
            continue;
        }
        let Some(binding) = layer.uniform.binding() else {
            continue;
        };
        let group = device.create_bind_group(
            "ips_liquid_sum",
            &cache.get_bind_group_layout(&pipeline.sum_layout),
            &BindGroupEntries::sequential((view, &*sampler, binding)),
        );
        layer.group = Some((group, view.id()));
    }
}

/// The render-world entities the layers' phase items point at.
#[derive(Resource)]
pub struct LiquidEntities(Vec<Entity>);

/// Which layer a surface item draws.
#[derive(Component, Clone, Copy)]
pub struct LiquidSlot(usize);

/// `RenderStartup`: one entity per possible layer.
pub fn spawn_liquid_entities(mut commands: Commands) {
    let entities = (0..MAX_LIQUID_LAYERS)
        .map(|k| commands.spawn(LiquidSlot(k)).id())
        .collect();
    commands.insert_resource(LiquidEntities(entities));
}

/// The surface pipeline, its specialisations and the 2D draw functions.
#[derive(SystemParam)]
pub(crate) struct LiquidPipelines<'w> {
    draw_functions: Res<'w, DrawFunctions<Transparent2d>>,
    pipeline: Res<'w, LiquidPipeline>,
    specialized: ResMut<'w, SpecializedRenderPipelines<LiquidPipeline>>,
    cache: Res<'w, PipelineCache>,
}

/// `Queue`: in each of the game's views, one item per liquid layer at its z.
pub(crate) fn queue_liquids(
    liquids: Res<ExtractedLiquids>,
    entities: Res<LiquidEntities>,
    mut pipelines: LiquidPipelines,
    mut phases: ResMut<ViewSortedRenderPhases<Transparent2d>>,
    views: Query<(&ExtractedView, &Msaa), Without<LiquidCamera>>,
) {
    if liquids.0.is_empty() {
        return;
    }
    let draw = pipelines.draw_functions.read().id::<DrawLiquid>();
    for (view, msaa) in &views {
        let Some(phase) = phases.get_mut(&view.retained_view_entity) else {
            continue;
        };
        let key = (view.target_format, msaa.samples());
        let p = &mut pipelines;
        let id = p.specialized.specialize(&p.cache, &p.pipeline, key);
        for (k, &(z, _, _)) in liquids.0.iter().enumerate() {
            phase.add_transient(Transparent2d {
                sort_key: FloatOrd(z),
                entity: (entities.0[k], MainEntity::from(Entity::PLACEHOLDER)),
                pipeline: id,
                draw_function: draw,
                batch_range: 0..1,
                extracted_index: usize::MAX,
                extra_index: PhaseItemExtraIndex::None,
                indexed: false,
            });
        }
    }
}

/// The surface's draw: the view, the layer's sum, one full-screen triangle.
pub type DrawLiquid = (
    SetItemPipeline,
    SetParticleViewBindGroup<0>,
    DrawLiquidSurface<1>,
);

/// Binds the layer's sum and draws the triangle.
pub struct DrawLiquidSurface<const I: usize>;

impl<P: PhaseItem, const I: usize> RenderCommand<P> for DrawLiquidSurface<I> {
    type Param = SRes<LiquidGpu>;
    type ViewQuery = ();
    type ItemQuery = Read<LiquidSlot>;

    fn render<'w>(
        _item: &P,
        _view: (),
        slot: Option<&'w LiquidSlot>,
        gpu: SystemParamItem<'w, '_, Self::Param>,
        pass: &mut TrackedRenderPass<'w>,
    ) -> RenderCommandResult {
        let gpu = gpu.into_inner();
        let Some((group, _)) = slot.and_then(|s| gpu.layers.get(s.0)?.group.as_ref()) else {
            return RenderCommandResult::Skip;
        };
        pass.set_bind_group(I, group, &[]);
        pass.draw(0..3, 0..1);
        RenderCommandResult::Success
    }
}
