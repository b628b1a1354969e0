//! The shelter: bevy_ips in a plain pixel-unit 2D game.
//!
//! A default `Camera2d` (one world unit a pixel), sprites for a house and a campfire, and the
//! thesis's rain scaled to pixels. The house's roof is a collider that stops the rain; the rain
//! puts the campfire out; the torch (follow the mouse, or WASD / the arrow keys) is a collider
//! that boils the rain it touches into steam. Nothing here plays a sound: the reactions' messages
//! drive the counters on screen, as they would drive a game's sounds and score.
//!
//! The effect is `assets/effects/shelter.ips.ron`; the sprites and the counters are the game's.
//! It publishes its counters as diagnostics (`shelter/messages`, `shelter/collider_hits`).
//!
//! ```text
//! cargo run --release --features egui,winit --example shelter
//! ```

use bevy::diagnostic::{Diagnostic, DiagnosticPath, Diagnostics, RegisterDiagnostic};
use bevy::prelude::*;
use bevy::window::PrimaryWindow;
use bevy_ips::prelude::*;
use bevy_ips::render::images::ParticleImage;
use bevy_ips::rules::IpsReaction;
use bevy_ips::rules::colliders::{ColliderShape, IpsCollider, IpsColliderHit};
use bevy_ips::sim::{ColorDist, OpacityOverLife, ParticleBlend, ParticleRotation, SizeOverLife};
use bevy_ips::ui::IpsEguiPlugin;

/// Pixels per unit of the places below (the effect file's own: the thesis world is 1280 × 720).
const SHELTER_UNITS: f32 = 360.0;
/// Where the house stands: its roof's two slopes meet above this point (as in the effect file).
const HOUSE: Vec2 = Vec2::new(-0.8, -0.35);
/// Where the campfire burns (as in the effect file).
const CAMPFIRE: Vec2 = Vec2::new(0.7, -0.85);

/// Every message the game heard, and the collider hits.
const MESSAGES: DiagnosticPath = DiagnosticPath::const_new("shelter/messages");
const COLLIDER_HITS: DiagnosticPath = DiagnosticPath::const_new("shelter/collider_hits");

/// Torch speed with the keys, pixels per second.
const TORCH_SPEED: f32 = 500.0;

/// What the game heard.
#[derive(Resource, Default)]
struct Heard {
    /// Raindrops that hit the campfire (each a sizzle).
    sizzles: u64,
    /// Raindrops the torch boiled.
    boiled: u64,
    /// Every reaction message.
    messages: u64,
}

fn main() {
    App::new()
        // The examples' harness (keys, --frames, --screenshot, the JSON line): delete to copy.
        .add_plugins(bevy_ips_examples::ExamplePlugin::new("shelter", ABOUT))
        .add_plugins(DefaultPlugins)
        .add_plugins(IpsPlugin::default())
        .add_plugins((bevy_egui::EguiPlugin::default(), IpsEguiPlugin))
        .insert_resource(Time::<Fixed>::from_hz(60.0))
        .insert_resource(ClearColor(Color::srgb(0.1, 0.1, 0.1)))
        .register_diagnostic(Diagnostic::new(MESSAGES))
        .register_diagnostic(Diagnostic::new(COLLIDER_HITS))
        .init_resource::<Heard>()
        .add_systems(Startup, (setup, scenery))
        .add_systems(
            Update,
            (dress_colliders, listen, embers, embers_follow_the_fire),
        )
        .add_systems(bevy_egui::EguiPrimaryContextPass, counters)
        .add_systems(
            PostUpdate,
            move_torch.after(bevy_egui::EguiPostUpdateSet::ProcessOutput),
        )
        .run();
}

const ABOUT: &str = "Rain, a house whose roof stops it, a campfire it puts out and a torch (mouse or WASD) that boils it. Keys: M next method, Space pause, R restart.";

/// A plain camera (a unit a pixel) and the effect, which sets the world.
fn setup(mut commands: Commands, assets: Res<AssetServer>) {
    commands.spawn(Camera2d);
    let effect = assets.load("effects/shelter.ips.ron");
    commands.spawn(IpsEffect::new(effect).with_world());
}

/// The house's walls, the ground and the campfire's logs (the roof and the torch are drawn on
/// their colliders).
fn scenery(mut commands: Commands) {
    let px = |v: Vec2| v * SHELTER_UNITS;
    let sprite = |color: Color, size: Vec2, at: Vec2, z: f32| {
        (
            Sprite::from_color(color, size),
            Transform::from_translation(at.extend(z)),
        )
    };
    let walls_top = px(HOUSE) - Vec2::new(0.0, 10.0);
    let ground = -SHELTER_UNITS;
    let height = walls_top.y - ground;
    commands.spawn(sprite(
        Color::srgb(0.45, 0.33, 0.25),
        Vec2::new(0.62 * SHELTER_UNITS, height),
        Vec2::new(walls_top.x, ground + height / 2.0),
        -1.0,
    ));
    commands.spawn(sprite(
        Color::srgb(0.2, 0.25, 0.2),
        Vec2::new(2.0 * 640.0, 24.0),
        Vec2::new(0.0, ground + 12.0),
        -1.0,
    ));
    commands.spawn(sprite(
        Color::srgb(0.35, 0.2, 0.1),
        Vec2::new(70.0, 14.0),
        px(CAMPFIRE) - Vec2::new(0.0, 16.0),
        -0.5,
    ));
}

/// Marks the embers' emitter.
#[derive(Component)]
struct Embers;

/// Sparks rising from the campfire, in the game's own look: its star sheet
/// (`assets/textures/ember_sheet.png`, pale to dark red) played over each spark's life, tumbling,
/// drawn as light (additive), shrinking and fading as they cool. They take no part in the
/// interactions: a system with no rules is only drawn. Spawned whenever there is none (a reset
/// removes every system and emitter).
fn embers(
    mut commands: Commands,
    assets: Res<AssetServer>,
    systems: Query<&ParticleSystem>,
    mut pending: Local<bool>,
) {
    if systems.iter().any(|s| s.name == "embers") {
        *pending = false;
        return;
    }
    if std::mem::replace(&mut *pending, true) {
        return;
    }
    let mut p = Preset::new("embers", 400).with_blend(ParticleBlend::Additive);
    p.template = ParticleTemplate {
        velocity_x: UniformF32::symmetric(40.0),
        velocity_y: UniformF32::new(120.0, 240.0),
        size: UniformF32::new(20.0, 36.0),
        lifetime: UniformF32::new(1.0, 2.2),
        color: ColorDist::Fixed(Color::WHITE),
    };
    p.rotation = Some(ParticleRotation::tumbling(4.0));
    p.size_over_life = SizeOverLife::new([(0.0, 1.0), (1.0, 0.4)]).ok();
    p.opacity_over_life = OpacityOverLife::new([(0.0, 1.0), (0.6, 0.9), (1.0, 0.0)]).ok();
    let system = p.spawn(&mut commands);
    let sheet = assets.load("textures/ember_sheet.png");
    commands
        .entity(system)
        .insert(ParticleImage::sheet(sheet, 4, 1));
    let spread = Vec2::new(25.0, 5.0);
    commands.spawn((
        Embers,
        Emitter::new(EmitterShape::Point { spread }, 0.0),
        Transform::from_translation((CAMPFIRE * SHELTER_UNITS).extend(0.0)),
        EmitsInto(system),
    ));
}

/// The embers fly as the fire burns: one a second for every 25 flames.
fn embers_follow_the_fire(stats: Res<IpsStats>, mut emitters: Query<&mut Emitter, With<Embers>>) {
    let flames = stats.system("fire").map_or(0, |s| s.alive);
    for mut e in &mut emitters {
        e.rate = flames as f32 / 25.0;
    }
}

/// A sprite on every collider that has none (the scene respawns them on a reset): the roof's
/// slopes as rectangles, the torch as a glowing disc.
fn dress_colliders(
    bare: Query<(Entity, &IpsCollider), Without<Sprite>>,
    mut images: ResMut<Assets<Image>>,
    mut disc: Local<Option<Handle<Image>>>,
    mut commands: Commands,
) {
    for (e, c) in &bare {
        let sprite = match c.shape {
            ColliderShape::Rect { half_size } => {
                Sprite::from_color(Color::srgb(0.55, 0.15, 0.1), half_size * 2.0)
            }
            ColliderShape::Circle { radius } => Sprite {
                image: disc.get_or_insert_with(|| images.add(disc_image())).clone(),
                color: Color::srgba(1.0, 0.6, 0.15, 0.8),
                custom_size: Some(Vec2::splat(radius * 2.0)),
                ..default()
            },
        };
        commands.entity(e).insert(sprite);
    }
}

/// A white disc with a soft edge, 64 pixels across.
fn disc_image() -> Image {
    use bevy::asset::RenderAssetUsages;
    use bevy::render::render_resource::{Extent3d, TextureDimension, TextureFormat};
    let n = 64u32;
    let mut data = Vec::with_capacity((n * n * 4) as usize);
    for y in 0..n {
        for x in 0..n {
            let d = Vec2::new(x as f32 + 0.5, y as f32 + 0.5) / (n as f32 / 2.0) - Vec2::ONE;
            let alpha = ((1.0 - d.length()) * 6.0).clamp(0.0, 1.0);
            data.extend([255, 255, 255, (alpha * 255.0) as u8]);
        }
    }
    let size = Extent3d {
        width: n,
        height: n,
        depth_or_array_layers: 1,
    };
    Image::new(
        size,
        TextureDimension::D2,
        data,
        TextureFormat::Rgba8UnormSrgb,
        RenderAssetUsages::RENDER_WORLD,
    )
}

/// Counts the reaction messages, as a game would play its sounds.
fn listen(
    mut reactions: MessageReader<IpsReaction>,
    mut hits: MessageReader<IpsColliderHit>,
    mut heard: ResMut<Heard>,
    stats: Res<IpsStats>,
    mut diagnostics: Diagnostics,
) {
    for r in reactions.read() {
        heard.messages += 1;
        if r.rule_name.starts_with("fire") {
            heard.sizzles += 1;
        }
    }
    for h in hits.read() {
        heard.messages += 1;
        if &*h.rule == "torch boils rain" {
            heard.boiled += 1;
        }
    }
    diagnostics.add_measurement(&MESSAGES, || heard.messages as f64);
    diagnostics.add_measurement(&COLLIDER_HITS, || stats.collider_hits.1 as f64);
}

/// The counters on screen.
fn counters(
    mut contexts: bevy_egui::EguiContexts,
    heard: Res<Heard>,
    stats: Res<IpsStats>,
) -> Result {
    let fire = stats.system("fire").map_or(0, |s| s.alive);
    bevy_egui::egui::Window::new("Shelter")
        .anchor(bevy_egui::egui::Align2::RIGHT_TOP, [-8.0, 8.0])
        .resizable(false)
        .show(contexts.ctx_mut()?, |ui| {
            ui.label(format!("campfire: {fire} flames"));
            ui.label(format!("sizzles: {}", heard.sizzles));
            ui.label(format!("boiled by the torch: {}", heard.boiled));
            ui.label(format!(
                "rain on the roof: {}",
                stats.reactions_of("roof stops rain")
            ));
        });
    Ok(())
}

/// The torch follows the pointer (not over the panels) or moves with WASD / the arrow keys.
fn move_torch(
    keys: Res<ButtonInput<KeyCode>>,
    time: Res<Time>,
    window: Single<&Window, With<PrimaryWindow>>,
    camera: Single<(&Camera, &GlobalTransform)>,
    mut torches: Query<(&IpsCollider, &mut Transform)>,
    wants: Res<bevy_egui::input::EguiWantsInput>,
) {
    let Some((_, mut t)) = torches.iter_mut().find(|(c, _)| c.group == "torch") else {
        return;
    };
    let (camera, cam_t) = *camera;
    if !wants.wants_any_pointer_input()
        && let Some(cursor) = window.cursor_position()
        && let Ok(world) = camera.viewport_to_world_2d(cam_t, cursor)
    {
        t.translation = world.extend(t.translation.z);
        return;
    }
    if wants.wants_any_keyboard_input() {
        return;
    }
    t.translation += (wasd(&keys) * TORCH_SPEED * time.delta_secs()).extend(0.0);
}

/// The unit direction WASD or the arrow keys point (zero when none or opposite keys are held).
fn wasd(keys: &ButtonInput<KeyCode>) -> Vec2 {
    let key = |a: KeyCode, b: KeyCode| (keys.pressed(a) || keys.pressed(b)) as i32 as f32;
    let x = key(KeyCode::KeyD, KeyCode::ArrowRight) - key(KeyCode::KeyA, KeyCode::ArrowLeft);
    let y = key(KeyCode::KeyW, KeyCode::ArrowUp) - key(KeyCode::KeyS, KeyCode::ArrowDown);
    Vec2::new(x, y).normalize_or_zero()
}
