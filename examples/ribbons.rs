//! Ribbons: two wands, each an emitter the game moves up and down in `Update`, feed one particle
//! system drawn as ribbons. Each wand's particles are joined in the order it made them into its
//! own strip, which narrows to a point at both ends and fades along its length; the two wands'
//! strips are never joined to each other. All in code, with a plain `Camera2d`: copy it into a
//! game as it is.
//!
//! ```text
//! cargo run --release --features winit --example ribbons
//! ```

use bevy::prelude::*;
use bevy_ips::prelude::*;
use bevy_ips::sim::{ColorDist, ParticleBlend, ParticleRibbon, SizeOverLife};

fn main() {
    App::new()
        // The examples' harness (keys, --frames, --screenshot, the JSON line): delete to copy.
        .add_plugins(bevy_ips_examples::ExamplePlugin::new("ribbons", ABOUT))
        .add_plugins((DefaultPlugins, IpsPlugin::default()))
        .insert_resource(ClearColor(Color::srgb(0.02, 0.02, 0.05)))
        .add_systems(Startup, setup)
        .add_systems(Update, wave)
        .run();
}

/// A wand: where it starts and which way its ribbon streams.
#[derive(Component)]
struct Wand {
    x: f32,
    phase: f32,
}

fn setup(mut commands: Commands) {
    commands.spawn(Camera2d);
    // The ribbon system: no emitter of its own; each particle streams away from its wand at
    // the wand's velocity, shrinks over its life and cools from gold to red.
    let mut ribbon = Preset::new("ribbon", 4000).with_ribbon(ParticleRibbon { taper: 0.2 });
    ribbon.template = ParticleTemplate {
        velocity_x: UniformF32::constant(0.0),
        velocity_y: UniformF32::constant(0.0),
        size: UniformF32::constant(18.0),
        lifetime: UniformF32::constant(1.6),
        color: ColorDist::Fixed(Color::srgb(1.0, 0.8, 0.25)),
    };
    ribbon.color_over_life = Some(ColorOverLife::fade_to(Color::srgb(0.8, 0.1, 0.05)));
    ribbon.size_over_life = SizeOverLife::new([(0.0, 1.0), (1.0, 0.3)]).ok();
    ribbon.blend = ParticleBlend::Additive;
    let system = ribbon.spawn(&mut commands);
    // Two wands either side of the middle: the left one's ribbon streams left, the right
    // one's right. 200 points a second, and one every 4 px it moves, so a fast swing leaves
    // no gap.
    for (x, phase) in [(-160.0, 0.0), (160.0, 1.5)] {
        let emitter = Emitter::new(EmitterShape::Point { spread: Vec2::ZERO }, 200.0)
            .with_velocity(Vec2::new(x * 2.0, 0.0))
            .per_distance(0.25);
        commands.spawn((
            Wand { x, phase },
            emitter,
            EmitsInto(system),
            Transform::from_xyz(x, 0.0, 0.0),
        ));
    }
}

/// Moves each wand up and down.
fn wave(time: Res<Time>, mut wands: Query<(&Wand, &mut Transform)>) {
    let t = time.elapsed_secs();
    for (wand, mut transform) in &mut wands {
        transform.translation = Vec3::new(wand.x, 180.0 * (2.0 * t + wand.phase).sin(), 0.0);
    }
}

const ABOUT: &str = "Ribbons: two wands, each an emitter moved by the game, trace their own ribbons of one particle system. Keys: Space pause, R reset.";
