//! The smallest game with bevy_ips: a plain `Camera2d` (one world unit a pixel), the plugin, and
//! one effect file, `assets/effects/minimal.ips.ron`: a fire, and rain that puts it out where
//! a drop touches a flame. Edit the file while it runs and the effect changes.
//!
//! ```text
//! cargo run --release --features winit --example minimal
//! ```

use bevy::prelude::*;
use bevy_ips::prelude::*;

fn main() {
    App::new()
        .add_plugins((DefaultPlugins, IpsPlugin::default()))
        .add_systems(Startup, setup)
        .add_systems(Update, count_doused)
        .run();
}

fn setup(mut commands: Commands, assets: Res<AssetServer>) {
    commands.spawn(Camera2d);
    // `with_world`: the effect sets the plugin's world and grid cell (here 1280 × 720 pixels).
    let effect = assets.load("effects/minimal.ips.ron");
    commands.spawn(IpsEffect::new(effect).with_world());
}

/// Once a second, how many flames the rain has put out.
fn count_doused(stats: Res<IpsStats>, time: Res<Time>, mut next: Local<f32>) {
    if time.elapsed_secs() >= *next {
        *next += 1.0;
        info!("flames put out: {}", stats.reactions_of("fire+rain"));
    }
}
