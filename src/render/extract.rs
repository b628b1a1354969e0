//! Extract: the pools of every system, in draw order, into one instance array.

use bevy::camera::visibility::RenderLayers;
use bevy::prelude::*;
use bevy::render::Extract;

use bevy::ecs::change_detection::Tick;
use bevy::ecs::query::QueryData;
use bevy::ecs::system::SystemParam;

use super::images::{ImageLayers, ParticleImage};
use super::liquid::LiquidLayers;
use super::looks::{last_word, write_record};
pub use super::order::DrawOrderScratch;
use super::pack::{Curves, Look, fill_lives, fill_pool};
use super::settings::{ParticleRenderSettings, ParticleRenderStats, RenderPhase};
use super::stage::{Job, pack_jobs};
use super::world::{DrawGroup, ExtractedParticles, ParticleGpu, ParticleInstance};
use crate::math::Execution;
use crate::sim::{
    ColorOverLife, OpacityOverLife, ParticleBlend, ParticleLayer, ParticleLiquid, ParticlePool,
    ParticleRibbon, ParticleRotation, ParticleSystemRegistry, ParticleTexture, SizeOverLife,
};
use bevy::render::renderer::{RenderDevice, RenderQueue};
use wgpu_types::WriteOnly;

/// What the extraction reads of a system (with change ticks: a system none of whose parts
/// changed since the last frame needs no packing).
#[derive(QueryData)]
pub struct SystemLook {
    entity: Entity,
    pool: Ref<'static, ParticlePool>,
    texture: Ref<'static, ParticleTexture>,
    blend: Option<Ref<'static, ParticleBlend>>,
    color: Option<Ref<'static, ColorOverLife>>,
    opacity: Option<Ref<'static, OpacityOverLife>>,
    size: Option<Ref<'static, SizeOverLife>>,
    image: Option<Ref<'static, ParticleImage>>,
    rotation: Option<Ref<'static, ParticleRotation>>,
    layer: Option<Ref<'static, ParticleLayer>>,
    render_layers: Option<Ref<'static, RenderLayers>>,
    liquid: Option<Ref<'static, ParticleLiquid>>,
    ribbon: Option<Ref<'static, ParticleRibbon>>,
}

/// Copies every pool into [`ExtractedParticles`], with the curves over life, images and
/// rotation applied: systems by their layer's z (stable, so [`ParticleSystemRegistry`] order, which is
/// draw order, within a layer), one [`DrawGroup`] per run of systems with the same z, render
/// layers and blend state. Each pool is copied in its own order, one sequential pass; the
/// drawing order puts each system's particles in spawn order (oldest first,
/// [`ParticlePool::spawn_order_into`]), so the grid's re-sorting of the pools never changes
/// which overlapping particle is drawn on top, and it is recomputed only for pools whose
/// indices changed ([`DrawOrderScratch`]). When nothing drawn changed since the last frame
/// (a frame between ticks), nothing is packed or uploaded: only the new lag goes up.
pub fn extract_particles(
    main: MainWorld,
    stats: Res<ParticleRenderStats>,
    mut out: ResMut<ExtractedParticles>,
    mut draw: Local<DrawOrderScratch>,
    upload: GpuUpload,
) {
    let started = bevy::platform::time::Instant::now();
    let source = Source {
        registry: main.registry.as_deref(),
        settings: main.settings.as_deref(),
        fixed: main.fixed.as_deref(),
        images: main.images.as_deref(),
        liquids: main.liquids.as_deref(),
        systems: &main.systems,
    };
    let GpuUpload {
        device,
        queue,
        mut gpu,
    } = upload;
    let exec = Execution::of(main.exec.as_deref());
    let jobs = exec.scope(|| plan(&source, &mut out, &mut draw));
    // The particles go straight into the upload's staging memory when the buffer can take them
    // (else into `out.instances`, uploaded by the preparation).
    let size = gpu.stage(&device, (out.live, out.capacity));
    let globals = [
        change_tick(main.registry.as_ref().map(|r| r.last_changed())),
        change_tick(main.images.as_ref().map(|r| r.last_changed())),
        gpu.reallocations as u32,
        size.is_some() as u32,
    ];
    out.packed = draw.repack(&globals) && size.is_some();
    if out.packed {
        let buffer = gpu.instances.buffer();
        let mut view = size.and_then(|size| queue.write_buffer_with(buffer?, 0, size));
        out.staged = view.is_some();
        let staging = view.as_mut().map(|v| v.slice(..));
        exec.scope(|| write_instances(&jobs, &mut out, staging));
    }
    stats.record_phase(RenderPhase::Extract, started.elapsed());
}

/// The render world's side of the extraction's upload: the device, the queue and the buffers.
#[derive(SystemParam)]
pub struct GpuUpload<'w> {
    device: Res<'w, RenderDevice>,
    queue: Res<'w, RenderQueue>,
    gpu: ResMut<'w, ParticleGpu>,
}

/// What the extraction reads of the main world.
#[derive(SystemParam)]
pub struct MainWorld<'w, 's> {
    registry: Extract<'w, 's, Option<Res<'static, ParticleSystemRegistry>>>,
    settings: Extract<'w, 's, Option<Res<'static, ParticleRenderSettings>>>,
    fixed: Extract<'w, 's, Option<Res<'static, Time<Fixed>>>>,
    images: Extract<'w, 's, Option<Res<'static, ImageLayers>>>,
    liquids: Extract<'w, 's, Option<Res<'static, LiquidLayers>>>,
    systems: Extract<'w, 's, Query<'static, 'static, SystemLook>>,
    exec: Extract<'w, 's, Option<Res<'static, Execution>>>,
}

/// What the extraction reads, however it is reached (the render world's `Extract`, or a world
/// directly).
struct Source<'a, 'w, 's> {
    registry: Option<&'a ParticleSystemRegistry>,
    settings: Option<&'a ParticleRenderSettings>,
    fixed: Option<&'a Time<Fixed>>,
    images: Option<&'a ImageLayers>,
    liquids: Option<&'a LiquidLayers>,
    systems: &'a Query<'w, 's, SystemLook>,
}

/// The main world's parts, as [`extract_particles`] reads them.
#[cfg(any(test, feature = "testing"))]
type WorldParts = (
    Option<Res<'static, ParticleSystemRegistry>>,
    Option<Res<'static, ParticleRenderSettings>>,
    Option<Res<'static, Time<Fixed>>>,
    Option<Res<'static, ImageLayers>>,
    Query<'static, 'static, SystemLook>,
);

#[cfg(any(test, feature = "testing"))]
/// Runs the renderer's extraction on `world` itself, without a render app: the instances and
/// draws of this frame into `out`, exactly as the renderer's extract system makes them (the
/// same functions). For tests that every accepted effect can be drawn, and for measuring the
/// extraction without a window. `scratch` is kept between calls: a call after which nothing
/// drawn changed packs nothing ([`ExtractedParticles::packed`]) and leaves `out.instances`.
pub fn extract_particles_from(
    world: &mut World,
    out: &mut ExtractedParticles,
    scratch: &mut DrawOrderScratch,
) {
    let exec = Execution::of(world.get_resource::<Execution>());
    let mut state = bevy::ecs::system::SystemState::<WorldParts>::new(world);
    // Every part is optional or a query: the state is always valid for the world.
    let Ok((registry, settings, fixed, images, systems)) = state.get(world) else {
        return;
    };
    let globals = [
        change_tick(registry.as_ref().map(|r| r.last_changed())),
        change_tick(images.as_ref().map(|r| r.last_changed())),
        0,
        0,
    ];
    let source = Source {
        registry: registry.as_deref(),
        settings: settings.as_deref(),
        fixed: fixed.as_deref(),
        images: images.as_deref(),
        liquids: None,
        systems: &systems,
    };
    let jobs = exec.scope(|| plan(&source, out, scratch));
    out.packed = scratch.repack(&globals);
    out.staged = false;
    if out.packed {
        exec.scope(|| write_instances(&jobs, out, None));
    }
}

/// A change tick's value, or `u32::MAX` for a part that is absent.
fn change_tick(tick: Option<Tick>) -> u32 {
    tick.map_or(u32::MAX, |t| t.get())
}

/// Everything of the frame but the instances: the systems in drawing order (their jobs), the
/// draws, the drawing order, the counts and the lag, and each system's part of the frame's key
/// (what [`DrawOrderScratch::repack`] compares with the last frame's).
fn plan<'a>(
    main: &Source<'a, '_, '_>,
    out: &mut ExtractedParticles,
    draw: &mut DrawOrderScratch,
) -> Vec<Job<'a>> {
    let Source {
        registry,
        settings,
        fixed,
        images,
        liquids,
        systems,
    } = main;
    out.groups.clear();
    out.systems.clear();
    out.records.clear();
    (out.capacity, out.live) = (0, 0);
    let base = settings.as_ref().map_or(0.0, |s| s.z);
    out.lag = match (settings.as_ref(), fixed.as_ref()) {
        (Some(s), Some(f)) => s.lag(f),
        _ => 0.0,
    };
    draw.begin();
    let Some(registry) = registry.as_ref() else {
        out.order_changed = draw.finish(&mut out.order);
        return Vec::new();
    };
    by_layer(registry, systems, &mut draw.systems);
    let mut jobs = Vec::with_capacity(draw.systems.len());
    // Where the next ribbon system's chain words start (after the order).
    let mut chains = 0;
    for j in 0..draw.systems.len() {
        let (z, k) = draw.systems[j];
        let Ok(s) = systems.get(registry.entity(k)) else {
            continue;
        };
        let pool = Ref::into_inner(s.pool);
        let start = out.live;
        out.live += pool.len();
        // A liquid's slot (none before its offscreen layer exists: drawn as particles).
        let liquid = s
            .liquid
            .as_deref()
            .and_then(|l| Some((l, (*liquids)?.slot_of(z)?)));
        let slot = liquid.map_or(u32::MAX, |l| l.1 as u32);
        // A liquid is never drawn as ribbons.
        let ribbon = s.ribbon.as_deref().filter(|_| s.liquid.is_none());
        draw.add_system(
            s.entity,
            (pool, ribbon.is_some()),
            start as u32,
            &key_of(&s, slot),
        );
        let look = look_of(&s, images);
        let record = out.records.len() as u32;
        let bits = write_record(&look, &mut out.records);
        let spread = liquid.map(|(l, _)| l.spread);
        let (more, last) = last_word(ribbon, spread, pool.len() as u32, &mut chains);
        out.systems.push([start as u32, bits | more, record, last]);
        jobs.push(Job { pool, look });
        out.capacity += pool.capacity().max(pool.len());
        let blend = s.blend.as_deref().copied().unwrap_or_default();
        let group = DrawGroup {
            z: base + z,
            layers: s.render_layers.as_deref().cloned().unwrap_or_default(),
            multiply: blend == ParticleBlend::Multiply,
            liquid: liquid.map(|l| l.1),
            ribbon: ribbon.is_some(),
            range: start as u32..out.live as u32,
        };
        add_to_groups(&mut out.groups, group);
    }
    out.order_changed = draw.finish(&mut out.order);
    jobs
}

/// The drawn systems by their layer's z (stable: registry order within a layer), each as (z,
/// registry index), into `ordered`.
fn by_layer(
    registry: &ParticleSystemRegistry,
    systems: &Query<SystemLook>,
    ordered: &mut Vec<(f32, usize)>,
) {
    ordered.clear();
    for (k, entry) in registry.entries().iter().enumerate() {
        if let Ok(s) = systems.get(entry.entity) {
            ordered.push((s.layer.map_or(0.0, |l| l.z), k));
        }
    }
    ordered.sort_by(|a, b| a.0.total_cmp(&b.0));
}

/// A system's part of the frame's key: the last change of each of its parts (`u32::MAX` for
/// one it lacks) and its liquid slot.
fn key_of(s: &SystemLookItem, liquid_slot: u32) -> [u32; 13] {
    let t = |tick: Option<Tick>| change_tick(tick);
    [
        s.pool.last_changed().get(),
        s.texture.last_changed().get(),
        t(s.blend.map(|r| r.last_changed())),
        t(s.color.map(|r| r.last_changed())),
        t(s.opacity.map(|r| r.last_changed())),
        t(s.size.map(|r| r.last_changed())),
        t(s.image.map(|r| r.last_changed())),
        t(s.rotation.map(|r| r.last_changed())),
        t(s.layer.map(|r| r.last_changed())),
        t(s.render_layers.map(|r| r.last_changed())),
        t(s.liquid.map(|r| r.last_changed())),
        t(s.ribbon.map(|r| r.last_changed())),
        liquid_slot,
    ]
}

/// The jobs' instances into `staging` when given, else into `out.instances`; their life words
/// into `out.lives`.
fn write_instances(
    jobs: &[Job],
    out: &mut ExtractedParticles,
    staging: Option<WriteOnly<'_, [u8]>>,
) {
    write_lives(jobs, out);
    let Some(bytes) = staging else {
        // Sized once: a frame with as many particles as the last writes over the last's
        // instances (nothing cleared, nothing filled twice).
        out.instances.resize(out.live, ParticleInstance::default());
        let mut start = 0;
        for job in jobs {
            let end = start + job.pool.len();
            fill_pool(&mut out.instances[start..end], job.pool, &job.look);
            start = end;
        }
        return;
    };
    out.instances.clear();
    pack_jobs(jobs, bytes);
}

/// The life words of the particles of the jobs that have them ([`Look::has_life_words`]).
fn write_lives(jobs: &[Job], out: &mut ExtractedParticles) {
    out.lives.clear();
    out.life_ranges.clear();
    let mut start = 0u32;
    for job in jobs {
        let n = job.pool.len() as u32;
        if job.look.has_life_words() && n > 0 {
            let from = out.lives.len();
            out.lives.resize(from + n as usize, 0);
            fill_lives(&mut out.lives[from..], job.pool);
            out.life_ranges.push(start..start + n);
        }
        start += n;
    }
}

/// How a system is drawn: its mask, blend, image and its frame-0 layer, rotation and curves.
fn look_of<'a>(s: &SystemLookItem<'a, '_>, images: &Option<&'a ImageLayers>) -> Look<'a> {
    let blend = s.blend.as_deref().copied().unwrap_or_default();
    Look {
        mask: s.texture.layer(),
        additive: blend == ParticleBlend::Additive,
        image: s
            .image
            .map(Ref::into_inner)
            .and_then(|i| Some((i, images.as_ref()?.first_layer(i)?))),
        rotation: s.rotation.map(Ref::into_inner),
        // A curve broken by a direct write to its public stops is drawn as absent.
        curves: Curves {
            color: s.color.map(Ref::into_inner).filter(|c| c.is_valid()),
            opacity: s.opacity.map(Ref::into_inner).filter(|c| c.is_valid()),
            size: s.size.map(Ref::into_inner).filter(|c| c.is_valid()),
        },
    }
}

/// Extends the last group with `group`'s range when they share z, render layers and blend
/// state; otherwise starts a new one (none for an empty range).
fn add_to_groups(groups: &mut Vec<DrawGroup>, group: DrawGroup) {
    match groups.last_mut() {
        Some(g)
            if g.z == group.z
                && g.layers == group.layers
                && g.multiply == group.multiply
                && g.liquid == group.liquid
                && g.ribbon == group.ribbon =>
        {
            g.range.end = group.range.end
        }
        _ if group.range.is_empty() => {}
        _ => groups.push(group),
    }
}

impl ExtractedParticles {
    /// Whether a drawn system has life words, so that the frame needs the shader that reads
    /// them.
    pub(crate) fn has_life_words(&self) -> bool {
        self.systems
            .iter()
            .any(|entry| entry[1] & super::looks::LIFE_WORDS != 0)
    }
}
