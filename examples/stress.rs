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
//! life, and `--spin RATE` turns them. `--curve` draws the red system blue through a colour
//! curve over life (evaluated by the vertex shader) and leaves the yellow one its own colour.
//!
//! The JSON line also has the mean `tick_ms` and the last frame's `upload_bytes` and
//! `bytes_per_particle`; `--per-frame` prints each frame's tick, extract, prepare and upload on
//! stderr; `--size 0` draws particles that cover no pixel (the CPU and vertex cost without
//! fragment shading).
//!
//! The tuning panel starts hidden, so that the frame measured is the game's (under a software
//! rasteriser the panel alone costs about a fifth of an empty frame): `--panel` or H shows it.
//!
//! Keys: M next detection method, Space pause, R reset, H show or hide the panel. Options: `--n N`, `--size S`, `--per-frame`, `--panel`, `--layers`,
//! `--blend MODE`, `--image PATH`, `--sheet CxR`, `--spin RATE`, `--curve`, `--frames N`, `--screenshot FILE`, `--method NAME`, `--seed S`.

use bevy::prelude::*;
use bevy_ips::effects::{ActiveSpec, reset_active_spec};
use bevy_ips::prelude::*;
use bevy_ips::render::images::ParticleImage;
use bevy_ips::scenes::SceneParams;
use bevy_ips::sim::{ColorDist, ParticleBlend, ParticleLayer, ParticleRotation};
use bevy_ips_examples::{ExamplePlugin, ExtraJson, cli};

/// The stress example's own options.
struct Options {
    n: usize,
    layers: bool,
    blend: ParticleBlend,
    /// A game image (asset path) and its sheet's columns and rows.
    image: Option<(String, UVec2)>,
    spin: f32,
    /// The first system drawn blue by a colour curve.
    curve: bool,
    /// The particles' size times this (0: particles that cover no pixel).
    size: f32,
    /// A JSON line on stderr every frame.
    per_frame: bool,
    /// Start with the tuning panel shown.
    panel: bool,
}

const USAGE: &str = "Two soup systems of N particles each, detection off: the drawing cost.\n\n  --n N              particles per system (default 10000, at most 4000000)\n  --size S           the particles' size times S (0: no pixels, the CPU and vertex cost alone)\n  --per-frame        a JSON line on stderr every frame: tick, extract, prepare, bytes uploaded\n  --panel            start with the tuning panel shown (H shows or hides it)\n  --layers           red behind a grey sprite, yellow in front of it\n  --blend MODE       alpha (default), additive or multiply\n  --image PATH       draw white particles with this image asset (e.g. textures/ember_sheet.png)\n  --sheet CxR        the image is a sheet of C columns and R rows played over life (default 1x1)\n  --spin RATE        random angles, turning at up to RATE radians a second\n  --curve            the red system drawn blue by a colour curve over life, the yellow its own";

impl Options {
    /// Takes `flag` if it is one of this example's.
    fn take(&mut self, cli: &mut cli::Cli, flag: &str) -> bool {
        match flag {
            "layers" => self.layers = true,
            "curve" => self.curve = true,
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
            "size" => {
                let v: f32 = cli.value("size");
                if !v.is_finite() || !(0.0..=100.0).contains(&v) {
                    cli.fail(format!("--size: must be within 0..=100, got {v}"));
                }
                self.size = v;
            }
            "per-frame" => self.per_frame = true,
            "panel" => self.panel = true,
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

/// The frame's costs so far: the simulation's ticks, and what the renderer extracted, prepared
/// and uploaded.
#[derive(Resource, Default)]
struct FrameReport {
    per_frame: bool,
    frames: u64,
    ticks: u64,
    tick_ms: f64,
}

/// `Last`: this frame's tick, extraction, preparation and upload (the render figures are the
/// last rendered frame's), on stderr with `--per-frame`; their means go in the JSON line.
fn report_frame(
    mut report: ResMut<FrameReport>,
    stats: Res<IpsStats>,
    ticked: Res<bevy_ips::schedule::TickBudget>,
    render: Res<bevy_ips::render::ParticleRenderStats>,
    mut extra: ResMut<ExtraJson>,
) {
    use bevy_ips::render::RenderPhase;
    // The last tick's sets, once for each tick this frame ran.
    let ticks = ticked.this_frame();
    let tick_ms = stats.tick_ms() * ticks as f64;
    report.frames += 1;
    report.ticks += ticks as u64;
    report.tick_ms += tick_ms;
    let (extract, prepare) = (
        render.last_ms(RenderPhase::Extract),
        render.last_ms(RenderPhase::Prepare),
    );
    let bytes = render.last_upload_bytes();
    if report.per_frame {
        eprintln!(
            "{}",
            serde_json::json!({
                "frame": report.frames,
                "tick_ms": tick_ms,
                "extract_ms": extract,
                "prepare_ms": prepare,
                "upload_bytes": bytes,
            })
        );
    }
    let per = |v: f64| (v * 1000.0).round() / 1000.0;
    let mean_tick = report.tick_ms / report.ticks.max(1) as f64;
    let particles = render.last_upload_instances().max(1);
    extra.0.insert("tick_ms".into(), per(mean_tick).into());
    extra.0.insert("upload_bytes".into(), bytes.into());
    extra.0.insert(
        "bytes_per_particle".into(),
        per(bytes as f64 / particles as f64).into(),
    );
}

fn main() {
    let mut o = Options {
        n: 10_000,
        layers: false,
        blend: ParticleBlend::Alpha,
        image: None,
        spin: 0.0,
        curve: false,
        size: 1.0,
        per_frame: false,
        panel: false,
    };
    let harness = ExamplePlugin::new("stress", USAGE).parse_with(|cli, flag| o.take(cli, flag));
    if o.image.as_ref().is_some_and(|i| i.0.is_empty()) {
        cli::fail("stress", "--sheet needs --image PATH");
    }
    let mut scene = bevy_ips::scenes::scene(
        "soup2",
        SceneParams {
            n: o.n.max(1),
            ..Default::default()
        },
    )
    .unwrap();
    if o.n == 0 {
        // The empty frame: no systems at all.
        scene.systems.clear();
        scene.rules.clear();
    }
    for p in &mut scene.systems {
        p.blend = o.blend;
        p.template.size.min *= o.size;
        p.template.size.max *= o.size;
        if o.spin > 0.0 {
            p.rotation = Some(ParticleRotation::tumbling(o.spin));
        }
        if o.image.is_some() {
            p.template.color = ColorDist::Fixed(Color::WHITE);
        }
    }
    if o.curve
        && let Some(first) = scene.systems.first_mut()
    {
        let blue = Color::srgb(0.0, 0.3, 1.0);
        first.color_over_life = Some(ColorOverLife::new([(0.0, blue), (1.0, blue)]).unwrap());
    }
    if o.layers {
        for (p, z) in scene.systems.iter_mut().zip([-1.0, 1.0]) {
            p.layer = Some(ParticleLayer { z });
        }
    }
    let mut app = App::new();
    let config = scene.config(IpsConfig {
        method: DetectionMethod::Independent,
        ..IpsConfig::thesis()
    });
    let bounds = scene.bounds;
    app.add_plugins(harness)
        .add_plugins(DefaultPlugins)
        .add_plugins(IpsPlugin::default().with_config(config))
        .add_plugins((
            bevy_egui::EguiPlugin::default(),
            bevy_ips::ui::IpsEguiPlugin,
        ))
        .insert_resource(Time::<Fixed>::from_hz(60.0))
        .insert_resource(ClearColor(Color::srgb(0.1, 0.1, 0.1)))
        .insert_resource(ActiveSpec(scene))
        .add_systems(Startup, move |mut commands: Commands| {
            commands.spawn(bevy_ips::render::world_camera(bounds));
            commands.queue(reset_active_spec);
        });
    app.insert_resource(FrameReport {
        per_frame: o.per_frame,
        ..default()
    })
    .add_systems(Last, report_frame)
    .insert_resource(bevy_ips::ui::PanelState {
        shown: o.panel,
        ..default()
    });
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
