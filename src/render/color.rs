//! sRGB ↔ linear for the instance colours, by table: the pools keep 8-bit sRGB, the colour
//! curves mix in linear, and a transfer function per channel per particle per frame would cost
//! more than the rest of extraction. The tables are built once with `bevy_color`'s functions.

use std::sync::LazyLock;

use bevy::color::{LinearRgba, Srgba};

/// Steps of the linear → sRGB table (12 bits: below one 8-bit sRGB level everywhere but the
/// darkest few, where the difference is invisible).
const STEPS: usize = 4096;

struct Tables {
    to_linear: [f32; 256],
    to_srgb: Vec<u8>,
}

static TABLES: LazyLock<Tables> = LazyLock::new(|| Tables {
    to_linear: core::array::from_fn(|v| Srgba::gamma_function(v as f32 / 255.0)),
    to_srgb: (0..STEPS)
        .map(|k| {
            let v = Srgba::gamma_function_inverse(k as f32 / (STEPS - 1) as f32);
            (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
        })
        .collect(),
});

/// An 8-bit sRGB colour with alpha as linear RGB (alpha kept as is, 0..1).
pub fn to_linear(c: [u8; 4]) -> LinearRgba {
    let t = &TABLES.to_linear;
    LinearRgba::new(
        t[c[0] as usize],
        t[c[1] as usize],
        t[c[2] as usize],
        c[3] as f32 / 255.0,
    )
}

/// A linear colour as 8-bit sRGB with alpha, every channel clamped to 0..1.
pub fn to_srgb8(c: LinearRgba) -> [u8; 4] {
    let t = &TABLES.to_srgb;
    let q = |v: f32| t[(v.clamp(0.0, 1.0) * (STEPS - 1) as f32 + 0.5) as usize];
    [
        q(c.red),
        q(c.green),
        q(c.blue),
        (c.alpha.clamp(0.0, 1.0) * 255.0 + 0.5) as u8,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tables_round_trip_every_srgb_level() {
        for v in 0..=255u8 {
            let c = [v, v, 255 - v, v];
            let back = to_srgb8(to_linear(c));
            for k in 0..4 {
                assert!(back[k].abs_diff(c[k]) <= 1, "{c:?} came back as {back:?}");
            }
        }
        let grey = LinearRgba::from(Srgba::new(128.0 / 255.0, 0.5, 0.5, 1.0));
        assert!((to_linear([128, 128, 128, 255]).red - grey.red).abs() < 1e-4);
    }
}
