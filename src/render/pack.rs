//! Packing: each particle into the 20 bytes the GPU reads, one sequential pass over a pool's
//! arrays (in parallel chunks), with a plain path for systems drawn without curves, images or
//! rotation (the common case: a copy with the age's opacity and the interpolation).

use bytemuck::{Pod, Zeroable};

use super::color;
use super::images::ParticleImage;
use crate::math::par::for_chunks_mut;
use crate::sim::{ColorOverLife, OpacityOverLife, ParticlePool, ParticleRotation, SizeOverLife};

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
    let turn = angle * (1.0 / core::f32::consts::TAU);
    // The angle's fraction of a turn, wrapped by the integer's low bits (no float remainder).
    let turn = ((turn * 65536.0) as i64 & 0xffff) as u32;
    size_bits(size) | (turn << 16)
}

/// A size as f16 bits (rounded to nearest, saturating at 65504; negative and NaN give 0),
/// by integer arithmetic: the same bits as a hardware conversion, without a call per particle.
#[inline]
pub fn size_bits(size: f32) -> u32 {
    let x = size.clamp(0.0, 65504.0);
    if x.is_nan() {
        return 0;
    }
    let b = x.to_bits();
    if b < 0x3880_0000 {
        // Below f16's smallest normal (2^-14): a multiple of 2^-24, rounded to nearest even.
        let m = x * 16_777_216.0;
        let i = m as u32;
        let rest = m - i as f32;
        return i + (rest > 0.5 || (rest == 0.5 && i & 1 == 1)) as u32;
    }
    // Drop 13 mantissa bits, rounding to nearest even, and rebias the exponent (127 to 15).
    let r = b + 0x0fff + ((b >> 13) & 1);
    (r >> 13) - ((127 - 15) << 10)
}

/// Packs a texture layer (at most 255) and the additive flag.
pub fn pack_look(layer: u32, additive: bool) -> u32 {
    layer.min(255) | ((additive as u32) << 8)
}

/// A system's curves over life, each optional.
#[derive(Clone, Copy, Default)]
pub(crate) struct Curves<'a> {
    pub color: Option<&'a ColorOverLife>,
    pub opacity: Option<&'a OpacityOverLife>,
    pub size: Option<&'a SizeOverLife>,
}

impl Look<'_> {
    /// Drawn in the particle's own colour and size, upright, with the mask: nothing to look up.
    fn is_plain(&self) -> bool {
        let c = &self.curves;
        self.image.is_none()
            && self.rotation.is_none()
            && c.color.is_none()
            && c.opacity.is_none()
            && c.size.is_none()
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

/// Writes the instances of `pool` into `out` (one per live particle) in the pool's order, drawn
/// with `look`; each particle is drawn `lag` seconds back along its velocity, or at its birth
/// place if it is younger ([`ParticleRenderSettings::interpolate`](super::ParticleRenderSettings)).
pub(crate) fn fill_pool(out: &mut [ParticleInstance], pool: &ParticlePool, look: &Look, lag: f32) {
    debug_assert_eq!(out.len(), pool.len());
    for_chunks_mut(out, |first, chunk| {
        pack_range(pool, look, lag, first, chunk)
    });
}

/// The instances of particles `first..first + out.len()` of `pool` into `out`.
pub(super) fn pack_range(
    pool: &ParticlePool,
    look: &Look,
    lag: f32,
    first: usize,
    out: &mut [ParticleInstance],
) {
    if look.is_plain() {
        plain_range(pool, pack_look(look.mask, look.additive), lag, first, out);
    } else {
        looked_range(pool, look, lag, first, out);
    }
}

/// [`pack_range`] for a system drawn in its own colour and size, upright, with its mask: each
/// instance is the particle's place, its size, and its colour at the opacity of its age.
fn plain_range(
    pool: &ParticlePool,
    look: u32,
    lag: f32,
    first: usize,
    out: &mut [ParticleInstance],
) {
    let end = first + out.len();
    let p = &pool.positions()[first..end];
    let v = &pool.velocities()[first..end];
    let (s, c) = (&pool.sizes()[first..end], &pool.colors()[first..end]);
    let (l, lt) = (&pool.lives()[first..end], &pool.lifetimes()[first..end]);
    for (k, slot) in out.iter_mut().enumerate() {
        let (life, lifetime) = (l[k], lt[k]);
        let t = 1.0 - (life / lifetime).clamp(0.0, 1.0);
        let back = lag.min(lifetime - life).max(0.0);
        let mut color = c[k];
        color[3] = ((1.0 - t) * color[3] as f32 + 0.5) as u8;
        *slot = ParticleInstance {
            position: (p[k] - v[k] * back).to_array(),
            size_angle: size_bits(s[k]),
            look,
            color,
        };
    }
}

/// [`pack_range`] for a system with curves over life, an image or a rotation.
fn looked_range(
    pool: &ParticlePool,
    look: &Look,
    lag: f32,
    first: usize,
    out: &mut [ParticleInstance],
) {
    let positions = pool.positions();
    let velocities = pool.velocities();
    let sizes = pool.sizes();
    let lives = pool.lives();
    let lifetimes = pool.lifetimes();
    let colors = pool.colors();
    let ids = pool.ids();
    for (k, slot) in out.iter_mut().enumerate() {
        let i = first + k;
        let (life, lifetime) = (lives[i], lifetimes[i]);
        let age = lifetime - life;
        let t = 1.0 - (life / lifetime).clamp(0.0, 1.0);
        let (color, size) = looks(look.curves, colors[i], sizes[i], t);
        let angle = look.rotation.map_or(0.0, |r| r.at(ids[i], age));
        let layer = look.image.map_or(look.mask, |(image, frame0)| {
            frame0 + image.frames.start + image.frame_at(t)
        });
        let back = lag.min(age).max(0.0);
        *slot = ParticleInstance {
            position: (positions[i] - velocities[i] * back).to_array(),
            size_angle: pack_size_angle(size, angle),
            look: pack_look(layer, look.additive),
            color,
        };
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

    #[test]
    fn sizes_pack_to_the_bits_of_a_hardware_conversion() {
        let mut x = 1.0e-9f32;
        while x < 70000.0 {
            for v in [x, x * 1.000_123, x * 0.999_877] {
                let want = half::f16::from_f32(v.min(65504.0)).to_bits() as u32;
                assert_eq!(size_bits(v), want, "size {v:e}");
            }
            x *= 1.37;
        }
        assert_eq!(size_bits(0.0), 0);
        assert_eq!(size_bits(-1.0), 0);
        assert_eq!(size_bits(f32::NAN), 0);
        assert_eq!(size_bits(1.0e9), 0x7bff);
    }

    #[test]
    fn angles_wrap_to_a_fraction_of_a_turn() {
        let turn = |a: f32| pack_size_angle(0.0, a) >> 16;
        assert_eq!(turn(0.0), 0);
        assert_eq!(turn(core::f32::consts::PI), 32768);
        assert_eq!(turn(-core::f32::consts::FRAC_PI_2), 49152);
        assert_eq!(turn(5.0 * core::f32::consts::TAU + 1e-3), turn(1e-3));
    }
}
