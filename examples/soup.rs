//! The thesis's particle soup (its tables 3.1/3.2): three systems (red, yellow, magenta) of 2000
//! particles each drift and bounce at the world edge; contacts between different systems are
//! detected and counted, nothing else happens, so the count stays constant. Switch the detection
//! method and watch the milliseconds per set in the panel.
//!
//! Keys: M next detection method, Space pause, R reset, H hide the panel. Options: `--frames N`,
//! `--screenshot FILE`, `--method NAME`, `--seed S`.

mod cli;
mod common;

use bevy_ips::prelude::*;

fn main() {
    let args = common::parse_args(
        "soup",
        "Usage: soup [OPTIONS]\n\nThe thesis's particle soup: three systems, contacts detected only. Keys: M next method, Space pause, R reset, H hide the panel.",
    );
    let start = common::Start::Effect("soup3.ips.ron");
    common::example_app("soup", start, args, DetectionMethod::Grid).run();
}
