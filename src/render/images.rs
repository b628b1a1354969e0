//! The game's own images for particles: a picture, or the frames of a sprite sheet played over
//! life (a flipbook). Every frame becomes a layer of the renderer's one texture array, after the
//! built-in masks, so systems with images still draw in the same batch.
//!
//! The array is rebuilt in the main world (`PostUpdate`) when the set of images in use changes
//! or one finishes loading; until then a system draws with its [`ParticleTexture`] mask.

use core::ops::Range;

use bevy::asset::RenderAssetUsages;
use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use bevy::render::render_resource::{Extent3d, TextureDimension, TextureFormat};
use image::RgbaImage;
use image::imageops::{self, FilterType};

use super::textures;
use crate::sim::ParticleTexture;

/// Side, in pixels, of every layer of the texture array: game images are resized to it (a
/// 128-pixel layer is sharp for particles up to about that size on screen).
pub const LAYER_SIZE: u32 = 128;

/// Layers the array can hold (the instance keeps the layer in 8 bits).
pub const MAX_LAYERS: u32 = 256;

/// A game image drawn for a system's particles instead of its mask: the image's colours times
/// the particle's colour, its alpha times the particle's opacity. A sprite sheet of
/// `grid.x × grid.y` frames (row-major, top-left first) plays `frames` over each particle's life,
/// `cycles` times; a single picture is a 1×1 grid.
#[derive(Component, Debug, Clone, PartialEq, Reflect)]
#[reflect(Component)]
pub struct ParticleImage {
    /// The image (any format `bevy_image` converts to RGBA8).
    pub image: Handle<Image>,
    /// Columns and rows of frames.
    pub grid: UVec2,
    /// The frames played, as indices into the sheet.
    pub frames: Range<u32>,
    /// How many times the frames play over a life (1: once, birth to death).
    pub cycles: f32,
}

impl ParticleImage {
    /// One picture for the whole life.
    pub fn new(image: Handle<Image>) -> Self {
        Self::sheet(image, 1, 1)
    }

    /// Every frame of a `columns × rows` sheet, once over a life.
    pub fn sheet(image: Handle<Image>, columns: u32, rows: u32) -> Self {
        Self {
            image,
            grid: UVec2::new(columns, rows),
            frames: 0..columns * rows,
            cycles: 1.0,
        }
    }

    /// Plays only `frames` of the sheet.
    pub fn with_frames(mut self, frames: Range<u32>) -> Self {
        self.frames = frames;
        self
    }

    /// Plays the frames `cycles` times over a life.
    pub fn with_cycles(mut self, cycles: f32) -> Self {
        self.cycles = cycles;
        self
    }

    /// The frame (an index into [`frames`](Self::frames)) shown at age fraction `t`.
    pub fn frame_at(&self, t: f32) -> u32 {
        let n = self.frames.len().max(1) as u32;
        let k = (t.clamp(0.0, 1.0) * self.cycles * n as f32) as u32;
        if self.cycles <= 1.0 {
            k.min(n - 1)
        } else {
            k % n
        }
    }

    fn check(&self) -> Result<(), String> {
        let cells = self.grid.x.saturating_mul(self.grid.y);
        if cells == 0 {
            return Err(format!(
                "ParticleImage::grid must be at least 1×1, got {}",
                self.grid
            ));
        }
        if self.frames.is_empty() || self.frames.end > cells {
            return Err(format!(
                "ParticleImage::frames must be a non-empty range within the sheet's {cells} frames, got {:?}",
                self.frames
            ));
        }
        if !(self.cycles.is_finite() && self.cycles > 0.0) {
            return Err(format!(
                "ParticleImage::cycles must be finite and greater than zero, got {}",
                self.cycles
            ));
        }
        Ok(())
    }
}

/// Where each game image's frames are in the texture array (main world; the extraction reads
/// it).
#[derive(Resource, Default, Debug)]
pub struct ImageLayers {
    /// First layer of each (image, grid) in the array.
    placed: HashMap<(AssetId<Image>, UVec2), u32>,
    /// What the array was last built from (in order), to see when it must change.
    built_from: Vec<(AssetId<Image>, UVec2)>,
    /// Images refused (unreadable format, no room), reported once each, until the image changes.
    refused: HashMap<(AssetId<Image>, UVec2), String>,
}

impl ImageLayers {
    /// The texture-array layer of frame 0 of `image`'s sheet, or `None` while the image is not
    /// in the array (not loaded, refused, or with bad settings).
    pub fn first_layer(&self, image: &ParticleImage) -> Option<u32> {
        image.check().ok()?;
        self.placed.get(&(image.image.id(), image.grid)).copied()
    }

    /// The texture-array layer a particle of a system with `image` shows at age fraction `t`
    /// (see [`first_layer`](Self::first_layer)).
    pub fn layer(&self, image: &ParticleImage, t: f32) -> Option<u32> {
        Some(self.first_layer(image)? + image.frames.start + image.frame_at(t))
    }
}

/// `PostUpdate`: rebuilds the texture array when the images in use change, load or are
/// modified (hot reload). A component with bad settings is reported when it is added or changed
/// and drawn with its mask.
pub(crate) fn update_image_layers(
    systems: Query<Ref<ParticleImage>>,
    masks: Res<super::world::ParticleMasks>,
    mut events: MessageReader<AssetEvent<Image>>,
    mut images: ResMut<Assets<Image>>,
    mut layers: ResMut<ImageLayers>,
) {
    let mut modified = false;
    for event in events.read() {
        if let AssetEvent::Modified { id } | AssetEvent::LoadedWithDependencies { id } = *event {
            // Read first, written only for an image the particles use: a game that edits
            // another image every frame must not make every frame repack its particles.
            if layers.refused.keys().any(|key| key.0 == id) {
                layers.refused.retain(|key, _| key.0 != id);
            }
            modified |= layers.built_from.iter().any(|key| key.0 == id);
        }
    }
    let mut wanted: Vec<(AssetId<Image>, UVec2)> = Vec::new();
    for image in &systems {
        let key = (image.image.id(), image.grid);
        if let Err(e) = image.check() {
            if image.is_changed() {
                error!("bevy_ips: {e}; the system draws with its mask");
            }
            continue;
        }
        if layers.refused.contains_key(&key) || wanted.contains(&key) {
            continue;
        }
        if images.get(key.0).is_some_and(|i| i.data.is_some()) {
            wanted.push(key);
        }
    }
    if wanted == layers.built_from && !modified {
        return;
    }
    let mut frames: Vec<RgbaImage> = ParticleTexture::ALL
        .iter()
        .map(|&t| mask_layer(t))
        .collect();
    let mut placed = HashMap::default();
    for &key in &wanted {
        let result = sheet_frames(images.get(key.0).expect("checked above"), key.1);
        match result {
            Ok(f) if frames.len() + f.len() <= MAX_LAYERS as usize => {
                placed.insert(key, frames.len() as u32);
                frames.extend(f);
            }
            Ok(f) => refuse(
                &mut layers,
                key,
                format!(
                    "its {} frames do not fit in the {MAX_LAYERS} layers",
                    f.len()
                ),
            ),
            Err(e) => refuse(&mut layers, key, e),
        }
    }
    if let Some(mut array) = images.get_mut(&masks.0) {
        *array = array_of(&frames);
    }
    layers.placed = placed;
    layers.built_from = wanted;
}

fn refuse(layers: &mut ImageLayers, key: (AssetId<Image>, UVec2), why: String) {
    error!(
        "bevy_ips: particle image {:?}: {why}; the system draws with its mask",
        key.0
    );
    layers.refused.insert(key, why);
}

/// A built-in mask as an array layer.
fn mask_layer(texture: ParticleTexture) -> RgbaImage {
    let size = textures::MASK_SIZE;
    let pixels = textures::decode(textures::mask_png(texture));
    let mask = RgbaImage::from_raw(size, size, pixels).expect("a square RGBA8 mask");
    imageops::resize(&mask, LAYER_SIZE, LAYER_SIZE, FilterType::Triangle)
}

/// The frames of `image` cut as a `grid` sheet, each resized to a layer.
fn sheet_frames(image: &Image, grid: UVec2) -> Result<Vec<RgbaImage>, String> {
    let rgba = match image.texture_descriptor.format {
        TextureFormat::Rgba8UnormSrgb | TextureFormat::Rgba8Unorm => image.clone(),
        other => image
            .convert(TextureFormat::Rgba8UnormSrgb)
            .ok_or_else(|| format!("its format {other:?} cannot be read as RGBA8"))?,
    };
    let (w, h) = (rgba.width(), rgba.height());
    let sheet = RgbaImage::from_raw(w, h, rgba.data.unwrap_or_default())
        .ok_or_else(|| "it has no pixel data in the main world".to_string())?;
    let (fw, fh) = (w / grid.x, h / grid.y);
    if fw == 0 || fh == 0 {
        return Err(format!("a {w}×{h} image cannot be cut into a {grid} grid"));
    }
    Ok((0..grid.y)
        .flat_map(|row| (0..grid.x).map(move |col| (col, row)))
        .map(|(col, row)| {
            let frame = imageops::crop_imm(&sheet, col * fw, row * fh, fw, fh).to_image();
            imageops::resize(&frame, LAYER_SIZE, LAYER_SIZE, FilterType::Triangle)
        })
        .collect())
}

/// The texture array of `layers` (sRGB, so game images sample in linear light; the white masks
/// are the same either way).
pub(crate) fn array_of(layers: &[RgbaImage]) -> Image {
    let data: Vec<u8> = layers
        .iter()
        .flat_map(|l| l.as_raw().iter().copied())
        .collect();
    let mut image = Image::new(
        Extent3d {
            width: LAYER_SIZE,
            height: LAYER_SIZE * layers.len() as u32,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        data,
        TextureFormat::Rgba8UnormSrgb,
        RenderAssetUsages::RENDER_WORLD,
    );
    image.sampler = bevy::image::ImageSampler::linear();
    image
        .reinterpret_stacked_2d_as_array(layers.len() as u32)
        .expect("square layers stacked vertically");
    image
}

/// The array of the built-in masks only (before any game image).
pub(crate) fn mask_array() -> Image {
    let layers: Vec<RgbaImage> = ParticleTexture::ALL
        .iter()
        .map(|&t| mask_layer(t))
        .collect();
    array_of(&layers)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flipbook_plays_its_frames_over_life() {
        let sheet = ParticleImage::sheet(Handle::default(), 4, 2).with_frames(2..6);
        let shown: Vec<u32> = [0.0, 0.24, 0.26, 0.5, 0.99, 1.0]
            .iter()
            .map(|&t| sheet.frame_at(t))
            .collect();
        assert_eq!(shown, [0, 0, 1, 2, 3, 3]);
        let twice = sheet.clone().with_cycles(2.0);
        assert_eq!(twice.frame_at(0.5), 0);
        assert_eq!(twice.frame_at(0.9), 3);
        assert!(sheet.check().is_ok());
        let bad = ParticleImage::sheet(Handle::default(), 2, 2).with_frames(3..5);
        assert!(bad.check().unwrap_err().contains("3..5"));
        let bad = ParticleImage::new(Handle::default()).with_cycles(f32::NAN);
        assert!(bad.check().unwrap_err().contains("cycles"));
    }

    #[test]
    fn sheet_frames_are_cut_row_major() {
        // A 2×1 sheet: left half red, right half blue.
        let mut pixels = Vec::new();
        for _y in 0..4 {
            for x in 0..8 {
                pixels.extend(if x < 4 {
                    [255, 0, 0, 255]
                } else {
                    [0, 0, 255, 255]
                });
            }
        }
        let image = Image::new(
            Extent3d {
                width: 8,
                height: 4,
                depth_or_array_layers: 1,
            },
            TextureDimension::D2,
            pixels,
            TextureFormat::Rgba8UnormSrgb,
            RenderAssetUsages::all(),
        );
        let frames = sheet_frames(&image, UVec2::new(2, 1)).unwrap();
        assert_eq!(frames.len(), 2);
        assert_eq!(frames[0].get_pixel(64, 64).0, [255, 0, 0, 255]);
        assert_eq!(frames[1].get_pixel(64, 64).0, [0, 0, 255, 255]);
        let err = sheet_frames(&image, UVec2::new(16, 1)).unwrap_err();
        assert!(err.contains("8×4") && err.contains("16"), "{err}");
    }
}
