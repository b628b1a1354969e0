//! Fireworks, from one effect file (`assets/effects/fireworks.ips.ron`): rockets rise from along
//! the ground leaving trails (a spawn rule while alive: a point a tick, the system drawn as
//! ribbons, one per rocket) and, when they burn out, burst into rings of sparks that take their
//! colour and part of their velocity (a spawn rule on death), fall, slow and fade on eased
//! curves.
//!
//! The trail and the burst are `SpawnRule`s in the file's `spawns`: edit their counts, shapes
//! or inherited shares while it runs (feature `file_watcher`), or in the panel (Spawns).
//!
//! ```text
//! cargo run --release --features egui,winit --example fireworks
//! ```

use bevy::prelude::*;
use bevy_ips::prelude::*;
use bevy_ips::ui::IpsEguiPlugin;

fn main() {
    App::new()
        // The examples' harness (keys, --frames, --screenshot, the JSON line): delete to copy.
        .add_plugins(bevy_ips_examples::ExamplePlugin::new("fireworks", ABOUT))
        .add_plugins((DefaultPlugins, IpsPlugin::default()))
        .add_plugins((bevy_egui::EguiPlugin::default(), IpsEguiPlugin))
        .insert_resource(ClearColor(Color::srgb(0.01, 0.01, 0.04)))
        .add_systems(Startup, setup)
        .run();
}

fn setup(mut commands: Commands, assets: Res<AssetServer>) {
    commands.spawn(Camera2d);
    let effect = assets.load("effects/fireworks.ips.ron");
    commands.spawn(IpsEffect::new(effect).with_world());
}

const ABOUT: &str = "Fireworks: rockets that trail ribbons and burst into sparks when they burn out (spawn rules). Keys: Space pause, R reset, H hide the panel.";
