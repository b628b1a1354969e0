//! Extract: the pools of every system, in draw order, into one instance array.

use bevy::camera::visibility::RenderLayers;
use bevy::prelude::*;
use bevy::render::Extract;
use bytemuck::{Pod, Zeroable};

use bevy::ecs::query::QueryData;
use bevy::ecs::system::SystemParam;

use super::ParticleRenderSettings;
use super::color;
use super::images::{ImageLayers, ParticleImage};
use crate::math::Execution;
use crate::math::par::for_chunks_mut;
use crate::sim::{
    ColorOverLife, OpacityOverLife, ParticleBlend, ParticleLayer, ParticlePool, ParticleRotation,
    ParticleSystemRegistry, ParticleTexture, SizeOverLife, SpawnOrderScratch,
};

/// One particle as the GPU sees it: 20 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct ParticleInstance {
    /// Centre, world units.
    pub position: [f32; 2],
    /// Bits 0–15: drawn size as f16; bits 16–31: angle as a fraction of a turn (u16).
    pub size_angle: u32,
    /// Bits 0–7: texture-array layer; bit 8: additive (the premultiplied colour's alpha is
    /// written as 0).
    pub look: u32,
    /// sRGB colour (8 bits a channel), alpha = opacity.
    pub color: [u8; 4],
}

/// Packs a drawn size (f16, non-negative, saturating) and an angle in radians.
pub fn pack_size_angle(size: f32, angle: f32) -> u32 {
    let size = half::f16::from_f32(size.clamp(0.0, 65504.0)).to_bits() as u32;
    let turn = (angle / core::f32::consts::TAU).rem_euclid(1.0);
    size | (((turn * 65536.0) as u32 & 0xffff) << 16)
}

/// Packs a texture layer (at most 255) and the additive flag.
pub fn pack_look(layer: u32, additive: bool) -> u32 {
    layer.min(255) | ((additive as u32) << 8)
}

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

/// The instances of this frame and the total pool capacity (the GPU buffer's size).
#[derive(Resource, Default)]
pub struct ExtractedParticles {
    /// Every live particle: systems by layer z, then in draw order.
    pub instances: Vec<ParticleInstance>,
    /// The draws: one per run of systems with the same z and render layers.
    pub groups: Vec<DrawGroup>,
    /// Sum of the pools' capacities.
    pub capacity: usize,
}

/// The spawn order of the pool being extracted and the systems' drawing order, kept between
/// frames.
#[derive(Default)]
pub struct DrawOrderScratch {
    order: Vec<u32>,
    scratch: SpawnOrderScratch,
    systems: Vec<(f32, usize)>,
}

/// A system's curves over life, each optional.
#[derive(Clone, Copy, Default)]
pub(crate) struct Curves<'a> {
    pub color: Option<&'a ColorOverLife>,
    pub opacity: Option<&'a OpacityOverLife>,
    pub size: Option<&'a SizeOverLife>,
}

/// How one system's particles are drawn.
#[derive(Clone, Copy, Default)]
pub(crate) struct Look<'a> {
    /// The mask's layer (when there is no image, or it is not in the array yet).
    pub mask: u32,
    pub additive: bool,
    /// The image and the layer of its sheet's frame 0.
    pub image: Option<(&'a ParticleImage, u32)>,
    pub rotation: Option<&'a ParticleRotation>,
    pub curves: Curves<'a>,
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
/// layers and blend state. Within a system, particles go in spawn order (oldest first,
/// [`ParticlePool::spawn_order_into`]), so the grid's re-sorting of the pools never changes
/// which overlapping particle is drawn on top.
pub fn extract_particles(
    main: MainWorld,
    stats: Res<super::ParticleRenderStats>,
    mut out: ResMut<ExtractedParticles>,
    mut draw: Local<DrawOrderScratch>,
) {
    let started = bevy::platform::time::Instant::now();
    let source = Source {
        registry: main.registry.as_deref(),
        settings: main.settings.as_deref(),
        fixed: main.fixed.as_deref(),
        images: main.images.as_deref(),
        systems: &main.systems,
    };
    Execution::of(main.exec.as_deref()).scope(|| extract_into(&source, &mut out, &mut draw));
    stats.record_phase(super::RenderPhase::Extract, started.elapsed());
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
    exec.scope(|| extract_into(&source, out, scratch));
}

/// The body of [`extract_particles`].
fn extract_into(main: &Source, out: &mut ExtractedParticles, draw: &mut DrawOrderScratch) {
    let Source {
        registry,
        settings,
        fixed,
        images,
        systems,
    } = main;
    out.instances.clear();
    out.groups.clear();
    out.capacity = 0;
    let base = settings.as_ref().map_or(0.0, |s| s.z);
    let lag = match (settings.as_ref(), fixed.as_ref()) {
        (Some(s), Some(f)) => s.lag(f),
        _ => 0.0,
    };
    let Some(registry) = registry.as_ref() else {
        return;
    };
    let DrawOrderScratch {
        order,
        scratch,
        systems: ordered,
    } = draw;
    ordered.clear();
    for (k, entry) in registry.entries().iter().enumerate() {
        if let Ok(s) = systems.get(entry.entity) {
            ordered.push((s.layer.map_or(0.0, |l| l.z), k));
        }
    }
    ordered.sort_by(|a, b| a.0.total_cmp(&b.0));
    for &(z, k) in ordered.iter() {
        let Ok(s) = systems.get(registry.entity(k)) else {
            continue;
        };
        let blend = s.blend.copied().unwrap_or_default();
        let look = Look {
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
        };
        out.capacity += s.pool.capacity().max(s.pool.len());
        let start = out.instances.len() as u32;
        push_pool(&mut out.instances, s.pool, &look, lag, (order, scratch));
        let end = out.instances.len() as u32;
        let group = DrawGroup {
            z: base + z,
            layers: s.render_layers.cloned().unwrap_or_default(),
            multiply: blend == ParticleBlend::Multiply,
            range: start..end,
        };
        add_to_groups(&mut out.groups, group);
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

/// Appends the instances of `pool` in spawn order, drawn with `look`; each particle is drawn
/// `lag` seconds back along its velocity, or at its birth place if it is younger
/// ([`ParticleRenderSettings::interpolate`]).
pub(crate) fn push_pool(
    out: &mut Vec<ParticleInstance>,
    pool: &ParticlePool,
    look: &Look,
    lag: f32,
    (order, scratch): (&mut Vec<u32>, &mut SpawnOrderScratch),
) {
    let positions = pool.positions();
    let velocities = pool.velocities();
    let sizes = pool.sizes();
    let lives = pool.lives();
    let lifetimes = pool.lifetimes();
    let colors = pool.colors();
    let ids = pool.ids();
    pool.spawn_order_into(order, scratch);
    let start = out.len();
    out.resize(start + order.len(), ParticleInstance::default());
    // In parallel chunks of the spawn order: each instance depends only on its particle.
    for_chunks_mut(&mut out[start..], |first, chunk| {
        for (slot, &i) in chunk.iter_mut().zip(&order[first..]) {
            let i = i as usize;
            let (life, lifetime) = (lives[i], lifetimes[i]);
            let age = lifetime - life;
            let t = 1.0 - (life / lifetime).clamp(0.0, 1.0);
            let (color, size) = looks(look.curves, colors[i], sizes[i], t);
            let angle = look.rotation.map_or(0.0, |r| r.at(ids[i], age));
            let layer = look.image.map_or(look.mask, |(image, first)| {
                first + image.frames.start + image.frame_at(t)
            });
            let back = lag.min(age).max(0.0);
            *slot = ParticleInstance {
                position: (positions[i] - velocities[i] * back).to_array(),
                size_angle: pack_size_angle(size, angle),
                look: pack_look(layer, look.additive),
                color,
            };
        }
    });
}

/// A particle's drawn colour (8-bit sRGB, alpha = opacity) and size from its own colour and size
/// at age fraction `t`: without curves, its own colour at opacity `1 − t = life / lifetime` (the
/// thesis's) and its own size.
fn looks(curves: Curves, own: [u8; 4], size: f32, t: f32) -> ([u8; 4], f32) {
    let mut c = match curves.color {
        None => own,
        Some(curve) => color::to_srgb8(curve.at(color::to_linear(own), t)),
    };
    let opacity = curves.opacity.map_or(1.0 - t, |o| o.at(t)).clamp(0.0, 1.0);
    c[3] = (opacity * c[3] as f32 + 0.5) as u8;
    (c, size * curves.size.map_or(1.0, |s| s.at(t)))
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
        let (mut order, mut scratch, mut out) = (Vec::new(), SpawnOrderScratch::default(), vec![]);
        (0..60)
            .map(|_| {
                fixed.accumulate_overstep(Duration::from_secs_f64(1.0 / 144.0));
                while fixed.overstep() >= dt {
                    fixed.discard_overstep(dt);
                    integrate_pool(&mut pool, &motion, dt.as_secs_f32());
                }
                out.clear();
                let lag = settings.lag(&fixed);
                let look = Look::default();
                push_pool(&mut out, &pool, &look, lag, (&mut order, &mut scratch));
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
