//! What the vertex shader knows of a whole system, and what it makes of a particle with it.
//!
//! Each drawn system has an entry in the per-system table (its first particle, its look bits,
//! where its record is) and, when it turns its particles, plays a flipbook or has curves over
//! life, a record: the rotation's draws, the flipbook's frames and each curve's stops. Its
//! particles then also have a life word each (the age fraction and the rotation key), and the
//! shader evaluates rotation, flipbook and curves from those: the CPU's work per particle stays
//! a copy. The shader's arithmetic on the CPU, for tests and tools, is in `mirror`.

use bevy::math::curve::cores::UnevenCore;
use bevy::math::curve::easing::EaseFunction;

use super::pack::Look;
use crate::sim::{LifeColor, ParticleRibbon, ParticleRotation, ease_words};

/// Look bit: the premultiplied colour's alpha is written as 0 (additive blending).
pub const ADDITIVE: u32 = 1 << 8;
/// Look bit: the system's particles have life words (every bit from here on needs them).
pub const LIFE_WORDS: u32 = 1 << 9;
/// Look bit: the record starts with the rotation's draws.
pub const ROTATION: u32 = 1 << 10;
/// Look bit: the record has a flipbook (its first layer, frame count and cycles).
pub const FLIPBOOK: u32 = 1 << 11;
/// Look bit: the record has a colour curve.
pub const COLOR: u32 = 1 << 12;
/// Look bit: the record has an opacity curve.
pub const OPACITY: u32 = 1 << 13;
/// Look bit: the record has a size curve.
pub const SIZE: u32 = 1 << 14;
/// Look bit: drawn as ribbons (bits 16–31 the taper, unorm over `0..=0.5`; the entry's last
/// word where the chain words start after the order).
pub const RIBBON: u32 = 1 << 15;

/// Writes `look`'s record at the end of `records` and gives the system's look bits: bits 0–7
/// the mask's layer, then [`ADDITIVE`] and the flags of what the record holds, in its order.
pub(crate) fn write_record(look: &Look, records: &mut Vec<u32>) -> u32 {
    let mut bits = look.mask.min(255) | if look.additive { ADDITIVE } else { 0 };
    let f = |v: f32| v.to_bits();
    if let Some(r) = look.rotation {
        bits |= ROTATION;
        let [(am, ax), (sm, sx)] = ParticleRotation::draws().map(|d| d.parts());
        let (a, s) = (r.angle, r.spin);
        records.extend([f(a.min), f(a.max - a.min), f(s.min), f(s.max - s.min)]);
        records.extend([am, ax, sm, sx]);
    }
    if let Some((image, frame0)) = look.image {
        bits |= FLIPBOOK;
        let frames = image.frames.len().max(1) as u32;
        records.extend([frame0 + image.frames.start, frames, f(image.cycles)]);
    }
    if let Some(c) = look.curves.color {
        bits |= COLOR;
        write_curve(&c.0, &c.1, records, |s: &LifeColor| {
            let t = s.tint;
            [t.red, t.green, t.blue, t.alpha, s.base]
        });
    }
    if let Some(o) = look.curves.opacity {
        bits |= OPACITY;
        write_curve(&o.0, &o.1, records, |v: &f32| [*v]);
    }
    if let Some(s) = look.curves.size {
        bits |= SIZE;
        write_curve(&s.0, &s.1, records, |v: &f32| [*v]);
    }
    if look.has_life_words() {
        bits |= LIFE_WORDS;
    }
    bits
}

/// A curve's words: its stop count, its times, then each stop's `N` values, then the ease of
/// each way between two stops (two words each, [`ease_words`]; linear where it has none).
fn write_curve<T, const N: usize>(
    core: &UnevenCore<T>,
    eases: &[EaseFunction],
    out: &mut Vec<u32>,
    values: impl Fn(&T) -> [f32; N],
) {
    let n = core.times.len();
    out.push(n as u32);
    out.extend(core.times.iter().map(|t| t.to_bits()));
    out.extend(core.samples.iter().flat_map(&values).map(f32::to_bits));
    let linear = [0, 0];
    for k in 0..n.saturating_sub(1) {
        let words = eases.get(k).and_then(ease_words).unwrap_or(linear);
        out.extend(words);
    }
}

/// A system's last table word and the look bits it adds. For ribbons: where their chain words
/// start (`chains`, advanced past this system's `len`), and [`RIBBON`]
/// with the taper (bits 16–31, unorm over `0..=0.5`). For a liquid: its `spread`.
pub(crate) fn last_word(
    ribbon: Option<&ParticleRibbon>,
    spread: Option<f32>,
    len: u32,
    chains: &mut u32,
) -> (u32, u32) {
    match ribbon {
        Some(r) => {
            let taper = (r.taper.clamp(0.0, 0.5) * 2.0 * 65535.0).round() as u32;
            *chains += len;
            (RIBBON | taper << 16, *chains - len)
        }
        None => (0, spread.map_or(0, f32::to_bits)),
    }
}
