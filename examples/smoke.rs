//! Smoke in the wind: the thesis's fire warms the air, the warm air rises, and the smoke rises
//! with it and drifts in a wind set in the panel (Fields: wind x, wind y). The heat is drawn as a
//! colour map under the particles (the panel's "heat: draw" turns it off). The effect is
//! `assets/effects/smoke_in_wind.ips.ron`: edit it while it runs and the effect changes.
//!
//! ```text
//! cargo run --release --features egui,winit --example smoke
//! ```

use bevy::prelude::*;
use bevy_ips::prelude::*;
use bevy_ips::render::{FieldOverlay, world_camera};
use bevy_ips::ui::IpsEguiPlugin;

fn main() {
    App::new()
        // The examples' harness (keys, --frames, --screenshot, the JSON line): delete to copy.
        .add_plugins(bevy_ips_examples::ExamplePlugin::new("smoke", ABOUT))
        .add_plugins(DefaultPlugins)
        .add_plugins(IpsPlugin::default().with_config(IpsConfig::thesis()))
        .add_plugins((bevy_egui::EguiPlugin::default(), IpsEguiPlugin))
        .insert_resource(Time::<Fixed>::from_hz(60.0))
        .insert_resource(ClearColor(Color::srgb(0.1, 0.1, 0.1)))
        // The heat field drawn under the particles.
        .insert_resource(FieldOverlay::of("heat"))
        .add_systems(
            Startup,
            |mut commands: Commands, assets: Res<AssetServer>| {
                commands.spawn(world_camera(IpsConfig::thesis().bounds));
                let effect = assets.load("effects/smoke_in_wind.ips.ron");
                commands.spawn(IpsEffect::new(effect).with_world());
            },
        )
        .run();
}

const ABOUT: &str = "Smoke rising off a fire with its heat, bent by the wind (the panel sets it). Keys: Space pause, R reset, H hide the panel.";
