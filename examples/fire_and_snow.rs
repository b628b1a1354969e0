//! The thesis's fire and snow: a fire at the bottom centre, snow falling from the
//! top; snow melts into rain near the fire (heat rises), rain evaporates into steam in the fire,
//! steam condenses back into rain when it meets snow, and rain and snow put out fire.
//!
//! Keys: M next detection method (starts probabilistic, the thesis's choice), Space pause,
//! R reset, H hide the panel. Options: `--frames N`, `--screenshot FILE`, `--method NAME`, `--seed S`,
//! `--effect FILE` (default `assets/effects/fire_and_snow.ips.ron`, reloaded when it changes).

mod cli;
mod common;

use bevy_ips::prelude::*;

fn main() {
    let args = common::parse_args(
        "fire_and_snow",
        "Usage: fire_and_snow [OPTIONS]\n\nThe thesis's fire and snow: snow melts into rain above the fire, rain boils into steam, steam condenses. Keys: M next method, Space pause, R reset, H hide the panel.",
    );
    let start = common::Start::Effect("fire_and_snow.ips.ron");
    common::example_app("fire_and_snow", start, args, DetectionMethod::Probabilistic).run();
}
