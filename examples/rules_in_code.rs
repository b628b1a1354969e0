//! Particle systems and a reaction written in Rust, no effect file: rain falls on a campfire,
//! and each drop that touches a flame puts it out and turns into a puff of steam. A plain
//! `Camera2d` and the plugin's defaults (one world unit a pixel); copy it into a game as it is.
//!
//! ```text
//! cargo run --release --features winit --example rules_in_code
//! ```

use bevy::prelude::*;
use bevy_ips::prelude::*;
use bevy_ips::rules::Outcome;

fn main() {
    App::new()
        .add_plugins((DefaultPlugins, IpsPlugin::default()))
        .add_systems(Startup, setup)
        .add_systems(Update, report)
        .run();
}

fn setup(mut commands: Commands, mut rules: ResMut<ReactionRules>) {
    commands.spawn(Camera2d);
    // A campfire near the bottom: the fire preset, burning faster.
    presets::fire()
        .at(Vec2::new(0.0, -250.0))
        .with_rate(600.0)
        .spawn(&mut commands);
    // Rain over the middle third of the sky, twice the preset's rate.
    let sky = Rect::new(-220.0, 300.0, 220.0, 360.0);
    presets::rain(sky)
        .with_capacity(4000)
        .with_rate(400.0)
        .spawn(&mut commands);
    // Steam has no emitter: only the reaction below makes it.
    presets::steam().spawn(&mut commands);

    // One drop puts out one flame and becomes steam; the flame is gone.
    rules.add(ReactionRule::on_contact_pair(
        "rain douses fire",
        "rain",
        &["fire"],
        Outcome::TurnInto("steam".into()),
        Outcome::Die,
    ));
}

/// Once a second: how many flames the rain has put out, and how much steam rises.
fn report(stats: Res<IpsStats>, time: Res<Time>, mut next: Local<f32>) {
    if time.elapsed_secs() < *next {
        return;
    }
    *next += 1.0;
    let steam = stats.system("steam").map_or(0, |s| s.alive);
    info!(
        "flames put out: {}, steam rising: {steam}",
        stats.reactions_of("rain douses fire")
    );
}
