//! Extract: the pools of every system, in draw order, into one instance array.

use bevy::camera::visibility::RenderLayers;
use bevy::prelude::*;
use bevy::render::Extract;
use bytemuck::{Pod, Zeroable};

use super::ParticleRenderSettings;
use crate::sim::{
    ColorOverLife, ParticleBlend, ParticleLayer, ParticlePool, ParticleTexture, SpawnOrderScratch,
    SystemRegistry, from_rgba8,
};

/// One particle as the GPU sees it: 16 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct ParticleInstance {
    /// Centre, world units.
    pub position: [f32; 2],
    /// Bits 0–15: size as f16; bits 16–23: texture layer; bit 24: additive (the premultiplied
    /// colour's alpha is written as 0).
    pub size_look: u32,
    /// sRGB colour (8 bits a channel), alpha = opacity.
    pub color: [u8; 4],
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

/// Packs a size (f16), a texture layer (8 bits, at most 255) and the additive flag.
pub fn pack_size_look(size: f32, layer: u32, additive: bool) -> u32 {
    half_bits(size) as u32 | (layer.min(255) << 16) | ((additive as u32) << 24)
}

/// IEEE 754 binary16 bits of a non-negative finite `v` (round to nearest, flush tiny values to
/// zero): enough for sizes and small layer indices.
fn half_bits(v: f32) -> u16 {
    let bits = v.max(0.0).to_bits();
    let exp = ((bits >> 23) & 0xff) as i32 - 127 + 15;
    if exp <= 0 {
        return 0;
    }
    if exp >= 31 {
        return 0x7bff;
    }
    let mant = (bits >> 13) & 0x3ff;
    let round = (bits >> 12) & 1;
    let h = ((exp as u32) << 10) | mant;
    (h + round).min(0x7bff) as u16
}

/// The spawn order of the pool being extracted and the systems' drawing order, kept between
/// frames.
#[derive(Default)]
pub struct DrawOrderScratch {
    order: Vec<u32>,
    scratch: SpawnOrderScratch,
    systems: Vec<(f32, usize)>,
}

type SystemItem = (
    &'static ParticlePool,
    &'static ParticleTexture,
    Option<&'static ParticleBlend>,
    Option<&'static ColorOverLife>,
    Option<&'static ParticleLayer>,
    Option<&'static RenderLayers>,
);

/// Copies every pool into [`ExtractedParticles`], with the colour over life and the opacity
/// applied: systems by their layer's z (stable, so [`SystemRegistry`] order, which is draw
/// order, within a layer), one [`DrawGroup`] per run of systems with the same z and render
/// layers. Within a system, particles go in spawn order (oldest first,
/// [`ParticlePool::spawn_order_into`]), so the grid's re-sorting of the pools never changes
/// which overlapping particle is drawn on top.
pub fn extract_particles(
    registry: Extract<Option<Res<SystemRegistry>>>,
    settings: Extract<Option<Res<ParticleRenderSettings>>>,
    fixed: Extract<Option<Res<Time<Fixed>>>>,
    systems: Extract<Query<SystemItem>>,
    mut out: ResMut<ExtractedParticles>,
    mut draw: Local<DrawOrderScratch>,
) {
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
    } = &mut *draw;
    ordered.clear();
    for (k, entry) in registry.entries().iter().enumerate() {
        if let Ok((.., layer, _)) = systems.get(entry.entity) {
            ordered.push((layer.map_or(0.0, |l| l.z), k));
        }
    }
    ordered.sort_by(|a, b| a.0.total_cmp(&b.0));
    for &(z, k) in ordered.iter() {
        let Ok((pool, texture, blend, over_life, _, layers)) = systems.get(registry.entity(k))
        else {
            continue;
        };
        let blend = blend.copied().unwrap_or_default();
        out.capacity += pool.capacity().max(pool.len());
        let start = out.instances.len() as u32;
        push_pool(
            &mut out.instances,
            pool,
            pack_size_look(0.0, texture.layer(), blend == ParticleBlend::Additive),
            over_life,
            lag,
            (order, scratch),
        );
        let end = out.instances.len() as u32;
        let layers = layers.cloned().unwrap_or_default();
        let z = base + z;
        let multiply = blend == ParticleBlend::Multiply;
        match out.groups.last_mut() {
            Some(g) if g.z == z && g.layers == layers && g.multiply == multiply => {
                g.range.end = end
            }
            _ if start == end => {}
            _ => out.groups.push(DrawGroup {
                z,
                layers,
                multiply,
                range: start..end,
            }),
        }
    }
}

/// Appends the instances of `pool` in spawn order; `look` is the system's packed layer and
/// blend flag (size 0); each particle is drawn `lag` seconds back along its velocity, or at its
/// birth place if it is younger ([`ParticleRenderSettings::interpolate`]).
pub(crate) fn push_pool(
    out: &mut Vec<ParticleInstance>,
    pool: &ParticlePool,
    look: u32,
    over_life: Option<&ColorOverLife>,
    lag: f32,
    (order, scratch): (&mut Vec<u32>, &mut SpawnOrderScratch),
) {
    let positions = pool.positions();
    let velocities = pool.velocities();
    let sizes = pool.sizes();
    let lives = pool.lives();
    let lifetimes = pool.lifetimes();
    let colors = pool.colors();
    out.reserve(pool.len());
    pool.spawn_order_into(order, scratch);
    for &i in order.iter() {
        let i = i as usize;
        let f = (lives[i] / lifetimes[i]).clamp(0.0, 1.0);
        let mut c = colors[i];
        if let Some(col) = over_life {
            let rgb = col.at(from_rgba8(c), f);
            c = crate::sim::to_rgba8(rgb);
        }
        c[3] = (f * c[3] as f32 + 0.5) as u8;
        let back = lag.min(lifetimes[i] - lives[i]).max(0.0);
        out.push(ParticleInstance {
            position: (positions[i] - velocities[i] * back).to_array(),
            size_look: look | half_bits(sizes[i]) as u32,
            color: c,
        });
    }
}

#[cfg(test)]
mod tests {
    use core::time::Duration;

    use super::*;
    use crate::sim::{Particle, Preset};
    use crate::{IpsConfig, headless_app};

    /// A 60 Hz simulation shown at 144 frames a second: one particle moving right at 0.6 units a
    /// second. Returns, per frame, the simulated and the drawn x.
    fn frames(interpolate: bool) -> Vec<(f32, f32)> {
        let mut app = headless_app(IpsConfig::default(), Duration::from_secs_f64(1.0 / 144.0));
        app.world_mut()
            .resource_mut::<ParticleRenderSettings>()
            .interpolate = interpolate;
        let system = Preset::new("dot", 4).spawn_in(app.world_mut());
        app.world_mut()
            .get_mut::<ParticlePool>(system)
            .unwrap()
            .spawn(Particle {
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
                app.update();
                let world = app.world();
                let lag = world
                    .resource::<ParticleRenderSettings>()
                    .lag(world.resource::<Time<Fixed>>());
                let pool = world.get::<ParticlePool>(system).unwrap();
                out.clear();
                push_pool(&mut out, pool, 0, None, lag, (&mut order, &mut scratch));
                (pool.positions()[0].x, out[0].position[0])
            })
            .collect()
    }

    #[test]
    fn interpolated_particles_move_every_frame_between_ticks() {
        let on = frames(true);
        // From the third tick on (the particle is older than one tick), skipping the first frames.
        let steady = &on[8..];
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
        assert!(
            steady
                .iter()
                .all(|&(sim, drawn)| drawn <= sim && sim - drawn <= 0.6 / 60.0 + 1e-6)
        );
        // Off, the particle is drawn where the simulation has it (still between ticks).
        assert!(frames(false).iter().all(|&(sim, drawn)| sim == drawn));
    }
}
