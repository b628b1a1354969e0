//! Prepare: the instance buffer upload and the bind groups.

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_resource::{
    BindGroupEntries, BufferDescriptor, BufferUsages, PipelineCache,
};
use bevy::render::renderer::{RenderDevice, RenderQueue};
use bevy::render::texture::GpuImage;
use bevy::render::view::{ExtractedView, ViewUniforms};

use super::pipeline::ParticlePipeline;
use super::settings::{ParticleRenderStats, RenderPhase};
use super::world::{
    ExtractedParticles, ParticleGpu, ParticleInstance, ParticleMasks, ParticleViewBindGroup,
};

/// The frame uniform's size: the lag (f32 bits), the number of drawn systems, the number of
/// drawn slots and padding to 16 bytes (`vec4<u32>`).
const FRAME_BYTES: u64 = 16;

/// `PrepareResources`: uploads this frame's instances.
pub fn prepare_particle_buffer(
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
    mut extracted: ResMut<ExtractedParticles>,
    mut gpu: ResMut<ParticleGpu>,
    stats: Res<ParticleRenderStats>,
) {
    let started = bevy::platform::time::Instant::now();
    let (instances, bytes) = upload(&device, &queue, &mut extracted, &mut gpu);
    stats.record_upload(instances, bytes);
    stats.record_phase(RenderPhase::Prepare, started.elapsed());
}

/// The body of [`prepare_particle_buffer`]: the instances and bytes written.
fn upload(
    device: &RenderDevice,
    queue: &RenderQueue,
    extracted: &mut ExtractedParticles,
    gpu: &mut ParticleGpu,
) -> (u64, u64) {
    gpu.count = extracted.live as u32;
    core::mem::swap(&mut gpu.groups, &mut extracted.groups);
    let frame = gpu.frame.get_or_insert_with(|| {
        device.create_buffer(&BufferDescriptor {
            label: Some("ips_particle_frame"),
            size: FRAME_BYTES,
            usage: BufferUsages::UNIFORM | BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    });
    queue.write_buffer(frame, 0, bytemuck::bytes_of(&frame_words(extracted)));
    gpu.order_stale |= extracted.order_changed;
    if gpu.count == 0 {
        return (0, 0);
    }
    gpu.reserve(device, extracted.capacity.max(extracted.live));
    if extracted.packed && !extracted.staged {
        core::mem::swap(gpu.instances.values_mut(), &mut extracted.instances);
        gpu.instances.write_buffer(device, queue);
        core::mem::swap(gpu.instances.values_mut(), &mut extracted.instances);
    }
    let n = gpu.count as u64;
    let mut bytes = 0;
    if extracted.packed {
        bytes += n * core::mem::size_of::<ParticleInstance>() as u64;
        bytes += write_table(device, queue, extracted, gpu);
    }
    // The order, then the ribbons' chain words.
    if gpu.order_stale && extracted.order.len() >= gpu.count as usize {
        core::mem::swap(gpu.order.values_mut(), &mut extracted.order);
        gpu.order.write_buffer(device, queue);
        core::mem::swap(gpu.order.values_mut(), &mut extracted.order);
        gpu.order_stale = false;
        bytes += 4 * extracted.order.len() as u64;
    }
    (n, bytes)
}

/// The frame uniform: the lag's bits, the number of table entries, the number of drawn slots
/// (where the ribbons' chain words start in the order), padding.
fn frame_words(extracted: &ExtractedParticles) -> [u32; 4] {
    [
        extracted.lag.to_bits(),
        extracted.systems.len() as u32,
        extracted.live as u32,
        0,
    ]
}

/// Writes the per-system table (the entries, then the records) and the life words: the bytes
/// written.
fn write_table(
    device: &RenderDevice,
    queue: &RenderQueue,
    extracted: &mut ExtractedParticles,
    gpu: &mut ParticleGpu,
) -> u64 {
    let values = gpu.systems.values_mut();
    values.clear();
    values.extend(extracted.systems.iter().flatten());
    values.extend(&extracted.records);
    gpu.systems.write_buffer(device, queue);
    let mut bytes = 4 * gpu.systems.len() as u64;
    let Some(lives) = gpu.lives.buffer() else {
        return bytes;
    };
    let mut from = 0;
    for range in &extracted.life_ranges {
        let to = from + range.len();
        let data: &[u8] = bytemuck::cast_slice(&extracted.lives[from..to]);
        queue.write_buffer(lives, range.start as u64 * 4, data);
        bytes += data.len() as u64;
        from = to;
    }
    bytes
}

impl ParticleGpu {
    /// Sizes the buffers for `capacity` instances (at least one), reallocating only when that
    /// grows (a pool grew), so that they are made once for a game's pools.
    pub(super) fn reserve(&mut self, device: &RenderDevice, capacity: usize) {
        let want = capacity.max(1);
        if want > self.reserved {
            self.instances.reserve(want, device);
            self.order.reserve(want, device);
            self.lives.reserve(want, device);
            self.reserved = want;
            self.reallocations += 1;
            self.order_stale = true;
        }
    }
}

/// The device and the particle pipeline's bind group layouts, for making bind groups.
#[derive(SystemParam)]
pub(crate) struct BindGroupLayouts<'w> {
    device: Res<'w, RenderDevice>,
    pipeline_cache: Res<'w, PipelineCache>,
    pipeline: Res<'w, ParticlePipeline>,
}

/// Group 2 of the particle pipeline: the particle, order, per-system and life-word buffers and the
/// frame uniform, made again when a storage buffer is reallocated.
fn prepare_data_bind_group(layouts: &BindGroupLayouts, gpu: &mut ParticleGpu) {
    let (Some(instances), Some(order), Some(frame), Some(systems), Some(lives)) = (
        gpu.instances.buffer(),
        gpu.order.buffer(),
        gpu.frame.as_ref(),
        gpu.systems.buffer(),
        gpu.lives.buffer(),
    ) else {
        return;
    };
    let ids = [instances.id(), order.id(), systems.id(), lives.id()];
    if gpu.data_buffers == Some(ids) {
        return;
    }
    let layout = layouts
        .pipeline_cache
        .get_bind_group_layout(&layouts.pipeline.data_layout);
    let group = layouts.device.create_bind_group(
        "ips_particle_data",
        &layout,
        &BindGroupEntries::sequential((
            instances.as_entire_binding(),
            order.as_entire_binding(),
            frame.as_entire_binding(),
            systems.as_entire_binding(),
            lives.as_entire_binding(),
        )),
    );
    gpu.data = Some(group);
    gpu.data_buffers = Some(ids);
}

/// `PrepareBindGroups`: the view bind groups, the particle data's, and the masks bind group
/// once the texture exists.
pub fn prepare_particle_bind_groups(
    mut commands: Commands,
    layouts: BindGroupLayouts,
    view_uniforms: Res<ViewUniforms>,
    views: Query<Entity, With<ExtractedView>>,
    masks: Res<ParticleMasks>,
    images: Res<RenderAssets<GpuImage>>,
    mut gpu: ResMut<ParticleGpu>,
) {
    prepare_data_bind_group(&layouts, &mut gpu);
    let BindGroupLayouts {
        device,
        pipeline_cache,
        pipeline,
    } = layouts;
    if let Some(image) = images.get(&masks.0)
        && gpu.masks_view != Some(image.texture_view.id())
    {
        gpu.masks_view = Some(image.texture_view.id());
        gpu.masks = Some(device.create_bind_group(
            "ips_particle_masks",
            &pipeline_cache.get_bind_group_layout(&pipeline.masks_layout),
            &BindGroupEntries::sequential((&image.texture_view, &image.sampler)),
        ));
    }
    let Some(binding) = view_uniforms.uniforms.binding() else {
        return;
    };
    let layout = pipeline_cache.get_bind_group_layout(&pipeline.view_layout);
    for view in &views {
        let group = device.create_bind_group(
            "ips_particle_view",
            &layout,
            &BindGroupEntries::single(binding.clone()),
        );
        commands.entity(view).insert(ParticleViewBindGroup(group));
    }
}
