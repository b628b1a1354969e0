//! The liquid look ([`ParticleLiquid`]): a system drawn as one continuous surface.
//!
//! For each liquid layer in use (a distinct [`ParticleLayer`] z among the liquid systems, at
//! most [`MAX_LIQUID_LAYERS`]) the main world keeps an offscreen `Camera2d` ([`LiquidCamera`])
//! that follows the game's camera and renders into a half-resolution half-float image: the
//! particle pass, specialised for it, adds each liquid particle's soft disk there (its colour
//! weighted, and the weight in alpha). In the game's own views the liquid systems are left out
//! of the batch, and one full-screen triangle per layer (`gpu`) draws the sum where it reaches
//! the threshold. One extra render pass per liquid layer, and nothing at all without one.

mod gpu;

use bevy::camera::visibility::RenderLayers;
use bevy::camera::{
    CameraProjection, CameraUpdateSystems, Hdr, OrthographicProjection, RenderTarget, ScalingMode,
};
use bevy::core_pipeline::tonemapping::{DebandDither, Tonemapping};
use bevy::prelude::*;
use bevy::render::extract_component::{ExtractComponent, ExtractComponentPlugin};
use bevy::render::render_resource::{Extent3d, TextureFormat};
use bevy::render::view::Msaa;
use bevy::render::{Extract, ExtractSchedule, Render, RenderApp, RenderSystems};
use bevy::transform::TransformSystems;

use super::ParticleRenderSettings;
use crate::sim::{LIQUID_RENDER_LAYER, ParticleLayer, ParticleLiquid, ParticlePool};

/// The most liquid layers drawn with their own pass; liquid systems on further layers join
/// the last one's.
pub const MAX_LIQUID_LAYERS: usize = 4;

/// The offscreen target's size as a share of the followed camera's (each axis).
const RESOLUTION: f32 = 0.5;

/// Marks the offscreen camera of liquid layer `slot` (render world: its view draws only that
/// layer's liquid systems, as soft disks).
#[derive(Component, Clone, Copy, Debug, ExtractComponent)]
pub struct LiquidCamera {
    /// The layer's index among the liquid layers in use (by rising z).
    pub slot: u8,
}

/// One liquid layer: its z, its threshold (the lowest of its systems'), the image its camera
/// renders into and the camera.
#[derive(Clone, Debug)]
pub(crate) struct LiquidLayer {
    pub z: f32,
    pub threshold: f32,
    pub image: Handle<Image>,
    pub camera: Entity,
}

/// The liquid layers in use this frame, by rising z.
#[derive(Resource, Default, Debug)]
pub(crate) struct LiquidLayers(pub Vec<LiquidLayer>);

impl LiquidLayers {
    /// The slot a liquid system at layer z `z` draws in (the last one for a layer past
    /// [`MAX_LIQUID_LAYERS`]); `None` when there is no layer yet (its first frame).
    pub fn slot_of(&self, z: f32) -> Option<u8> {
        let last = self.0.len().checked_sub(1)?;
        let k = self.0.iter().position(|l| l.z == z).unwrap_or(last);
        Some(k as u8)
    }
}

/// Sets the liquid look up in `app` (its render sub-app given).
pub(super) fn setup(app: &mut App, shader: Handle<Shader>) {
    app.init_resource::<LiquidLayers>()
        .add_plugins(ExtractComponentPlugin::<LiquidCamera>::default())
        .add_systems(
            PostUpdate,
            sync_liquid_cameras
                .before(CameraUpdateSystems)
                .before(TransformSystems::Propagate),
        );
    let render_app = app.sub_app_mut(RenderApp);
    render_app
        .insert_resource(gpu::LiquidShader(shader))
        .init_resource::<gpu::ExtractedLiquids>()
        .init_resource::<gpu::LiquidGpu>()
        .init_resource::<bevy::render::render_resource::SpecializedRenderPipelines<gpu::LiquidPipeline>>()
        .add_render_command::<bevy::core_pipeline::core_2d::Transparent2d, gpu::DrawLiquid>()
        .add_systems(
            bevy::render::RenderStartup,
            (gpu::init_liquid_pipeline, gpu::spawn_liquid_entities),
        )
        .add_systems(ExtractSchedule, extract_liquids)
        .add_systems(
            Render,
            (
                gpu::prepare_liquids.in_set(RenderSystems::PrepareBindGroups),
                gpu::queue_liquids.in_set(RenderSystems::Queue),
            ),
        );
}

use bevy::render::render_phase::AddRenderCommand;

/// The camera the liquid look follows: the first active `Camera2d` drawing to a window, by
/// `order`, not one of ours.
type Followed<'a> = (
    &'a Camera,
    Option<&'a RenderTarget>,
    &'a Transform,
    &'a GlobalTransform,
    Option<&'a ChildOf>,
    &'a Projection,
);

/// `PostUpdate`: one offscreen camera and image per liquid layer in use (made, moved, resized
/// and removed as the liquid systems and the game's camera change).
#[allow(clippy::type_complexity)]
fn sync_liquid_cameras(
    mut commands: Commands,
    mut layers: ResMut<LiquidLayers>,
    mut images: ResMut<Assets<Image>>,
    systems: Query<(&ParticleLiquid, Option<&ParticleLayer>), With<ParticlePool>>,
    followed: Query<Followed, (With<Camera2d>, Without<LiquidCamera>)>,
    mut ours: Query<(&mut Camera, &mut Transform, &mut Projection), With<LiquidCamera>>,
) {
    // No liquid system and no layer left: nothing to do (and the layers not marked changed).
    if systems.is_empty() && layers.0.is_empty() {
        return;
    }
    let wanted = wanted_layers(
        systems
            .iter()
            .map(|(l, z)| (z.map_or(0.0, |z| z.z), l.threshold)),
    );
    let view = followed
        .iter()
        .filter(|c| c.0.is_active && c.1.is_none_or(|t| matches!(t, RenderTarget::Window(_))))
        .min_by_key(|c| c.0.order)
        .and_then(view_of);
    let Some((order, transform, projection, size)) = view.filter(|_| !wanted.is_empty()) else {
        for layer in layers.0.drain(..) {
            commands.entity(layer.camera).despawn();
        }
        return;
    };
    while layers.0.len() > wanted.len() {
        let layer = layers.0.pop().expect("longer than wanted");
        commands.entity(layer.camera).despawn();
    }
    let target = (size.as_vec2() * RESOLUTION)
        .ceil()
        .as_uvec2()
        .max(UVec2::ONE);
    for (slot, &(z, threshold)) in wanted.iter().enumerate() {
        if slot == layers.0.len() {
            let layer = spawn_layer(&mut commands, &mut images, slot, target);
            layers.0.push(LiquidLayer {
                z,
                threshold,
                ..layer
            });
        }
        let layer = &mut layers.0[slot];
        (layer.z, layer.threshold) = (z, threshold);
        resize(&mut images, &layer.image, target);
        if let Ok((mut camera, mut t, mut p)) = ours.get_mut(layer.camera) {
            camera.order = order - 1 - (MAX_LIQUID_LAYERS - slot) as isize;
            *t = transform;
            *p = projection.clone();
        }
    }
}

/// The liquid layers the systems ask for: (z, the lowest threshold there), by rising z, at
/// most [`MAX_LIQUID_LAYERS`].
fn wanted_layers(systems: impl Iterator<Item = (f32, f32)>) -> Vec<(f32, f32)> {
    let mut all: Vec<(f32, f32)> = systems.collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    all.dedup_by(|b, a| a.0 == b.0);
    all.truncate(MAX_LIQUID_LAYERS);
    all
}

/// The followed camera's order, world transform, projection (as the area it shows) and
/// physical size, once it has one.
fn view_of(c: Followed) -> Option<(isize, Transform, Projection, UVec2)> {
    let (camera, _, local, global, parent, projection) = c;
    let size = camera.physical_viewport_size()?;
    let logical = camera.logical_viewport_size()?;
    let Projection::Orthographic(ortho) = projection else {
        return None;
    };
    // The area the game's camera shows at its size, as a fixed area for ours (whose target
    // is smaller): the projection's own arithmetic, so both agree.
    let mut shown = ortho.clone();
    shown.update(logical.x, logical.y);
    let area = shown.area;
    let fixed = OrthographicProjection {
        scaling_mode: ScalingMode::Fixed {
            width: area.width() / ortho.scale,
            height: area.height() / ortho.scale,
        },
        ..ortho.clone()
    };
    let transform = match parent {
        None => *local,
        Some(_) => global.compute_transform(),
    };
    Some((
        camera.order,
        transform,
        Projection::Orthographic(fixed),
        size,
    ))
}

fn spawn_layer(
    commands: &mut Commands,
    images: &mut Assets<Image>,
    slot: usize,
    size: UVec2,
) -> LiquidLayer {
    let image = images.add(Image::new_target_texture(
        size.x,
        size.y,
        TextureFormat::Rgba16Float,
        None,
    ));
    let camera = commands
        .spawn((
            Name::new(format!("ips liquid layer {slot}")),
            Camera2d,
            Camera {
                clear_color: ClearColorConfig::Custom(Color::NONE),
                ..default()
            },
            RenderTarget::Image(image.clone().into()),
            // Sums above 1 kept: a half-float target, no tonemapping or dithering.
            Hdr,
            Tonemapping::None,
            DebandDither::Disabled,
            Msaa::Off,
            RenderLayers::layer(LIQUID_RENDER_LAYER),
            LiquidCamera { slot: slot as u8 },
        ))
        .id();
    LiquidLayer {
        z: 0.0,
        threshold: 0.0,
        image,
        camera,
    }
}

/// Gives `image` the size `size` (touching the asset only when it differs).
fn resize(images: &mut Assets<Image>, image: &Handle<Image>, size: UVec2) {
    let same = images.get(image).is_some_and(|i| {
        i.texture_descriptor.size.width == size.x && i.texture_descriptor.size.height == size.y
    });
    if same {
        return;
    }
    if let Some(mut i) = images.get_mut(image) {
        i.resize(Extent3d {
            width: size.x,
            height: size.y,
            depth_or_array_layers: 1,
        });
    }
}

/// `ExtractSchedule`: the layers (their z with the renderer's base z, threshold and image).
fn extract_liquids(
    layers: Extract<Res<LiquidLayers>>,
    settings: Extract<Option<Res<ParticleRenderSettings>>>,
    mut out: ResMut<gpu::ExtractedLiquids>,
) {
    let base = settings.as_ref().map_or(0.0, |s| s.z);
    out.0.clear();
    out.0.extend(
        layers
            .0
            .iter()
            .map(|l| (base + l.z, l.threshold, l.image.id())),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_layer_per_liquid_z_with_its_lowest_threshold_at_most_four() {
        let systems = [(0.5, 0.9), (0.0, 0.7), (0.5, 0.4), (0.0, 0.8)];
        assert_eq!(wanted_layers(systems.into_iter()), [(0.0, 0.7), (0.5, 0.4)]);
        let many = (0..6).map(|k| (k as f32, 1.0));
        let layers = wanted_layers(many);
        assert_eq!(layers.len(), MAX_LIQUID_LAYERS);
        assert_eq!(layers[3].0, 3.0);
        assert!(wanted_layers(core::iter::empty()).is_empty());
    }

    #[test]
    fn a_system_past_the_last_layer_draws_in_the_last() {
        let layer = |z| LiquidLayer {
            z,
            threshold: 1.0,
            image: Handle::default(),
            camera: Entity::PLACEHOLDER,
        };
        let layers = LiquidLayers(vec![layer(-1.0), layer(2.0)]);
        assert_eq!(layers.slot_of(-1.0), Some(0));
        assert_eq!(layers.slot_of(2.0), Some(1));
        assert_eq!(layers.slot_of(9.0), Some(1));
        assert_eq!(LiquidLayers::default().slot_of(0.0), None);
    }
}
