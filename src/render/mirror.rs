//! The vertex shader's arithmetic on the CPU (tests and the `testing` feature): what a particle
//! is drawn as, from the frame's instances, life words and per-system records, so that tests can
//! check the records say what the components say without a GPU.

use bevy::color::LinearRgba;
use bevy::math::Vec2;

use super::looks::*;
use super::world::{ExtractedParticles, ParticleInstance};
use crate::math::rng::lowbias32;
use crate::sim::ease_of_words;
use bevy::math::curve::Curve;

/// What the vertex shader draws of one particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawnParticle {
    /// Its centre, world units (drawn back along its velocity by the frame's lag).
    pub position: Vec2,
    /// Its side, world units.
    pub size: f32,
    /// Its colour, linear, alpha the opacity (before the texture's).
    pub color: LinearRgba,
    /// The texture-array layer it is drawn with.
    pub layer: u32,
    /// Its angle, radians.
    pub angle: f32,
}

impl ExtractedParticles {
    /// What the vertex shader draws particle `index` (a data index: systems by layer, each in
    /// its pool's order) as, from this frame's instances, life words and table; `None` past the
    /// live particles, or when the instances went straight to the GPU
    /// ([`staged`](Self::staged)).
    pub fn drawn(&self, index: usize) -> Option<DrawnParticle> {
        let instance = self.instances.get(index)?;
        let i = index as u32;
        let entry = self.systems[self.systems.partition_point(|e| e[0] <= i) - 1];
        let mut from = 0;
        let mut life = 0;
        for range in &self.life_ranges {
            if range.contains(&i) {
                life = self.lives[from + (i - range.start) as usize];
            }
            from += range.len();
        }
        let record = &self.records[entry[2] as usize..];
        Some(drawn(instance, life, entry[1], record, self.lag))
    }
}

/// The vertex shader's arithmetic on the CPU: what particle `instance` (with its life word,
/// for a system that has them) is drawn as, in a system with look `bits` whose record starts
/// at `record`, in a frame drawn `lag` behind the simulation.
pub fn drawn(
    instance: &ParticleInstance,
    life: u32,
    bits: u32,
    record: &[u32],
    lag: f32,
) -> DrawnParticle {
    let [x, y] = instance.drawn_position(lag);
    let c = instance.color;
    let srgb = |v: u8| bevy::color::Srgba::gamma_function(v as f32 / 255.0);
    let mut out = DrawnParticle {
        position: Vec2::new(x, y),
        size: instance.size(),
        color: LinearRgba::new(srgb(c[0]), srgb(c[1]), srgb(c[2]), c[3] as f32 / 255.0),
        layer: bits & 255,
        angle: 0.0,
    };
    if bits & LIFE_WORDS == 0 {
        return out;
    }
    let t = (life & 0xffff) as f32 / 65535.0;
    let key = life >> 16;
    let age = f16(instance.size_age >> 16);
    let mut at = 0;
    let word = |k: usize| f32::from_bits(record[k]);
    if bits & ROTATION != 0 {
        let u = |mul: u32, xor: u32| uniform(key, mul, xor);
        let angle = word(0) + word(1) * u(record[4], record[5]);
        out.angle = angle + (word(2) + word(3) * u(record[6], record[7])) * age;
        at += 8;
    }
    if bits & FLIPBOOK != 0 {
        out.layer = record[at] + frame_at(t, record[at + 1], word(at + 2));
        at += 3;
    }
    let mut opacity = 1.0 - t;
    if bits & COLOR != 0 {
        let [r, g, b, a, base] = sample::<5>(&record[at..], t);
        let own = out.color;
        let mix = |tint: f32, own: f32| (tint + own * base).clamp(0.0, 1.0);
        out.color = LinearRgba::new(
            mix(r, own.red),
            mix(g, own.green),
            mix(b, own.blue),
            mix(a, own.alpha),
        );
        at += curve_words(record[at], 5);
    }
    if bits & OPACITY != 0 {
        opacity = sample::<1>(&record[at..], t)[0];
        at += curve_words(record[at], 1);
    }
    out.color.alpha *= opacity.clamp(0.0, 1.0);
    if bits & SIZE != 0 {
        out.size *= sample::<1>(&record[at..], t)[0];
    }
    out
}

/// An f16's value.
fn f16(bits: u32) -> f32 {
    half::f16::from_bits(bits as u16).to_f32()
}

/// The counter draw `uniform(key)` of the draws with these parts (as `CounterRng` makes it).
fn uniform(key: u32, mul: u32, xor: u32) -> f32 {
    (lowbias32(key.wrapping_mul(mul) ^ xor) >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// The flipbook's frame at age fraction `t` (as `ParticleImage::frame_at`).
fn frame_at(t: f32, frames: u32, cycles: f32) -> u32 {
    let k = (t.clamp(0.0, 1.0) * cycles * frames as f32) as u32;
    if cycles <= 1.0 {
        k.min(frames - 1)
    } else {
        k % frames
    }
}

/// Words of a curve with `n` stops of `width` values (and an ease of two words for each way
/// between two stops).
fn curve_words(n: u32, width: usize) -> usize {
    1 + n as usize * (1 + width) + 2 * (n as usize).saturating_sub(1)
}

/// The curve whose words start `curve` at `t`, clamped to its first and last stops.
fn sample<const N: usize>(curve: &[u32], t: f32) -> [f32; N] {
    let n = curve[0] as usize;
    let time = |k: usize| f32::from_bits(curve[1 + k]);
    let value = |k: usize| core::array::from_fn(|j| f32::from_bits(curve[1 + n + k * N + j]));
    if t <= time(0) {
        return value(0);
    }
    if t >= time(n - 1) {
        return value(n - 1);
    }
    let (mut lo, mut hi) = (0, n - 1);
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if time(mid) <= t {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let f = (t - time(lo)) / (time(hi) - time(lo));
    let at = 1 + n * (1 + N) + 2 * lo;
    let f = ease_of_words([curve[at], curve[at + 1]]).sample_clamped(f);
    let (a, b): ([f32; N], [f32; N]) = (value(lo), value(hi));
    core::array::from_fn(|j| a[j] + (b[j] - a[j]) * f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use bevy::asset::Handle;
    use bevy::color::{Color, ColorToComponents, Srgba};
    use bevy::math::curve::easing::{EaseFunction, JumpAt};

    use super::super::images::ParticleImage;
    use super::super::pack::{Curves, Look, pack_life, pack_size_age, pack_velocity};
    use crate::sim::{
        ColorOverLife, LifeColor, OpacityOverLife, ParticleRotation, SizeOverLife, UniformF32,
    };

    /// The shader's arithmetic on a system with every look agrees with the components' own
    /// sampling: so the records say what the components say.
    #[test]
    fn a_record_draws_what_its_components_say() {
        let color = ColorOverLife::new([
            (0.0, LifeColor::OWN),
            (0.3, Color::srgb(1.0, 0.5, 0.0).into()),
            (1.0, Color::srgba(0.1, 0.1, 0.1, 0.5).into()),
        ])
        .and_then(|c| c.with_eases([EaseFunction::CubicIn, EaseFunction::Steps(3, JumpAt::Both)]))
        .unwrap();
        let opacity = OpacityOverLife::new([(0.0, 0.2), (0.5, 1.0), (1.0, 0.0)])
            .and_then(|o| o.with_eases([EaseFunction::BounceOut, EaseFunction::Elastic(9.0)]))
            .unwrap();
        let size = SizeOverLife::new([(0.0, 1.0), (0.8, 3.0)]).unwrap();
        let rotation = ParticleRotation {
            angle: UniformF32::new(-1.0, 2.0),
            spin: UniformF32::new(0.5, 4.0),
        };
        let image = ParticleImage::sheet(Handle::default(), 4, 2)
            .with_frames(1..7)
            .with_cycles(2.0);
        let look = Look {
            mask: 3,
            additive: true,
            image: Some((&image, 10)),
            rotation: Some(&rotation),
            curves: Curves {
                color: Some(&color),
                opacity: Some(&opacity),
                size: Some(&size),
            },
        };
        // Another system's record first, so the offset is not 0.
        let mut records = vec![7; 5];
        let bits = write_record(&look, &mut records);
        assert_eq!(bits & 255, 3);
        assert_eq!(
            bits & !255,
            ADDITIVE | LIFE_WORDS | ROTATION | FLIPBOOK | COLOR | OPACITY | SIZE
        );
        let own = [40u8, 200, 90, 230];
        let points = [
            (0.1, 5, 0.25),
            (0.45, 70_000, 1.5),
            (0.6, 9, 2.0),
            (0.9, 123_456, 3.0),
        ];
        for (t, serial, age) in points {
            let instance = ParticleInstance {
                position: [1.0, 2.0],
                velocity: pack_velocity([0.0, 0.0]),
                size_age: pack_size_age(0.5, age),
                color: own,
            };
            let got = drawn(&instance, pack_life(t, serial), bits, &records[5..], 0.0);
            let own = Srgba::rgba_u8(own[0], own[1], own[2], own[3]);
            let mut want = color.at(own.into(), t);
            let [r, g, b, a] = want.to_f32_array().map(|v| v.clamp(0.0, 1.0));
            want = LinearRgba::new(r, g, b, a * opacity.at(t).clamp(0.0, 1.0));
            let close = (got.color.to_vec4() - want.to_vec4()).abs().max_element();
            assert!(close < 1e-3, "t {t}: {:?} against {want:?}", got.color);
            assert!((got.size - 0.5 * size.at(t)).abs() < 1e-3, "t {t}: size");
            assert!(
                (got.angle - rotation.at(serial, age)).abs() < 1e-4,
                "t {t}: angle"
            );
            assert_eq!(got.layer, 10 + 1 + image.frame_at(t), "t {t}: frame");
        }
    }

    /// A plain system's particle is its own colour at the instance's alpha, upright, its own
    /// size, in its mask.
    #[test]
    fn a_plain_system_draws_the_instance() {
        let mut records = Vec::new();
        let bits = write_record(&Look::default(), &mut records);
        assert!(records.is_empty() && bits & LIFE_WORDS == 0);
        let instance = ParticleInstance {
            position: [1.0, 2.0],
            velocity: pack_velocity([2.0, 0.0]),
            size_age: pack_size_age(0.5, 1.0),
            color: [255, 0, 255, 128],
        };
        let got = drawn(&instance, 0, bits, &records, 0.25);
        assert_eq!(got.position, Vec2::new(0.5, 2.0));
        assert_eq!(got.color, LinearRgba::new(1.0, 0.0, 1.0, 128.0 / 255.0));
        assert_eq!((got.size, got.angle, got.layer), (0.5, 0.0, 0));
    }
}
