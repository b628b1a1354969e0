//! Packing: each particle into the 20 bytes the GPU reads, one sequential pass over a pool's
//! arrays (in parallel chunks), with a plain path for systems drawn without curves over life
//! (a copy with the age's opacity). Each instance holds the tick's state (place, velocity,
//! age): the vertex shader draws it back along its velocity by the frame's interpolation lag,
//! so a frame without a tick packs nothing. What is the same for a whole system (its mask,
//! blend) is one entry of a small per-system table; a system that turns its particles or plays
//! a flipbook also has a 4-byte [turn](pack_turn) a particle (angle and texture layer).

use bevy::math::Vec2;
use bytemuck::{Pod, Zeroable};

use super::color;
use super::images::ParticleImage;
use crate::math::par::for_chunks_mut;
use crate::sim::{ColorOverLife, OpacityOverLife, ParticlePool, ParticleRotation, SizeOverLife};

/// One particle as the GPU sees it: 20 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct ParticleInstance {
    /// Centre at the last tick, world units.
    pub position: [f32; 2],
    /// Velocity, world units a second: x in bits 0–15, y in bits 16–31, each f16.
    pub velocity: u32,
    /// Bits 0–15: drawn size as f16; bits 16–31: age in seconds as f16.
    pub size_age: u32,
    /// sRGB colour (8 bits a channel), alpha = opacity.
    pub color: [u8; 4],
}

impl ParticleInstance {
    /// Where the vertex shader draws the particle's centre in a frame drawn `lag` seconds
    /// behind the simulation ([`ParticleRenderSettings::interpolate`](super::ParticleRenderSettings)):
    /// `lag` back along its velocity, or at its birth place if it is younger.
    pub fn drawn_position(&self, lag: f32) -> [f32; 2] {
        let f16 = |bits: u32| half::f16::from_bits(bits as u16).to_f32();
        let age = f16(self.size_age >> 16);
        let back = lag.min(age).max(0.0);
        let [x, y] = self.position;
        [
            x - f16(self.velocity & 0xffff) * back,
            y - f16(self.velocity >> 16) * back,
        ]
    }

    /// The drawn size, world units.
    pub fn size(&self) -> f32 {
        half::f16::from_bits(self.size_age as u16).to_f32()
    }
}

/// A particle's turn (for a system with a rotation or an image): bits 0–7 its texture-array
/// layer, bits 16–31 its angle in radians as a fraction of a turn (u16).
pub fn pack_turn(layer: u32, angle: f32) -> u32 {
    let turn = angle * (1.0 / core::f32::consts::TAU);
    // The angle's fraction of a turn, wrapped by the integer's low bits (no float remainder).
    let turn = ((turn * 65536.0) as i64 & 0xffff) as u32;
    layer.min(255) | (turn << 16)
}

/// A value as f16 bits for what is drawn (a size, a velocity, an age): the magnitude truncated
/// to f16 (at most one f16 step, 1/1024 of it, toward zero), saturating at 65504, and 0 below
/// f16's smallest normal (2⁻¹⁴, far below a pixel) or for NaN; the sign kept. A few
/// branch-free instructions: it runs four times a particle a frame.
#[inline(always)]
pub fn rough_half_bits(x: f32) -> u32 {
    const SMALLEST_NORMAL: f32 = 1.0 / 16384.0;
    let a = x.abs();
    let m = a.min(65504.0).to_bits();
    let bits = (m >> 13).wrapping_sub((127 - 15) << 10);
    let sign = (x.to_bits() >> 16) & 0x8000;
    // A select, not a branch: NaN fails the comparison too.
    if a >= SMALLEST_NORMAL { sign | bits } else { 0 }
}

/// Packs a velocity as two f16 ([`rough_half_bits`]).
#[inline(always)]
pub fn pack_velocity(v: [f32; 2]) -> u32 {
    rough_half_bits(v[0]) | (rough_half_bits(v[1]) << 16)
}

/// Packs a drawn size (negative and NaN give 0) and an age (seconds), each f16.
#[inline(always)]
pub fn pack_size_age(size: f32, age: f32) -> u32 {
    rough_half_bits(size.max(0.0)) | (rough_half_bits(age.max(0.0)) << 16)
}

/// A system's entry in the per-system table: bits 0–7 its mask's texture layer, bit 8 additive
/// (the premultiplied colour's alpha is written as 0), bit 9 whether its particles have turns.
pub fn pack_system_look(layer: u32, additive: bool, turned: bool) -> u32 {
    layer.min(255) | ((additive as u32) << 8) | ((turned as u32) << 9)
}

/// A system's curves over life, each optional.
#[derive(Clone, Copy, Default)]
pub(crate) struct Curves<'a> {
    pub color: Option<&'a ColorOverLife>,
    pub opacity: Option<&'a OpacityOverLife>,
    pub size: Option<&'a SizeOverLife>,
}

impl Curves<'_> {
    /// No curve: the particle's own colour at the age's opacity and its own size.
    fn is_none(&self) -> bool {
        self.color.is_none() && self.opacity.is_none() && self.size.is_none()
    }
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

impl Look<'_> {
    /// Whether each particle has a turn of its own (an angle, a flipbook frame).
    pub fn turned(&self) -> bool {
        self.image.is_some() || self.rotation.is_some()
    }

    /// The system's entry in the per-system table ([`pack_system_look`]).
    pub fn system_bits(&self) -> u32 {
        pack_system_look(self.mask, self.additive, self.turned())
    }
}

/// Writes the instances of `pool` into `out` (one per live particle) in the pool's order, drawn
/// with `look`.
pub(crate) fn fill_pool(out: &mut [ParticleInstance], pool: &ParticlePool, look: &Look) {
    debug_assert_eq!(out.len(), pool.len());
    for_chunks_mut(out, |first, chunk| pack_range(pool, look, first, chunk));
}

/// Writes the turns of `pool`'s particles into `out` (one per live particle), for a system that
/// [`Look::turned`].
pub(crate) fn fill_turns(out: &mut [u32], pool: &ParticlePool, look: &Look) {
    debug_assert_eq!(out.len(), pool.len());
    for_chunks_mut(out, |first, chunk| turn_range(pool, look, first, chunk));
}

/// The instances of particles `first..first + out.len()` of `pool` into `out`.
pub(super) fn pack_range(
    pool: &ParticlePool,
    look: &Look,
    first: usize,
    out: &mut [ParticleInstance],
) {
    if look.curves.is_none() {
        plain_range(pool, first, out);
    } else {
        curved_range(pool, look.curves, first, out);
    }
}

/// [`pack_range`] for a system drawn in its own colour and size: each instance is the
/// particle's place, velocity, size and age, and its colour at the opacity of its age.
fn plain_range(pool: &ParticlePool, first: usize, out: &mut [ParticleInstance]) {
    let end = first + out.len();
    let arrays = PlainArrays {
        p: &pool.positions()[first..end],
        v: &pool.velocities()[first..end],
        s: &pool.sizes()[first..end],
        c: &pool.colors()[first..end],
        l: &pool.lives()[first..end],
        lt: &pool.lifetimes()[first..end],
    };
    plain_kernel(&arrays, out);
}

/// The pool's arrays [`plain_kernel`] reads, each as long as its output.
struct PlainArrays<'a> {
    p: &'a [Vec2],
    v: &'a [Vec2],
    s: &'a [f32],
    c: &'a [[u8; 4]],
    l: &'a [f32],
    lt: &'a [f32],
}

/// Particles [`plain_kernel`] packs a block at a time: each word of the block is computed in a
/// loop of its own (which the compiler vectorises), then the words are interleaved.
const BLOCK: usize = 64;

crate::math::simd::dispatch! {
    /// [`plain_range`]'s loop, a [`BLOCK`] at a time: branch-free, so that the wide versions
    /// pack several particles at once.
    fn plain_kernel(a: &PlainArrays, out: &mut [ParticleInstance]) {
        let mut velocity = [0u32; BLOCK];
        let mut size_age = [0u32; BLOCK];
        let mut color = [0u32; BLOCK];
        for (b, out) in out.chunks_mut(BLOCK).enumerate() {
            let (from, n) = (b * BLOCK, out.len());
            let to = from + n;
            let (v, s, c) = (&a.v[from..to], &a.s[from..to], &a.c[from..to]);
            let (l, lt, p) = (&a.l[from..to], &a.lt[from..to], &a.p[from..to]);
            for k in 0..n {
                velocity[k] = pack_velocity(v[k].to_array());
            }
            for k in 0..n {
                size_age[k] = pack_size_age(s[k], lt[k] - l[k]);
            }
            for k in 0..n {
                let opacity = (l[k] / lt[k]).clamp(0.0, 1.0);
                let own = u32::from_le_bytes(c[k]);
                // In 0..=255.5, so the truncation needs no saturation.
                let alpha = (opacity * (own >> 24) as f32 + 0.5) as i32 as u32;
                color[k] = (own & 0x00ff_ffff) | (alpha << 24);
            }
            for k in 0..n {
                out[k] = ParticleInstance {
                    position: p[k].to_array(),
                    velocity: velocity[k],
                    size_age: size_age[k],
                    color: color[k].to_le_bytes(),
                };
            }
        }
    }
}

/// [`pack_range`] for a system with curves over life.
fn curved_range(pool: &ParticlePool, curves: Curves, first: usize, out: &mut [ParticleInstance]) {
    let positions = pool.positions();
    let velocities = pool.velocities();
    let sizes = pool.sizes();
    let lives = pool.lives();
    let lifetimes = pool.lifetimes();
    let colors = pool.colors();
    for (k, slot) in out.iter_mut().enumerate() {
        let i = first + k;
        let (life, lifetime) = (lives[i], lifetimes[i]);
        let t = 1.0 - (life / lifetime).clamp(0.0, 1.0);
        let (color, size) = looks(curves, colors[i], sizes[i], t);
        *slot = ParticleInstance {
            position: positions[i].to_array(),
            velocity: pack_velocity(velocities[i].to_array()),
            size_age: pack_size_age(size, lifetime - life),
            color,
        };
    }
}

/// The turns of particles `first..first + out.len()` of `pool`: each one's angle (its
/// rotation's, else 0) and texture layer (its flipbook frame's, else the mask's).
fn turn_range(pool: &ParticlePool, look: &Look, first: usize, out: &mut [u32]) {
    let (lives, lifetimes, ids) = (pool.lives(), pool.lifetimes(), pool.ids());
    for (k, slot) in out.iter_mut().enumerate() {
        let i = first + k;
        let (life, lifetime) = (lives[i], lifetimes[i]);
        let t = 1.0 - (life / lifetime).clamp(0.0, 1.0);
        let angle = look.rotation.map_or(0.0, |r| r.at(ids[i], lifetime - life));
        let layer = look.image.map_or(look.mask, |(image, frame0)| {
            frame0 + image.frames.start + image.frame_at(t)
        });
        *slot = pack_turn(layer, angle);
    }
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
    use super::*;
    use core::time::Duration;

    use bevy::prelude::*;

    use crate::render::ParticleRenderSettings;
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
                fill_pool(&mut out, &pool, &look);
                (pool.positions()[0].x, out[0].drawn_position(lag)[0])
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

    #[test]
    fn rough_halves_are_within_a_step_below() {
        let f16 = |bits: u32| half::f16::from_bits(bits as u16).to_f32();
        let mut x = 1.0e-4f32;
        while x < 65000.0 {
            for v in [x, -x * 1.000_37] {
                let got = f16(rough_half_bits(v));
                assert!(got.signum() == v.signum(), "{v:e}: the sign");
                let (got, v) = (got.abs(), v.abs());
                assert!(got <= v && v - got <= v / 1024.0, "{v:e}: {got:e}");
            }
            x *= 1.37;
        }
        assert_eq!(
            rough_half_bits(1.0 / 16384.0),
            0x0400,
            "the smallest normal"
        );
        for tiny in [0.0, -0.0, 6.0e-5, -1.0e-30, f32::NAN] {
            assert_eq!(rough_half_bits(tiny), 0, "{tiny:e}");
        }
        assert_eq!(f16(rough_half_bits(-1.0e9)), -65504.0);
        assert_eq!(rough_half_bits(-1.0e9) >> 16, 0, "nothing past 16 bits");
        // A drawn size and an age: never negative.
        assert_eq!(pack_size_age(-1.0, -1.0), 0);
        assert_eq!(pack_size_age(f32::NAN, 0.0), 0);
    }

    #[test]
    fn instances_are_drawn_back_along_their_velocity() {
        let i = ParticleInstance {
            position: [1.0, 2.0],
            velocity: pack_velocity([-4.0, 0.5]),
            size_age: pack_size_age(0.5, 0.25),
            ..Default::default()
        };
        assert_eq!(i.size(), 0.5);
        // Drawn back along the velocity by the lag, never further back than its birth.
        let near = |[x, y]: [f32; 2], [wx, wy]: [f32; 2]| (x - wx).abs() + (y - wy).abs() < 1e-3;
        assert!(near(i.drawn_position(0.1), [1.4, 1.95]));
        assert!(near(i.drawn_position(1.0), [2.0, 1.875]));
        assert_eq!(i.drawn_position(0.0), [1.0, 2.0]);
    }

    #[test]
    fn angles_wrap_to_a_fraction_of_a_turn() {
        let turn = |a: f32| pack_turn(7, a) >> 16;
        assert_eq!(pack_turn(7, 1.0) & 0xffff, 7);
        assert_eq!(turn(0.0), 0);
        assert_eq!(turn(core::f32::consts::PI), 32768);
        assert_eq!(turn(-core::f32::consts::FRAC_PI_2), 49152);
        assert_eq!(turn(5.0 * core::f32::consts::TAU + 1e-3), turn(1e-3));
    }
}
