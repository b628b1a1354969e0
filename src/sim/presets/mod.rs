//! Ready-made particle systems as [`Preset`]s a game spawns in one call and tunes with builder
//! methods, in pixels for a 1280 × 720 `Camera2d` (the default [`IpsConfig`](crate::IpsConfig)'s
//! world).
//!
//! They are the thesis's systems ([`thesis`]) at [`PIXELS_PER_THESIS_UNIT`] pixels a unit:
//! every length, speed and acceleration times 360, every time and rate as the thesis has it.

use bevy::prelude::*;

use super::emitter::{Emitter, EmitterShape};
pub use super::preset::Preset;

pub mod thesis;

/// Pixels per thesis unit: the thesis world (x in ±16/9, y in ±1) fills a 1280 × 720 window.
pub const PIXELS_PER_THESIS_UNIT: f32 = 360.0;

/// Fire rising from (0, −288), 400 flames a second, 4–11 px across, living 3–10 s: the
/// thesis's [`thesis::fire`] in pixels.
pub fn fire() -> Preset {
    thesis::fire().scaled(PIXELS_PER_THESIS_UNIT)
}

/// Rain falling from the top edge of `bounds` (pixels), 200 drops a second under a gravity of
/// 288 px/s²: the thesis's [`thesis::rain`] in pixels.
pub fn rain(bounds: Rect) -> Preset {
    with_pixel_emitter(thesis::rain(bounds))
}

/// Snow drifting down from the top edge of `bounds` (pixels), 50 flakes a second, 7–14 px
/// across: the thesis's [`thesis::snow`] in pixels.
pub fn snow(bounds: Rect) -> Preset {
    with_pixel_emitter(thesis::snow(bounds))
}

/// Steam, with no emitter (reactions make it): rising 36–72 px/s for 1–3 s; the thesis's
/// [`thesis::steam`] in pixels.
pub fn steam() -> Preset {
    thesis::steam().scaled(PIXELS_PER_THESIS_UNIT)
}

/// A `capacity` pool emitting `rate` a second uniformly over `bounds` (pixels), drifting up to
/// 36 px/s for 30 s: the thesis's [`thesis::random`] in pixels.
pub fn random(
    name: &'static str,
    bounds: Rect,
    capacity: usize,
    rate: f32,
    color: Color,
) -> Preset {
    with_pixel_emitter(thesis::random(name, bounds, capacity, rate, color))
}

/// A pool of `n` filled at once over `bounds` (pixels), bouncing at the world's edge: the
/// thesis's [`thesis::soup`] in pixels.
pub fn soup(name: &'static str, bounds: Rect, n: usize, color: Color) -> Preset {
    with_pixel_emitter(thesis::soup(name, bounds, n, color))
}

/// A thesis preset whose emitter was made from bounds in pixels already: everything else in
/// pixels, the emitter as it is.
fn with_pixel_emitter(mut p: Preset) -> Preset {
    let emitter = p.emitter.take();
    p = p.scaled(PIXELS_PER_THESIS_UNIT);
    p.emitter = emitter;
    p
}

/// An emitter along the top edge of `bounds` at `rate` per second (place it at the origin).
pub fn top_edge(bounds: Rect, rate: f32) -> Emitter {
    emitter(
        EmitterShape::Line {
            start: Vec2::new(bounds.min.x, bounds.max.y),
            end: Vec2::new(bounds.max.x, bounds.max.y),
        },
        rate,
    )
}

/// An emitter whose rate is checked when the preset is spawned ([`Preset::validate`]), so that a
/// scaled-up scene reports a bad rate as an error instead of panicking while it is built.
fn emitter(shape: EmitterShape, rate: f32) -> Emitter {
    let mut e = Emitter::new(shape, 0.0);
    e.rate = rate;
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pixel_presets_are_the_thesis_ones_times_360() {
        let (px, th) = (fire(), thesis::fire());
        assert_eq!(px.template.size.min, th.template.size.min * 360.0);
        assert_eq!(px.template.lifetime, th.template.lifetime);
        assert_eq!(px.emitter.unwrap().1, Vec2::new(0.0, -288.0));
        let b = Rect::new(-640.0, -360.0, 640.0, 360.0);
        let (e, at) = rain(b).emitter.unwrap();
        assert_eq!(at, Vec2::ZERO);
        assert_eq!(e.shape, top_edge(b, 0.0).shape);
        let g = rain(b).acceleration.unwrap().0;
        assert!((g.y + 288.0).abs() < 1e-3, "{g}");
    }
}
