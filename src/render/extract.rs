//! Extract: the pools of every system, in draw order, into one instance array.

use bevy::camera::visibility::RenderLayers;
use bevy::prelude::*;
use bevy::render::Extract;

use bevy::ecs::query::QueryData;
use bevy::ecs::system::SystemParam;

use super::ParticleRenderSettings;
use super::images::{ImageLayers, ParticleImage};
pub use super::order::DrawOrderScratch;
pub use super::pack::ParticleInstance;
use super::pack::{Curves, Look, fill_pool};
use super::prepare::ParticleGpu;
use super::stage::{Job, pack_jobs};
use crate::math::Execution;
use crate::sim::{
    ColorOverLife, OpacityOverLife, ParticleBlend, ParticleLayer, ParticlePool, ParticleRotation,
    ParticleSystemRegistry, ParticleTexture, SizeOverLife,
};
use bevy::render::renderer::{RenderDevice, RenderQueue};
use wgpu_types::WriteOnly;

/// One draw: the instances of consecutive systems that share a z, render layers and blend
/// state (alpha and additive share one; multiply has its own).
#[derive(Clone, Debug, PartialEq)]
pub struct DrawGroup {
    /// Its z among the 2D items (the renderer's base z plus the systems' layer).
    pub z: f32,
    /// The render layers its systems are on (cameras that see none of them skip it).
    pub layers: RenderLayers,
    /// Drawn with the multiply blend state.
    pub multiply: bool,
    /// Its instances.
    pub range: core::ops::Range<u32>,
}

/// The instances of this frame, the order they are drawn in, and the total pool capacity (the
/// GPU buffers' size).
#[derive(Resource, Default)]
pub struct ExtractedParticles {
    /// Every live particle: systems by layer z (then registry order), each system's particles
    /// in its pool's order.
    pub instances: Vec<ParticleInstance>,
    /// The drawing order: for each drawn slot, the index in `instances` of the particle drawn
    /// there (each system's particles in spawn order). Kept between frames.
    pub order: Vec<u32>,
    /// Whether `order` changed this frame (a pool's indices changed, or the systems drawn).
    pub order_changed: bool,
    /// The draws: one per run of systems with the same z and render layers, as ranges of
    /// drawn slots.
    pub groups: Vec<DrawGroup>,
    /// Sum of the pools' capacities.
    pub capacity: usize,
    /// The particles extracted this frame.
    pub live: usize,
    /// Whether they were packed straight into the upload's staging memory (then `instances`
    /// is empty); otherwise they are in `instances`, for the preparation to upload.
    pub staged: bool,
}

/// What the extraction reads of a system.
#[derive(QueryData)]
pub struct SystemLook {
    pool: &'static ParticlePool,
    texture: &'static ParticleTexture,
    blend: Option<&'static ParticleBlend>,
    color: Option<&'static ColorOverLife>,
    opacity: Option<&'static OpacityOverLife>,
    size: Option<&'static SizeOverLife>,
    image: Option<&'static ParticleImage>,
    rotation: Option<&'static ParticleRotation>,
    layer: Option<&'static ParticleLayer>,
    render_layers: Option<&'static RenderLayers>,
}

/// Copies every pool into [`ExtractedParticles`], with the curves over life, images and
/// rotation applied: systems by their layer's z (stable, so [`ParticleSystemRegistry`] order, which is
/// draw order, within a layer), one [`DrawGroup`] per run of systems with the same z, render
/// layers and blend state. Each pool is copied in its own order, one sequential pass; the
/// drawing order puts each system's particles in spawn order (oldest first,
/// [`ParticlePool::spawn_order_into`]), so the grid's re-sorting of the pools never changes
/// which overlapping particle is drawn on top, and it is recomputed only for pools whose
/// indices changed ([`DrawOrderScratch`]).
pub fn extract_particles(
    main: MainWorld,
    stats: Res<super::ParticleRenderStats>,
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
        systems: &main.systems,
    };
    let GpuUpload {
        device,
        queue,
        mut gpu,
    } = upload;
    // The particles go straight into the upload's staging memory when the buffer can take them
    // (else into `out.instances`, uploaded by the preparation).
    let size = gpu.stage(&device, totals(&source));
    let buffer = gpu.instances.buffer();
    let mut view = size.and_then(|size| queue.write_buffer_with(buffer?, 0, size));
    let staging = view.as_mut().map(|v| v.slice(..));
    let exec = Execution::of(main.exec.as_deref());
    exec.scope(|| extract_into(&source, &mut out, &mut draw, staging));
    drop(view);
    stats.record_phase(super::RenderPhase::Extract, started.elapsed());
}

/// The render world's side of the extraction's upload: the device, the queue and the buffers.
#[derive(SystemParam)]
pub struct GpuUpload<'w> {
    device: Res<'w, RenderDevice>,
    queue: Res<'w, RenderQueue>,
    gpu: ResMut<'w, ParticleGpu>,
}

/// The particles alive in every drawn system and the sum of their pools' capacities.
fn totals(main: &Source) -> (usize, usize) {
    let Some(registry) = main.registry else {
        return (0, 0);
    };
    let drawn = registry
        .entries()
        .iter()
        .filter_map(|e| main.systems.get(e.entity).ok());
    drawn.fold((0, 0), |(live, cap), s| {
        (
            live + s.pool.len(),
            cap + s.pool.capacity().max(s.pool.len()),
        )
    })
}

/// What the extraction reads of the main world.
#[derive(SystemParam)]
pub struct MainWorld<'w, 's> {
    registry: Extract<'w, 's, Option<Res<'static, ParticleSystemRegistry>>>,
    settings: Extract<'w, 's, Option<Res<'static, ParticleRenderSettings>>>,
    fixed: Extract<'w, 's, Option<Res<'static, Time<Fixed>>>>,
    images: Extract<'w, 's, Option<Res<'static, ImageLayers>>>,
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
    systems: &'a Query<'w, 's, SystemLook>,
}

/// The main world's parts, as [`extract_particles`] reads them.
type WorldParts = (
    Option<Res<'static, ParticleSystemRegistry>>,
    Option<Res<'static, ParticleRenderSettings>>,
    Option<Res<'static, Time<Fixed>>>,
    Option<Res<'static, ImageLayers>>,
    Query<'static, 'static, SystemLook>,
);

/// Runs the renderer's extraction on `world` itself, without a render app: the instances and
/// draws of this frame into `out`, exactly as the renderer's extract system makes them (the
/// same function). For tests that every accepted effect can be drawn, and for measuring the
/// extraction without a window. `scratch` is kept between calls.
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
    let source = Source {
        registry: registry.as_deref(),
        settings: settings.as_deref(),
        fixed: fixed.as_deref(),
        images: images.as_deref(),
        systems: &systems,
    };
    exec.scope(|| extract_into(&source, out, scratch, None));
}

/// The body of [`extract_particles`]: the instances into `staging` (exactly their bytes) when
/// given, else into `out.instances`.
fn extract_into(
    main: &Source,
    out: &mut ExtractedParticles,
    draw: &mut DrawOrderScratch,
    staging: Option<WriteOnly<'_, [u8]>>,
) {
    let Source {
        registry,
        settings,
        fixed,
        images,
        systems,
    } = main;
    out.groups.clear();
    out.capacity = 0;
    let base = settings.as_ref().map_or(0.0, |s| s.z);
    let lag = match (settings.as_ref(), fixed.as_ref()) {
        (Some(s), Some(f)) => s.lag(f),
        _ => 0.0,
    };
    draw.begin();
    let Some(registry) = registry.as_ref() else {
        out.instances.clear();
        (out.live, out.staged) = (0, false);
        out.order_changed = draw.finish(&mut out.order);
        return;
    };
    let ordered = &mut draw.systems;
    ordered.clear();
    let mut total = 0;
    for (k, entry) in registry.entries().iter().enumerate() {
        if let Ok(s) = systems.get(entry.entity) {
            ordered.push((s.layer.map_or(0.0, |l| l.z), k));
            total += s.pool.len();
        }
    }
    ordered.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut jobs = Vec::with_capacity(draw.systems.len());
    let mut start = 0usize;
    for j in 0..draw.systems.len() {
        let (z, k) = draw.systems[j];
        let Ok(s) = systems.get(registry.entity(k)) else {
            continue;
        };
        let end = start + s.pool.len();
        jobs.push(Job {
            pool: s.pool,
            look: look_of(&s, images),
            lag,
        });
        draw.add_system(registry.entity(k), s.pool, start as u32);
        out.capacity += s.pool.capacity().max(s.pool.len());
        let blend = s.blend.copied().unwrap_or_default();
        let group = DrawGroup {
            z: base + z,
            layers: s.render_layers.cloned().unwrap_or_default(),
            multiply: blend == ParticleBlend::Multiply,
            range: start as u32..end as u32,
        };
        add_to_groups(&mut out.groups, group);
        start = end;
    }
    out.order_changed = draw.finish(&mut out.order);
    (out.live, out.staged) = (total, staging.is_some());
    write_instances(&jobs, out, staging);
}

/// The jobs' instances into `staging` when given, else into `out.instances`.
fn write_instances(
    jobs: &[Job],
    out: &mut ExtractedParticles,
    staging: Option<WriteOnly<'_, [u8]>>,
) {
    let Some(bytes) = staging else {
        // Sized once: a frame with as many particles as the last writes over the last's
        // instances (nothing cleared, nothing filled twice).
        out.instances.resize(out.live, ParticleInstance::default());
        let mut start = 0;
        for job in jobs {
            let end = start + job.pool.len();
            fill_pool(&mut out.instances[start..end], job.pool, &job.look, job.lag);
            start = end;
        }
        return;
    };
    out.instances.clear();
    pack_jobs(jobs, bytes);
}

/// How a system is drawn: its mask, blend, image and its frame-0 layer, rotation and curves.
fn look_of<'a>(s: &SystemLookItem<'a, '_>, images: &Option<&'a ImageLayers>) -> Look<'a> {
    let blend = s.blend.copied().unwrap_or_default();
    Look {
        mask: s.texture.layer(),
        additive: blend == ParticleBlend::Additive,
        image: s
            .image
            .and_then(|i| Some((i, images.as_ref()?.first_layer(i)?))),
        rotation: s.rotation,
        // A curve broken by a direct write to its public stops is drawn as absent.
        curves: Curves {
            color: s.color.filter(|c| c.is_valid()),
            opacity: s.opacity.filter(|c| c.is_valid()),
            size: s.size.filter(|c| c.is_valid()),
        },
    }
}

/// Extends the last group with `group`'s range when they share z, render layers and blend
/// state; otherwise starts a new one (none for an empty range).
fn add_to_groups(groups: &mut Vec<DrawGroup>, group: DrawGroup) {
    match groups.last_mut() {
        Some(g) if g.z == group.z && g.layers == group.layers && g.multiply == group.multiply => {
            g.range.end = group.range.end
        }
        _ if group.range.is_empty() => {}
        _ => groups.push(group),
    }
}

#[cfg(test)]
mod tests {
    use core::time::Duration;

    use super::*;
    use crate::sim::{EdgeBehavior, Motion, Particle, integrate_pool};

    /// A 60 Hz simulation shown at 144 frames a second, stepped as Bevy's fixed loop steps it:
    /// one particle moving right at 0.6 units a second. Returns, per frame, the simulated and
    /// the drawn x.
    fn frames(interpolate: bool) -> Vec<(f32, f32)> {
        let settings = ParticleRenderSettings {
            interpolate,
            ..Default::default()
        };
        let mut fixed = Time::<Fixed>::from_hz(60.0);
        let dt = fixed.timestep();
        let motion = Motion {
            acceleration: Vec2::ZERO,
            drag: None,
            air: Vec2::ZERO,
            edge: EdgeBehavior::Keep,
            bounds: Rect::new(-10.0, -10.0, 10.0, 10.0),
            cells: None,
        };
        let mut pool = ParticlePool::new(4);
        pool.spawn(Particle {
            position: Vec2::ZERO,
            velocity: Vec2::new(0.6, 0.0),
            size: 0.01,
            life: 10.0,
            lifetime: 10.0,
            color: [255; 4],
        });
        let mut out = vec![];
        (0..60)
            .map(|_| {
                fixed.accumulate_overstep(Duration::from_secs_f64(1.0 / 144.0));
                while fixed.overstep() >= dt {
                    fixed.discard_overstep(dt);
                    integrate_pool(&mut pool, &motion, dt.as_secs_f32());
                }
                out.clear();
                out.resize(pool.len(), ParticleInstance::default());
                let lag = settings.lag(&fixed);
                let look = Look::default();
                fill_pool(&mut out, &pool, &look, lag);
                (pool.positions()[0].x, out[0].position[0])
            })
            .collect()
    }

    #[test]
    fn interpolated_particles_move_every_frame_between_ticks() {
        let on = frames(true);
        // Once the particle is older than a tick.
        let steady = &on[4..];
        let still = steady.windows(2).filter(|w| w[1].0 == w[0].0).count();
        assert!(
            still > 20,
            "frames shorter than ticks: the simulation stands still between ticks ({still} of {})",
            steady.len()
        );
        for w in steady.windows(2) {
            assert!(w[1].1 > w[0].1, "the drawn position stopped: {w:?}");
        }
        // Never ahead of the simulation, and at most one tick (0.01) behind.
        let behind = |&(sim, drawn): &(f32, f32)| drawn <= sim && sim - drawn <= 0.6 / 60.0 + 1e-6;
        assert!(steady.iter().all(behind));
        // Off, the particle is drawn where the simulation has it (still between ticks).
        assert!(frames(false).iter().all(|&(sim, drawn)| sim == drawn));
    }
}
