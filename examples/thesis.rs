//! The thesis's scenes, each from its effect file under `assets/effects/`, in the thesis's world
//! (x in ±16/9, y in ±1) framed to the window: `--scene NAME`, one of
//!
//! - `fire`, `rain`, `snow`: one system each (no interactions);
//! - `soup2`, `soup3`: particle soups whose contacts are only counted (the benchmark's scenes);
//! - `random_emissions`, `random_emissions3`: systems emitting all over the world that
//!   annihilate on contact;
//! - `fire_and_rain` (the default): fire and rain that annihilate; the fire is concentrated in a
//!   few cells, the case that made the thesis's grid as slow as naive;
//! - `fire_and_snow`, `fire_and_snow_heat`: the thesis's chemistry of fire, snow, rain and steam
//!   (the second through a heat field).
//!
//! Compare the detection methods with M. Edit the file while it runs and the effect changes.
//!
//! ```text
//! cargo run --release --features egui,winit --example thesis -- --scene fire_and_snow
//! ```

use bevy::prelude::*;
use bevy_ips::prelude::*;
use bevy_ips::render::world_camera;
use bevy_ips::ui::IpsEguiPlugin;

/// Every scene and the detection method it starts with.
const SCENES: &[(&str, DetectionMethod)] = &[
    ("fire", DetectionMethod::Independent),
    ("rain", DetectionMethod::Independent),
    ("snow", DetectionMethod::Independent),
    ("soup2", DetectionMethod::Grid),
    ("soup3", DetectionMethod::Grid),
    ("random_emissions", DetectionMethod::Grid),
    ("random_emissions3", DetectionMethod::Grid),
    ("fire_and_rain", DetectionMethod::Adaptive),
    ("fire_and_snow", DetectionMethod::Probabilistic),
    ("fire_and_snow_heat", DetectionMethod::Probabilistic),
];

fn main() {
    let (scene, method) = scene_from_args();
    App::new()
        // The examples' harness (keys, --frames, --screenshot, the JSON line): delete to copy.
        .add_plugins(bevy_ips_examples::ExamplePlugin::new("thesis", ABOUT).allows("scene", "NAME"))
        .add_plugins(DefaultPlugins)
        .add_plugins(IpsPlugin::default().with_config(IpsConfig {
            method,
            ..IpsConfig::thesis()
        }))
        .add_plugins((bevy_egui::EguiPlugin::default(), IpsEguiPlugin))
        // The thesis's rate: 60 ticks a second.
        .insert_resource(Time::<Fixed>::from_hz(60.0))
        .insert_resource(ClearColor(Color::srgb(0.1, 0.1, 0.1)))
        .add_systems(
            Startup,
            move |mut commands: Commands, assets: Res<AssetServer>| {
                commands.spawn(world_camera(IpsConfig::thesis().bounds));
                let effect = assets.load(format!("effects/{scene}.ips.ron"));
                commands.spawn(IpsEffect::new(effect).with_world());
            },
        )
        .run();
}

const ABOUT: &str = "The thesis's scenes from their effect files. Keys: M next method, Space pause, R reset, H hide the panel.";

/// The scene `--scene NAME` names (default `fire_and_rain`) and its method; an unknown name
/// exits with the list.
fn scene_from_args() -> (&'static str, DetectionMethod) {
    let args: Vec<String> = std::env::args().collect();
    let asked = match args.iter().position(|a| a == "--scene") {
        Some(i) => args.get(i + 1).map_or("", String::as_str),
        None => "fire_and_rain",
    };
    match SCENES.iter().find(|(name, _)| *name == asked) {
        Some(&(name, method)) => (name, method),
        None => {
            let known: Vec<&str> = SCENES.iter().map(|(n, _)| *n).collect();
            eprintln!(
                "thesis: unknown scene '{asked}' (known: {})",
                known.join(", ")
            );
            std::process::exit(2)
        }
    }
}
