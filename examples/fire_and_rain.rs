//! The thesis's fire and rain: a fire at the bottom centre (5000 particles at 400/s) under rain
//! from the whole top edge (2000 at 200/s); fire and water annihilate on contact. The fire is
//! concentrated in a few cells, the case that made the thesis's grid as slow as naive: compare
//! `grid`, `adaptive` and `probabilistic` with M.
//!
//! Keys: M next detection method, Space pause, R reset, H hide the panel. Options: `--frames N`,
//! `--screenshot FILE`, `--method NAME`, `--seed S`.

mod cli;
mod common;

use bevy_ips::prelude::*;

fn main() {
    let args = common::parse_args(
        "fire_and_rain",
        "Usage: fire_and_rain [OPTIONS]\n\nThe thesis's fire and rain, annihilating on contact. Keys: M next method, Space pause, R reset, H hide the panel.",
    );
    let start = common::Start::Effect("fire_and_rain.ips.ron");
    common::example_app("fire_and_rain", start, args, DetectionMethod::Adaptive).run();
}
