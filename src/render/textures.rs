//! The particle alpha masks: generated here, committed as PNGs under `assets/textures/`, and
//! embedded into the renderer's one texture array ([`images`](super::images)), a layer per
//! [`ParticleTexture`] in [`ParticleTexture::ALL`]'s order (so all systems draw in one batch). The soft circle's layer is
//! there for completeness: the shader draws that mask procedurally, which is cheaper than a
//! texture read on a software rasteriser and looks the same.

use bevy::asset::RenderAssetUsages;
use bevy::image::{CompressedImageFormats, Image, ImageSampler, ImageType};
use bevy::render::render_resource::TextureFormat;

use crate::sim::ParticleTexture;

/// Side of each mask in pixels.
pub const MASK_SIZE: u32 = 64;

/// The committed soft-circle mask (layer 0).
pub const SOFT_CIRCLE_PNG: &[u8] = include_bytes!("../../assets/textures/soft_circle.png");
/// The committed snowflake mask (layer 1).
pub const SNOWFLAKE_PNG: &[u8] = include_bytes!("../../assets/textures/snowflake.png");

#[cfg(any(test, feature = "testing"))]
/// A soft round dot: white, alpha falling smoothly from 1 at the centre to 0 at the rim.
pub fn soft_circle(size: u32) -> Vec<u8> {
    mask(size, |x, y| {
        let r = (x * x + y * y).sqrt();
        let t = (1.0 - r).clamp(0.0, 1.0);
        t * t * (3.0 - 2.0 * t)
    })
}

#[cfg(any(test, feature = "testing"))]
/// A six-armed snowflake: arms with side branches and a small core, anti-aliased.
pub fn snowflake(size: u32) -> Vec<u8> {
    let px = 2.0 / size as f32;
    mask(size, |x, y| {
        let r = (x * x + y * y).sqrt();
        if r > 0.98 {
            return 0.0;
        }
        // Fold the plane into one 30° wedge of the six-fold symmetry.
        let a = y.atan2(x).rem_euclid(core::f32::consts::PI / 3.0);
        let a = (a - core::f32::consts::PI / 6.0).abs();
        let (u, v) = (
            r * (core::f32::consts::PI / 6.0 - a).cos(),
            r * (core::f32::consts::PI / 6.0 - a).sin(),
        );
        // Distance to the arm (the wedge's edge line, v = 0) and to two branches.
        let arm = v.abs();
        let branch = |at: f32, len: f32| {
            let (bu, bv) = (u - at, v);
            // A branch leaving the arm at 60°.
            let (c, s) = (0.5f32, 0.866f32);
            let along = bu * c + bv * s;
            let across = (-bu * s + bv * c).abs();
            if (0.0..len).contains(&along) {
                across
            } else {
                f32::INFINITY
            }
        };
        let d = arm.min(branch(0.45, 0.3)).min(branch(0.7, 0.2));
        let width = 0.07 * (1.0 - 0.5 * r);
        let line = ((width - d) / px + 0.5).clamp(0.0, 1.0);
        let core = ((0.18 - r) / px + 0.5).clamp(0.0, 1.0);
        line.max(core)
    })
}

#[cfg(any(test, feature = "testing"))]
/// White RGBA pixels with alpha `f(x, y)` for `x, y` in `-1..1` at pixel centres.
fn mask(size: u32, f: impl Fn(f32, f32) -> f32) -> Vec<u8> {
    let mut out = Vec::with_capacity((size * size * 4) as usize);
    for j in 0..size {
        for i in 0..size {
            let x = (i as f32 + 0.5) / size as f32 * 2.0 - 1.0;
            let y = 1.0 - (j as f32 + 0.5) / size as f32 * 2.0;
            let a = (f(x, y).clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
            out.extend_from_slice(&[255, 255, 255, a]);
        }
    }
    out
}

/// Decodes a committed mask PNG into RGBA8 pixels.
pub fn decode(png: &[u8]) -> Vec<u8> {
    let image = Image::from_buffer(
        png,
        ImageType::Extension("png"),
        CompressedImageFormats::NONE,
        false,
        ImageSampler::linear(),
        RenderAssetUsages::MAIN_WORLD,
    )
    .expect("the committed particle masks are valid PNGs");
    let image = if image.texture_descriptor.format == TextureFormat::Rgba8Unorm {
        image
    } else {
        image
            .convert(TextureFormat::Rgba8Unorm)
            .expect("the masks convert to RGBA8")
    };
    image.data.expect("decoded image has pixels")
}

/// The committed PNG of a mask.
pub fn mask_png(texture: ParticleTexture) -> &'static [u8] {
    match texture {
        ParticleTexture::SoftCircle => SOFT_CIRCLE_PNG,
        ParticleTexture::Snowflake => SNOWFLAKE_PNG,
    }
}
