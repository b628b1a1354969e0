//! The thesis's random emissions (its table 3.3): red and yellow particles appear all over the
//! world at 100 per second each (pools of 1000); two of different colours that touch both
//! vanish; particles that leave the world die. The counts fluctuate around a balance.
//!
//! Keys: M next detection method, Space pause, R reset, H hide the panel. Options: `--frames N`,
//! `--screenshot FILE`, `--method NAME`, `--seed S`.

mod cli;
mod common;

use bevy_ips::prelude::*;

fn main() {
    let args = common::parse_args(
        "random_emissions",
        "Usage: random_emissions [OPTIONS]\n\nThe thesis's random emissions: red and yellow annihilate. Keys: M next method, Space pause, R reset, H hide the panel.",
    );
    let start = common::Start::Effect("random_emissions.ips.ron");
    common::example_app("random_emissions", start, args, DetectionMethod::Grid).run();
}
