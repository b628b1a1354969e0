//! Drawing cost: two soup systems of `--n N` particles each (default 10,000) drifting over the
//! thesis world with detection off (`independent`), so a frame's time is the renderer's and
//! the simulation's motion only. Prints the usual JSON line with `fps` (the mean after the
//! first 60 frames); compare it with `--n 0` (an empty frame) on the same machine.
//!
//! `--layers` draws the red system at z = −1 and the yellow one at z = +1 with a grey sprite at
//! z = 0 over the middle of the screen: yellow in front of it, red hidden behind it (two draws).
//!
//! `--blend alpha|additive|multiply` draws both systems with that blend mode.
//!
//! Keys: M next detection method, Space pause, R reset. Options: `--n N`, `--layers`,
//! `--blend MODE`, `--frames N`, `--screenshot FILE`, `--method NAME`, `--seed S`.

mod cli;
mod common;

use bevy::prelude::*;
use bevy_ips::prelude::*;
use bevy_ips::scenes::{Scene, SceneParams};

fn main() {
    let mut n = 10_000usize;
    let mut layers = false;
    let mut blend = ParticleBlend::Alpha;
    let args = common::parse_args_with(
        "stress",
        "Usage: stress [OPTIONS]\n\nTwo soup systems of N particles each, detection off: the drawing cost.\n\n  --n N              particles per system (default 10000, at most 4000000)\n  --layers           red behind a grey sprite, yellow in front of it\n  --blend MODE       alpha (default), additive or multiply",
        |cli, flag| {
            if flag == "layers" {
                layers = true;
                return true;
            }
            if flag == "blend" {
                let v: String = cli.value("blend");
                match ParticleBlend::ALL.into_iter().find(|b| b.name() == v) {
                    Some(b) => blend = b,
                    None => cli.fail(format!(
                        "--blend: expected alpha, additive or multiply, got '{v}'"
                    )),
                }
                return true;
            }
            if flag != "n" {
                return false;
            }
            let v: usize = cli.value("n");
            if v > 4_000_000 {
                cli.fail(format!("--n: at most 4000000, got {v}"));
            }
            n = v;
            true
        },
    );
    let mut scene = Scene::soup(
        2,
        SceneParams {
            n: n.max(1),
            ..Default::default()
        },
    );
    if n == 0 {
        // The empty frame: no systems at all.
        scene.systems.clear();
        scene.rules.clear();
    }
    for p in &mut scene.systems {
        p.blend = blend;
    }
    if layers {
        for (p, z) in scene.systems.iter_mut().zip([-1.0, 1.0]) {
            p.layer = Some(ParticleLayer { z });
        }
    }
    let mut app = common::example_app("stress", scene, args, DetectionMethod::Independent);
    if layers {
        // The middle third of the world (thesis units: 16/9 × 2), opaque grey.
        app.add_systems(Startup, |mut commands: Commands| {
            commands.spawn((
                Sprite::from_color(Color::srgb(0.5, 0.5, 0.5), Vec2::new(1.2, 0.7)),
                Transform::default(),
            ));
        });
    }
    app.run();
}
