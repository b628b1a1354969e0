//! The overlay's GPU side: its pipeline, the field texture (remade only when the field's size
//! changes, written every frame the overlay is on), the phase item and the draw.

use bevy::core_pipeline::core_2d::Transparent2d;
use bevy::ecs::system::lifetimeless::SRes;
use bevy::ecs::system::{SystemParam, SystemParamItem};
use bevy::math::FloatOrd;
use bevy::prelude::*;
use bevy::render::render_phase::{
    DrawFunctions, PhaseItem, PhaseItemExtraIndex, RenderCommand, RenderCommandResult,
    SetItemPipeline, TrackedRenderPass, ViewSortedRenderPhases,
};
use bevy::render::render_resource::binding_types::{sampler, texture_2d, uniform_buffer};
use bevy::render::render_resource::{
    BindGroup, BindGroupEntries, BindGroupLayoutDescriptor, BindGroupLayoutEntries, Extent3d,
    FilterMode, PipelineCache, RenderPipelineDescriptor, Sampler, SamplerBindingType,
    SamplerDescriptor, ShaderStages, ShaderType, SpecializedRenderPipeline,
    SpecializedRenderPipelines, TexelCopyBufferLayout, Texture, TextureDescriptor,
    TextureDimension, TextureFormat, TextureSampleType, TextureUsages, TextureView,
    TextureViewDescriptor, UniformBuffer,
};
use bevy::render::renderer::{RenderDevice, RenderQueue};
use bevy::render::sync_world::MainEntity;
use bevy::render::view::{ExtractedView, Msaa};

use super::super::draw::SetParticleViewBindGroup;
use super::super::liquid::LiquidCamera;
use super::super::world::ExtractedParticles;
use super::ExtractedOverlay;

/// The overlay shader's handle.
#[derive(Resource, Clone)]
pub struct OverlayShader(pub Handle<Shader>);

/// What the overlay shader reads besides the texture.
#[derive(ShaderType, Clone, Copy, Default)]
pub struct OverlayUniform {
    /// The rectangle the field covers: min x, min y, max x, max y.
    rect: Vec4,
    /// The values drawn transparent and at full colour, then the opacity at the top.
    range_opacity: Vec4,
}

/// The overlay pipeline's layouts and shader.
#[derive(Resource, Clone)]
pub struct OverlayPipeline {
    view_layout: BindGroupLayoutDescriptor,
    field_layout: BindGroupLayoutDescriptor,
    shader: Handle<Shader>,
}

/// `RenderStartup`: the overlay's layouts.
pub fn init_overlay_pipeline(mut commands: Commands, shader: Res<OverlayShader>) {
    let field_layout = BindGroupLayoutDescriptor::new(
        "ips_overlay_field_layout",
        &BindGroupLayoutEntries::sequential(
            ShaderStages::VERTEX_FRAGMENT,
            (
                texture_2d(TextureSampleType::Float { filterable: true }),
                sampler(SamplerBindingType::Filtering),
                uniform_buffer::<OverlayUniform>(false),
            ),
        ),
    );
    commands.insert_resource(OverlayPipeline {
        view_layout: super::super::pipeline::view_layout(),
        field_layout,
        shader: shader.0.clone(),
    });
}

impl SpecializedRenderPipeline for OverlayPipeline {
    /// The view's colour format and sample count.
    type Key = (TextureFormat, u32);

    fn specialize(&self, key: Self::Key) -> RenderPipelineDescriptor {
        let layout = vec![self.view_layout.clone(), self.field_layout.clone()];
        super::super::pipeline::over_view_pipeline(
            "ips_overlay_pipeline",
            layout,
            &self.shader,
            key,
        )
    }
}

/// The field texture and the overlay's bind group.
#[derive(Resource, Default)]
pub struct OverlayGpu {
    texture: Option<(Texture, TextureView, UVec2)>,
    sampler: Option<Sampler>,
    uniform: UniformBuffer<OverlayUniform>,
    group: Option<BindGroup>,
}

/// `PrepareBindGroups`: writes this frame's field into the texture (remade when the field's
/// size changed) and its range into the uniform, and makes the bind group when there is none.
pub fn prepare_overlay(
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
    cache: Res<PipelineCache>,
    pipeline: Res<OverlayPipeline>,
    overlay: Res<ExtractedOverlay>,
    mut gpu: ResMut<OverlayGpu>,
) {
    if overlay.cells.is_empty() {
        return;
    }
    let size = UVec2::new(overlay.cols, overlay.rows);
    if gpu.texture.as_ref().is_none_or(|t| t.2 != size) {
        gpu.texture = Some(field_texture(&device, size));
        // The bind group names the old texture's view.
        gpu.group = None;
    }
    let sampler = gpu
        .sampler
        .get_or_insert_with(|| {
            device.create_sampler(&SamplerDescriptor {
                label: Some("ips_overlay_sampler"),
                mag_filter: FilterMode::Linear,
                min_filter: FilterMode::Linear,
                ..default()
            })
        })
        .clone();
    let Some((texture, view, _)) = &gpu.texture else {
        return;
    };
    queue.write_texture(
        texture.as_image_copy(),
        bytemuck::cast_slice(&overlay.cells),
        TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(size.x * 2),
            rows_per_image: Some(size.y),
        },
        Extent3d {
            width: size.x,
            height: size.y,
            depth_or_array_layers: 1,
        },
    );
    let view = view.clone();
    let r = overlay.rect;
    gpu.uniform.set(OverlayUniform {
        rect: Vec4::new(r.min.x, r.min.y, r.max.x, r.max.y),
        range_opacity: Vec4::new(overlay.range.0, overlay.range.1, overlay.opacity, 0.0),
    });
    gpu.uniform.write_buffer(&device, &queue);
    // The uniform buffer, once made, and the texture keep their places: one bind group serves
    // every frame until the texture is remade.
    if gpu.group.is_some() {
        return;
    }
    let Some(binding) = gpu.uniform.binding() else {
        return;
    };
    let group = device.create_bind_group(
        "ips_overlay_field",
        &cache.get_bind_group_layout(&pipeline.field_layout),
        &BindGroupEntries::sequential((&view, &sampler, binding)),
    );
    gpu.group = Some(group);
}

/// A half-float texture of `size` texels that the field is written into, and its view.
fn field_texture(device: &RenderDevice, size: UVec2) -> (Texture, TextureView, UVec2) {
    let texture = device.create_texture(&TextureDescriptor {
        label: Some("ips_overlay_field"),
        size: Extent3d {
            width: size.x,
            height: size.y,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: TextureDimension::D2,
        format: TextureFormat::R16Float,
        usage: TextureUsages::TEXTURE_BINDING | TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let view = texture.create_view(&TextureViewDescriptor::default());
    (texture, view, size)
}

/// The render-world entity the overlay's phase item points at.
#[derive(Resource)]
pub struct OverlayEntity(Entity);

/// Marks [`OverlayEntity`].
#[derive(Component)]
pub struct OverlayMarker;

/// `RenderStartup`: spawns the overlay's entity.
pub fn spawn_overlay_entity(mut commands: Commands) {
    let e = commands.spawn(OverlayMarker).id();
    commands.insert_resource(OverlayEntity(e));
}

/// How far the overlay sits from the particles' nearest draw in z: over every particle group
/// (or under every one) yet in front of (or behind) nothing else of the game's.
const OVERLAY_Z_GAP: f32 = 1.0e-3;

/// The overlay pipeline, its specialisations and the 2D draw functions.
#[derive(SystemParam)]
pub(crate) struct OverlayPipelines<'w> {
    draw_functions: Res<'w, DrawFunctions<Transparent2d>>,
    pipeline: Res<'w, OverlayPipeline>,
    specialized: ResMut<'w, SpecializedRenderPipelines<OverlayPipeline>>,
    cache: Res<'w, PipelineCache>,
}

/// `Queue`: one item per view with a 2D transparent phase, over or under the particles.
pub(crate) fn queue_overlay(
    overlay: Res<ExtractedOverlay>,
    particles: Res<ExtractedParticles>,
    entity: Res<OverlayEntity>,
    mut pipelines: OverlayPipelines,
    mut phases: ResMut<ViewSortedRenderPhases<Transparent2d>>,
    views: Query<(&ExtractedView, &Msaa), Without<LiquidCamera>>,
) {
    if overlay.cells.is_empty() {
        return;
    }
    // Next to the particles' own z range (0 with no particles drawn), not to 0: particles on
    // a layer in front of the game's sprites keep the overlay in front of them too.
    let zs = particles.groups.iter().map(|g| g.z);
    let z = if overlay.over_particles {
        zs.reduce(f32::max).unwrap_or(0.0) + OVERLAY_Z_GAP
    } else {
        zs.reduce(f32::min).unwrap_or(0.0) - OVERLAY_Z_GAP
    };
    let draw = pipelines.draw_functions.read().id::<DrawOverlay>();
    for (view, msaa) in &views {
        let Some(phase) = phases.get_mut(&view.retained_view_entity) else {
            continue;
        };
        let key = (view.target_format, msaa.samples());
        let p = &mut pipelines;
        let id = p.specialized.specialize(&p.cache, &p.pipeline, key);
        phase.add_transient(Transparent2d {
            sort_key: FloatOrd(z),
            entity: (entity.0, MainEntity::from(Entity::PLACEHOLDER)),
            pipeline: id,
            draw_function: draw,
            batch_range: 0..1,
            extracted_index: usize::MAX,
            extra_index: PhaseItemExtraIndex::None,
            indexed: false,
        });
    }
}

/// The overlay's draw: the view, the field, two triangles over the field's rectangle.
pub type DrawOverlay = (
    SetItemPipeline,
    SetParticleViewBindGroup<0>,
    DrawOverlayQuad<1>,
);

/// Binds the field and draws the quad.
pub struct DrawOverlayQuad<const I: usize>;

impl<P: PhaseItem, const I: usize> RenderCommand<P> for DrawOverlayQuad<I> {
    type Param = SRes<OverlayGpu>;
    type ViewQuery = ();
    type ItemQuery = ();

    fn render<'w>(
        _item: &P,
        _view: (),
        _entity: Option<()>,
        gpu: SystemParamItem<'w, '_, Self::Param>,
        pass: &mut TrackedRenderPass<'w>,
    ) -> RenderCommandResult {
        let Some(group) = gpu.into_inner().group.as_ref() else {
            return RenderCommandResult::Skip;
        };
        pass.set_bind_group(I, group, &[]);
        pass.draw(0..6, 0..1);
        RenderCommandResult::Success
    }
}
