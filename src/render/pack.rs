//! Packing: each particle into the 20 bytes the GPU reads, one sequential pass over a pool's
//! arrays (in parallel chunks), branch-free and vectorised: a copy with the age's opacity.
//! Each instance holds the tick's state (place, velocity, age): the vertex shader draws it back
//! along its velocity by the frame's interpolation lag, so a frame without a tick packs
//! nothing. What is the same for a whole system is its entry and record in a small per-system
//! table ([`looks`](super::looks)); a system that turns its particles, plays a flipbook or has
//! curves over life also has a 4-byte [life word](pack_life) a particle, from which the shader
//! evaluates them.

use bevy::math::Vec2;

use super::images::ParticleImage;
use super::world::ParticleInstance;
use crate::math::par::for_chunks_mut;
use crate::sim::{ColorOverLife, OpacityOverLife, ParticlePool, ParticleRotation, SizeOverLife};

impl ParticleInstance {
    #[cfg(any(test, feature = "testing"))]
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

    #[cfg(any(test, feature = "testing"))]
    /// The drawn size, world units.
    pub fn size(&self) -> f32 {
        half::f16::from_bits(self.size_age as u16).to_f32()
    }
}

/// A value as f16 bits for what is drawn (a size, a velocity, an age): the magnitude truncated
/// to f16 (at most one f16 step, 1/1024 of it, toward zero), saturating at 65504, and 0 below
/// f16's smallest normal (2⁻¹⁴, far below a pixel) or for NaN; the sign kept. A few
/// A particle's life word: its age fraction `t = 1 − life/lifetime` in bits 0–15 (unorm, so
/// 0 and 1 exactly) and its rotation key (the spawn serial's low 16 bits) in bits 16–31.
#[inline(always)]
pub fn pack_life(t: f32, serial: u32) -> u32 {
    // NaN converts to 0; the clamp keeps the rounding inside 16 bits.
    ((t.clamp(0.0, 1.0) * 65535.0 + 0.5) as u32) | (serial << 16)
}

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

impl Look<'_> {
    /// Whether each particle has a life word (for an angle, a flipbook frame or a curve).
    pub fn has_life_words(&self) -> bool {
        let c = &self.curves;
        self.image.is_some()
            || self.rotation.is_some()
            || c.color.is_some()
            || c.opacity.is_some()
            || c.size.is_some()
    }
}

/// Writes the instances of `pool` into `out` (one per live particle) in the pool's order, drawn
/// with `look`.
pub(crate) fn fill_pool(out: &mut [ParticleInstance], pool: &ParticlePool, look: &Look) {
    debug_assert_eq!(out.len(), pool.len());
    for_chunks_mut(out, |first, chunk| pack_range(pool, look, first, chunk));
}

/// Writes the life words of `pool`'s particles into `out` (one per live particle), for a system
/// that [`Look::has_life_words`].
pub(crate) fn fill_lives(out: &mut [u32], pool: &ParticlePool) {
    debug_assert_eq!(out.len(), pool.len());
    for_chunks_mut(out, |first, chunk| life_range(pool, first, chunk));
}

/// The instances of particles `first..first + out.len()` of `pool` into `out`: each the
/// particle's place, velocity, size and age, and its colour, at the opacity of its age unless
/// the system has life words (then the shader applies the opacity).
pub(super) fn pack_range(
    pool: &ParticlePool,
    look: &Look,
    first: usize,
    out: &mut [ParticleInstance],
) {
    let end = first + out.len();
    let arrays = PlainArrays {
        p: &pool.positions()[first..end],
        v: &pool.velocities()[first..end],
        s: &pool.sizes()[first..end],
        c: &pool.colors()[first..end],
        l: &pool.lives()[first..end],
        lt: &pool.lifetimes()[first..end],
    };
    if look.has_life_words() {
        plain_kernel::<false>(&arrays, out);
    } else {
        plain_kernel::<true>(&arrays, out);
    }
    if let Some((slots, links)) = pool.drawn_anchors() {
        let moves = |k: u16| slots.get(k as usize).map(|s| s.drawn);
        for (i, o) in out.iter_mut().enumerate() {
            if let Some(m) = moves(links[first + i]).filter(|m| !m.is_still()) {
                o.position = m.point(arrays.p[i]).to_array();
                o.velocity = pack_velocity(m.velocity(arrays.v[i]).to_array());
            }
        }
    }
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
    /// [`pack_range`]'s loop, a [`BLOCK`] at a time: branch-free, so that the wide versions
    /// pack several particles at once. `FADE`: alpha times the opacity of the age.
    fn plain_kernel<const FADE: bool>(a: &PlainArrays, out: &mut [ParticleInstance]) {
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
                let opacity = if FADE { (l[k] / lt[k]).clamp(0.0, 1.0) } else { 1.0 };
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

crate::math::simd::dispatch! {
    /// The life words of particles `first..first + out.len()` of `pool` ([`pack_life`]).
    fn life_range(pool: &ParticlePool, first: usize, out: &mut [u32]) {
        let end = first + out.len();
        let (l, lt) = (&pool.lives()[first..end], &pool.lifetimes()[first..end]);
        let ids = &pool.ids()[first..end];
        for k in 0..out.len() {
            out[k] = pack_life(1.0 - l[k] / lt[k], ids[k]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::time::Duration;

    use bevy::prelude::*;

    use crate::render::settings::ParticleRenderSettings;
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
    fn a_local_particle_is_drawn_with_its_anchor_as_the_game_moved_it() {
        let mut pool = ParticlePool::new(4);
        let slot = pool.claim_anchor(
            Entity::PLACEHOLDER,
            crate::sim::Pose::new(Vec2::ZERO, Vec2::X),
        );
        let particle = Particle {
            position: Vec2::new(10.0, 0.0),
            velocity: Vec2::new(5.0, 0.0),
            size: 1.0,
            life: 0.5,
            lifetime: 1.0,
            color: [255; 4],
        };
        pool.spawn_with_anchor(slot.unwrap());
        pool.spawn(particle);
        pool.spawn_with_anchor(u16::MAX);
        pool.spawn(particle);
        // Between ticks the game moved the anchor up 100 and turned it a quarter.
        let drawn = crate::sim::Pose::new(Vec2::new(0.0, 100.0), Vec2::Y);
        pool.set_drawn_anchors(|_| Some(drawn));
        let mut out = vec![ParticleInstance::default(); 2];
        fill_pool(&mut out, &pool, &Look::default());
        let at = |k: usize, lag| Vec2::from(out[k].drawn_position(lag));
        assert!((at(0, 0.0) - Vec2::new(0.0, 110.0)).length() < 1e-4);
        // Drawn back along its velocity turned with the anchor.
        assert!((at(0, 0.5) - Vec2::new(0.0, 107.5)).length() < 1e-2);
        assert_eq!(at(1, 0.0), Vec2::new(10.0, 0.0), "a world particle stays");
        pool.set_drawn_anchors(|_| Some(crate::sim::Pose::new(Vec2::ZERO, Vec2::X)));
        fill_pool(&mut out, &pool, &Look::default());
        assert_eq!(Vec2::from(out[0].drawn_position(0.0)), Vec2::new(10.0, 0.0));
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
    fn life_words_hold_the_age_fraction_and_the_key() {
        assert_eq!(pack_life(0.0, 7), 7 << 16);
        assert_eq!(pack_life(1.0, 0x1_0003) & 0xffff, 0xffff);
        assert_eq!(
            pack_life(0.5, 0x1_0003) >> 16,
            3,
            "the serial's low 16 bits"
        );
        assert_eq!(pack_life(0.5, 0) & 0xffff, 32768);
        for bad in [-1.0, f32::NAN] {
            assert_eq!(pack_life(bad, 0), 0, "{bad}");
        }
        assert_eq!(pack_life(2.0, 0), 0xffff);
    }
}
