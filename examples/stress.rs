//! Drawing cost: two soup systems of `--n N` particles each (default 10,000) drifting over the
//! thesis world with detection off (`independent`), so a frame's time is the renderer's and
//! the simulation's motion only. Prints the usual JSON line with `fps` (the mean after the
//! first 60 frames); compare it with `--n 0` (an empty frame) on the same machine.
//!
//! `--layers` draws the red system at z = −1 and the yellow one at z = +1 with a grey sprite at
//! z = 0 over the middle of the screen: yellow in front of it, red hidden behind it (two draws).
//!
//! `--blend alpha|additive|multiply` draws both systems with that blend mode; `--image PATH`
//! (an asset path) draws white particles with a game image, `--sheet CxR` plays its frames over
//! life, and `--spin RATE` turns them.
//!
//! Keys: M next detection method, Space pause, R reset. Options: `--n N`, `--layers`,
//! `--blend MODE`, `--image PATH`, `--sheet CxR`, `--spin RATE`, `--frames N`, `--screenshot FILE`, `--method NAME`, `--seed S`.

mod cli;
mod common;

use bevy::prelude::*;
use bevy_ips::effects::EffectSpec;
use bevy_ips::prelude::*;
use bevy_ips::scenes::SceneParams;

/// The stress example's own options.
struct Options {
    n: usize,
    layers: bool,
    blend: ParticleBlend,
    /// A game image (asset path) and its sheet's columns and rows.
    image: Option<(String, UVec2)>,
    spin: f32,
}

const USAGE: &str = "Usage: stress [OPTIONS]\n\nTwo soup systems of N particles each, detection off: the drawing cost.\n\n  --n N              particles per system (default 10000, at most 4000000)\n  --layers           red behind a grey sprite, yellow in front of it\n  --blend MODE       alpha (default), additive or multiply\n  --image PATH       draw white particles with this image asset (e.g. textures/ember_sheet.png)\n  --sheet CxR        the image is a sheet of C columns and R rows played over life (default 1x1)\n  --spin RATE        random angles, turning at up to RATE radians a second";

impl Options {
    /// Takes `flag` if it is one of this example's.
    fn take(&mut self, cli: &mut cli::Cli, flag: &str) -> bool {
        match flag {
            "layers" => self.layers = true,
            "blend" => {
                let v: String = cli.value("blend");
                match ParticleBlend::ALL.into_iter().find(|b| b.name() == v) {
                    Some(b) => self.blend = b,
                    None => cli.fail(format!(
                        "--blend: expected alpha, additive or multiply, got '{v}'"
                    )),
                }
            }
            "image" => {
                let grid = self.image.as_ref().map_or(UVec2::ONE, |i| i.1);
                self.image = Some((cli.raw("image"), grid));
            }
            "sheet" => {
                let v = cli.raw("sheet");
                let grid = v
                    .split_once('x')
                    .and_then(|(c, r)| Some(UVec2::new(c.parse().ok()?, r.parse().ok()?)))
                    .filter(|g| g.x > 0 && g.y > 0 && g.x * g.y <= 256)
                    .unwrap_or_else(|| {
                        cli.fail(format!(
                            "--sheet: expected CxR with 1..=256 frames, got '{v}'"
                        ))
                    });
                let path = self.image.take().map_or(String::new(), |i| i.0);
                self.image = Some((path, grid));
            }
            "spin" => {
                let v: f32 = cli.value("spin");
                if !v.is_finite() || v < 0.0 {
                    cli.fail(format!("--spin: must be finite and >= 0, got {v}"));
                }
                self.spin = v;
            }
            "n" => {
                let v: usize = cli.value("n");
                if v > 4_000_000 {
                    cli.fail(format!("--n: at most 4000000, got {v}"));
                }
                self.n = v;
            }
            _ => return false,
        }
        true
    }
}

fn main() {
    let mut o = Options {
        n: 10_000,
        layers: false,
        blend: ParticleBlend::Alpha,
        image: None,
        spin: 0.0,
    };
    let args = common::parse_args_with("stress", USAGE, |cli, flag| o.take(cli, flag));
    if o.image.as_ref().is_some_and(|i| i.0.is_empty()) {
        cli::fail("stress", "--sheet needs --image PATH");
    }
    let mut scene = EffectSpec::soup(
        2,
        SceneParams {
            n: o.n.max(1),
            ..Default::default()
        },
    );
    if o.n == 0 {
        // The empty frame: no systems at all.
        scene.systems.clear();
        scene.rules.clear();
    }
    for p in &mut scene.systems {
        p.blend = o.blend;
        if o.spin > 0.0 {
            p.rotation = Some(ParticleRotation::tumbling(o.spin));
        }
        if o.image.is_some() {
            p.template.color = ColorDist::Fixed(Color::WHITE);
        }
    }
    if o.layers {
        for (p, z) in scene.systems.iter_mut().zip([-1.0, 1.0]) {
            p.layer = Some(ParticleLayer { z });
        }
    }
    let start = common::Start::EffectSpec(Box::new(scene));
    let mut app = common::example_app("stress", start, args, DetectionMethod::Independent);
    if let Some((path, grid)) = o.image {
        // The scene is spawned again on a reset: give every new system the image.
        app.add_systems(
            Update,
            move |mut commands: Commands,
                  assets: Res<AssetServer>,
                  added: Query<Entity, Added<ParticleSystem>>| {
                for system in &added {
                    let image = ParticleImage::sheet(assets.load(&path), grid.x, grid.y);
                    commands.entity(system).insert(image);
                }
            },
        );
    }
    if o.layers {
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
