//! Draw: bind the view, the masks and the particle data, then one instanced draw per draw
//! group.

use core::marker::PhantomData;

use bevy::ecs::query::ROQueryItem;
use bevy::ecs::system::SystemParamItem;
use bevy::ecs::system::lifetimeless::{Read, SRes};
use bevy::render::render_phase::{
    PhaseItem, RenderCommand, RenderCommandResult, SetItemPipeline, TrackedRenderPass,
};
use bevy::render::render_resource::BindGroup;
use bevy::render::view::ViewUniformOffset;

use super::settings::ParticleRenderStats;
use super::world::{GroupIndex, MAX_GROUPS, ParticleGpu, ParticleViewBindGroup};

/// The draw function of the batch.
pub type DrawParticles = (
    SetItemPipeline,
    SetParticleViewBindGroup<0>,
    SetParticleGpuBindGroup<1, Masks>,
    SetParticleGpuBindGroup<2, ParticleData>,
    DrawParticleBatch,
);

/// Binds the view uniform.
pub struct SetParticleViewBindGroup<const I: usize>;

impl<P: PhaseItem, const I: usize> RenderCommand<P> for SetParticleViewBindGroup<I> {
    type Param = ();
    type ViewQuery = (Read<ViewUniformOffset>, Read<ParticleViewBindGroup>);
    type ItemQuery = ();

    fn render<'w>(
        _item: &P,
        (offset, group): ROQueryItem<'w, '_, Self::ViewQuery>,
        _entity: Option<()>,
        _param: SystemParamItem<'w, '_, Self::Param>,
        pass: &mut TrackedRenderPass<'w>,
    ) -> RenderCommandResult {
        pass.set_bind_group(I, &group.0, &[offset.offset]);
        RenderCommandResult::Success
    }
}

/// One of [`ParticleGpu`]'s own bind groups, for [`SetParticleGpuBindGroup`].
pub trait ParticleGpuGroup: Send + Sync + 'static {
    /// The group, once it is made.
    fn group(gpu: &ParticleGpu) -> Option<&BindGroup>;
}

/// The mask array and its sampler.
pub struct Masks;

impl ParticleGpuGroup for Masks {
    fn group(gpu: &ParticleGpu) -> Option<&BindGroup> {
        gpu.masks.as_ref()
    }
}

/// The particles and the drawing order.
pub struct ParticleData;

impl ParticleGpuGroup for ParticleData {
    fn group(gpu: &ParticleGpu) -> Option<&BindGroup> {
        gpu.data.as_ref()
    }
}

/// Binds [`ParticleGpu`]'s group `G` at index `I` (skips the draw until it is made).
pub struct SetParticleGpuBindGroup<const I: usize, G>(PhantomData<G>);

impl<P: PhaseItem, const I: usize, G: ParticleGpuGroup> RenderCommand<P>
    for SetParticleGpuBindGroup<I, G>
{
    type Param = SRes<ParticleGpu>;
    type ViewQuery = ();
    type ItemQuery = ();

    fn render<'w>(
        _item: &P,
        _view: (),
        _entity: Option<()>,
        gpu: SystemParamItem<'w, '_, Self::Param>,
        pass: &mut TrackedRenderPass<'w>,
    ) -> RenderCommandResult {
        let Some(group) = G::group(gpu.into_inner()) else {
            return RenderCommandResult::Skip;
        };
        pass.set_bind_group(I, group, &[]);
        RenderCommandResult::Success
    }
}

/// Issues one draw group's instanced draw: 3 vertices (one triangle) per particle, one
/// instance per particle of the group (the last group also takes any past
/// [`MAX_GROUPS`](super::queue::MAX_GROUPS)).
pub struct DrawParticleBatch;

impl<P: PhaseItem> RenderCommand<P> for DrawParticleBatch {
    type Param = (SRes<ParticleGpu>, SRes<ParticleRenderStats>);
    type ViewQuery = ();
    type ItemQuery = Read<GroupIndex>;

    fn render<'w>(
        _item: &P,
        _view: (),
        group: Option<&'w GroupIndex>,
        (gpu, stats): SystemParamItem<'w, '_, Self::Param>,
        pass: &mut TrackedRenderPass<'w>,
    ) -> RenderCommandResult {
        let gpu = gpu.into_inner();
        let (Some(_), Some(&GroupIndex(k))) = (gpu.data.as_ref(), group) else {
            return RenderCommandResult::Skip;
        };
        let Some(g) = gpu.groups.get(k) else {
            return RenderCommandResult::Skip;
        };
        let end = if k + 1 == MAX_GROUPS {
            gpu.count
        } else {
            g.range.end.min(gpu.count)
        };
        if g.range.start >= end {
            return RenderCommandResult::Skip;
        }
        // A ribbon's segment is two triangles.
        let vertices = if g.ribbon { 0..6 } else { 0..3 };
        pass.draw(vertices, g.range.start..end);
        stats.record_draw(end - g.range.start);
        RenderCommandResult::Success
    }
}
