//! Smoke in the wind: the thesis's fire warms the air, the warm air rises, and the smoke rises
//! with it and drifts in a wind set in the panel (Fields: wind x, wind y). The heat is drawn
//! as a colour map under the particles (the panel's "heat: draw" turns it off).
//!
//! Keys: Space pause, R reset, H hide the panel. Options: `--frames N`, `--screenshot FILE`, `--seed S`,
//! `--effect FILE` (default `assets/effects/smoke_in_wind.ips.ron`, reloaded when it changes),
//! `--overlay FIELD` (default `heat`; `off` draws none).

mod cli;
mod common;

use bevy_ips::prelude::*;

fn main() {
    let mut args = common::parse_args(
        "smoke",
        "Usage: smoke [OPTIONS]\n\nSmoke rising off a fire with its heat, bent by the wind (the panel sets it). Keys: Space pause, R reset, H hide the panel.",
    );
    args.overlay.get_or_insert_with(|| "heat".into());
    let start = common::Start::Effect("smoke_in_wind.ips.ron");
    common::example_app("smoke", start, args, DetectionMethod::Independent).run();
}
