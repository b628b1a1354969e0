//! Particles that push each other: a liquid, sand and their chemistry, each scene one effect
//! file under `assets/effects/` in a 1280 × 720 box (the world's edges stop the particles):
//!
//! - `dam_break`: a block of water released in the corner of the box;
//! - `sandpile`: sand poured onto the floor piles at an angle (friction);
//! - `lava_and_water` (the default): water poured onto a pool of lava turns it to stone where
//!   they meet and boils off as steam; the stone piles, the steam rises.
//!
//! The force rules (pressure, viscosity, friction...) are in the panel (Forces) and in the file:
//! edit it while it runs and the effect changes.
//!
//! ```text
//! cargo run --release --features egui,winit --example liquids -- --scene dam_break
//! ```

use bevy::prelude::*;
use bevy_ips::prelude::*;
use bevy_ips::ui::IpsEguiPlugin;

/// The scenes this example shows.
const SCENES: [&str; 3] = ["dam_break", "sandpile", "lava_and_water"];

fn main() {
    let scene = scene_from_args();
    App::new()
        // The examples' harness (keys, --frames, --screenshot, the JSON line): delete to copy.
        .add_plugins(
            bevy_ips_examples::ExamplePlugin::new("liquids", ABOUT).allows(
                "scene",
                "NAME  dam_break, sandpile or lava_and_water (the default)",
            ),
        )
        .add_plugins((DefaultPlugins, IpsPlugin::default()))
        .add_plugins((bevy_egui::EguiPlugin::default(), IpsEguiPlugin))
        .insert_resource(ClearColor(Color::srgb(0.06, 0.06, 0.08)))
        .add_systems(
            Startup,
            move |mut commands: Commands, assets: Res<AssetServer>| {
                commands.spawn(Camera2d);
                let effect = assets.load(format!("effects/{scene}.ips.ron"));
                commands.spawn(IpsEffect::new(effect).with_world());
            },
        )
        .run();
}

/// `--scene NAME`, or the default.
fn scene_from_args() -> &'static str {
    let mut args = std::env::args().skip_while(|a| a != "--scene").skip(1);
    match args.next() {
        None => "lava_and_water",
        Some(name) => SCENES.into_iter().find(|s| *s == name).unwrap_or_else(|| {
            eprintln!(
                "liquids: --scene: '{name}' is not one of {}",
                SCENES.join(", ")
            );
            std::process::exit(2)
        }),
    }
}

const ABOUT: &str = "A liquid, sand and lava meeting water, from effect files. Keys: Space pause, R reset, H hide the panel.";
