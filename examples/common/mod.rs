//! What every windowed example shares: the command line (`--frames N`, `--screenshot FILE`,
//! `--method NAME`, `--seed S`, `--effect FILE`, `--overlay FIELD`), the effect file it runs (hot-reloaded when it
//! changes on disk), the window and camera, the keys (M: next detection method, Space: pause,
//! R: reset, H: hide or show the panel), the tuning panel, and the JSON line printed on exit.

// Each example uses a part of what is shared.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use bevy::asset::AssetPath;
use bevy::asset::io::AssetSourceBuilder;
use bevy::platform::time::Instant;
use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured, save_to_disk};
use bevy::window::WindowResolution;
use bevy_ips::effects::EffectSpec;
use bevy_ips::effects::parse_effect_bytes;
use bevy_ips::effects::{ActiveSpec, reset_active_spec};
use bevy_ips::effects::{EffectState, EffectStats, IpsEffect, restart_effects};
use bevy_ips::prelude::*;
use bevy_ips::render::{ParticleRenderStats, RenderPhase, world_camera};

use crate::cli::{Cli, Long};

/// Insert before the app starts for a plain pixel-unit `Camera2d` (a game's default camera)
/// instead of the camera that frames the scene's bounds.
#[derive(Resource, Debug, Clone, Copy, Default)]
pub struct PlainCamera;

/// Fields an example adds to its JSON line (its own counters), kept up to date as it runs.
#[derive(Resource, Debug, Clone, Default)]
pub struct ExtraJson(pub serde_json::Map<String, serde_json::Value>);

/// The command line of an example.
#[derive(Resource, Debug, Clone, Default)]
pub struct ExampleArgs {
    /// Exit after this many frames.
    pub frames: Option<u64>,
    /// Save a PNG of the last frame here.
    pub screenshot: Option<PathBuf>,
    /// Start with this detection method.
    pub method: Option<DetectionMethod>,
    /// The seed.
    pub seed: u64,
    /// Run this effect file instead of the example's own.
    pub effect: Option<PathBuf>,
    /// Draw this field as a colour map.
    pub overlay: Option<String>,
    /// Advance the game's clock by this many ticks a frame, whatever the wall clock does.
    pub ticks_per_frame: Option<u32>,
}

/// What an example runs when `--effect` does not say.
pub enum Start {
    /// An effect file under `assets/effects/`.
    Effect(&'static str),
    /// A scene built in code (for options an effect file cannot take, like the stress test's
    /// particle count).
    EffectSpec(Box<EffectSpec>),
}

/// The asset source an example's effect file is read (and watched, and saved) through: its
/// folder, wherever it is.
const EFFECT_SOURCE: &str = "ips_effect";

/// The options every windowed example takes.
pub const USAGE_OPTIONS: &str = "\
Options:
  --frames N         exit after N frames (printing the JSON line)
  --screenshot FILE  save a PNG of the last frame
  --method NAME      start with this detection method (naive, grid, adaptive, probabilistic,
                     independent)
  --seed S           the seed (default 0)
  --effect FILE      run this effect file (.ips.ron) instead of the example's own; saving the
                     file while the example runs changes the effect in place
  --overlay FIELD    draw the field FIELD (e.g. heat) as a colour map under the particles
                     (off: none)
  --ticks-per-frame K  advance the game's clock by K ticks (1 to 4) a frame whatever the wall
                     clock does: a scripted run whose picture does not depend on the machine
  --help             print this and exit";

/// Parses the shared options of the example `name`; a bad one prints a line and exits with
/// code 2, `--help` prints `usage` (then [`USAGE_OPTIONS`]) and exits 0.
pub fn parse_args(name: &'static str, usage: &'static str) -> ExampleArgs {
    parse_args_with(name, usage, |_, _| false)
}

/// The most frames `--frames` takes (about 46 hours at 60 frames a second).
const MAX_FRAMES: u64 = 10_000_000;

/// [`parse_args`] with options of the example's own: `extra(cli, flag)` reads `--flag` (and its
/// value from `cli`) and returns whether it knew it; an unknown one prints a line and exits 2.
pub fn parse_args_with(
    name: &'static str,
    usage: &'static str,
    mut extra: impl FnMut(&mut Cli, &str) -> bool,
) -> ExampleArgs {
    let mut cli = Cli::from_env(name, format!("{usage}\n\n{USAGE_OPTIONS}"));
    let mut a = ExampleArgs::default();
    while let Some(arg) = cli.next() {
        match arg {
            Long("frames") => a.frames = Some(cli.count("frames", MAX_FRAMES)),
            Long("screenshot") => a.screenshot = Some(PathBuf::from(cli.raw("screenshot"))),
            Long("method") => a.method = Some(cli.method("method")),
            Long("seed") => a.seed = cli.value("seed"),
            Long("effect") => a.effect = Some(PathBuf::from(cli.raw("effect"))),
            Long("overlay") => a.overlay = Some(cli.raw("overlay")),
            Long("ticks-per-frame") => match cli.count("ticks-per-frame", 4) {
                0 => cli.fail("--ticks-per-frame: must be a whole number from 1 to 4"),
                k => a.ticks_per_frame = Some(k as u32),
            },
            other => {
                let flag = if let Long(f) = &other {
                    f.to_string()
                } else {
                    String::new()
                };
                let err = other.unexpected();
                if flag.is_empty() || !extra(&mut cli, &flag) {
                    cli.fail(err)
                }
            }
        }
    }
    a
}

/// The effect file `path` read and checked, or exit 2 with the one line that says why.
fn read_effect(name: &str, path: &Path) -> EffectSpec {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).unwrap_or_else(|e| {
        eprintln!("{name}: {file}: {e}");
        std::process::exit(2)
    });
    parse_effect_bytes(&file, bytes).unwrap_or_else(|e| {
        eprintln!("{name}: {e}");
        std::process::exit(2)
    })
}

/// The file to run and its scene: `--effect`, else the example's own.
fn effect_file(name: &str, start: Start, args: &ExampleArgs) -> (EffectSpec, Option<PathBuf>) {
    let path = match (&args.effect, start) {
        (Some(path), _) => path.clone(),
        (None, Start::Effect(file)) => Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets/effects")
            .join(file),
        (None, Start::EffectSpec(scene)) => return (*scene, None),
    };
    (read_effect(name, &path), Some(path))
}

/// An app with a 1280×720 window running `start` (or the `--effect` file), the plugin, the
/// panel (feature `egui`), the keys and the exit logic.
pub fn example_app(
    name: &'static str,
    start: Start,
    args: ExampleArgs,
    method: DetectionMethod,
) -> App {
    let (scene, file) = effect_file(name, start, &args);
    let mut app = App::new();
    if let Some(path) = &file {
        // The file's folder as an asset source: read, watched and written wherever it is.
        let folder = path.parent().filter(|p| !p.as_os_str().is_empty());
        let folder = std::fs::canonicalize(folder.unwrap_or(Path::new("."))).unwrap_or_else(|e| {
            eprintln!("{name}: {}: {e}", path.display());
            std::process::exit(2)
        });
        app.register_asset_source(
            EFFECT_SOURCE,
            AssetSourceBuilder::platform_default(&folder.to_string_lossy(), None),
        );
    }
    app.add_plugins(DefaultPlugins.set(WindowPlugin {
        primary_window: Some(Window {
            title: format!("bevy_ips: {name}"),
            resolution: WindowResolution::new(1280, 720),
            ..default()
        }),
        ..default()
    }))
    .insert_resource(ClearColor(Color::srgb(0.1, 0.1, 0.1)))
    // The game's fixed rate: 60 Hz, the thesis's (the plugin leaves `Time<Fixed>` alone).
    .insert_resource(Time::<Fixed>::from_seconds(bevy_ips::DEFAULT_TIMESTEP))
    .add_plugins(IpsPlugin::default().with_config(scene.config(IpsConfig {
        seed: args.seed,
        method: args.method.or(scene.method).unwrap_or(method),
        ..default()
    })));
    #[cfg(feature = "egui")]
    app.add_plugins((
        bevy_egui::EguiPlugin::default(),
        bevy_ips::ui::IpsEguiPlugin,
    ));
    if let Some(k) = args.ticks_per_frame {
        let frame = k as f64 * bevy_ips::DEFAULT_TIMESTEP;
        app.insert_resource(bevy::time::TimeUpdateStrategy::ManualDuration(
            core::time::Duration::from_secs_f64(frame),
        ));
    }
    if let Some(field) = args.overlay.as_ref().filter(|f| *f != "off") {
        app.insert_resource(bevy_ips::render::FieldOverlay::of(field.clone()));
    }
    let bounds = scene.bounds;
    let asset = file.as_ref().map(|path| {
        let name = path.file_name().unwrap_or_default().to_string_lossy();
        AssetPath::from(name.into_owned()).with_source(EFFECT_SOURCE)
    });
    if asset.is_none() {
        app.insert_resource(ActiveSpec(scene));
    } else if let Some(m) = args.method {
        // The effect sets the file's method (if it names one) when it first runs: `--method`
        // wins over it.
        app.add_systems(Update, cli_method_wins(m));
    }
    let run = RunState {
        name,
        args,
        frame: 0,
        fps_from: None,
        fps: 0.0,
        shot: None,
        waited: 0,
    };
    app.insert_resource(run)
        .init_resource::<ExtraJson>()
        .add_systems(
            Startup,
            move |mut commands: Commands,
                  plain: Option<Res<PlainCamera>>,
                  server: Res<AssetServer>| {
                if plain.is_some() {
                    commands.spawn(Camera2d);
                } else {
                    commands.spawn(world_camera(bounds));
                }
                match &asset {
                    Some(path) => {
                        commands.spawn(IpsEffect::new(server.load(path.clone())).with_world());
                    }
                    None => commands.queue(|world: &mut World| reset_active_spec(world)),
                }
            },
        )
        .add_systems(Update, (keys, run_control));
    app
}

/// Sets `method` once, on the first frame the effect runs.
fn cli_method_wins(
    method: DetectionMethod,
) -> impl FnMut(Query<&EffectState>, ResMut<DetectionMethod>, Local<bool>) {
    move |effects, mut current, mut done| {
        if !*done && effects.iter().any(|s| s.applied().is_some()) {
            *done = true;
            *current = method;
        }
    }
}

/// Starts the run again: the scene, or the effect files.
pub fn restart(world: &mut World) {
    if world.contains_resource::<ActiveSpec>() {
        reset_active_spec(world);
    } else {
        restart_effects(world);
    }
}

/// The unit direction WASD or the arrow keys point (zero when none or opposite keys are held).
pub fn wasd(keys: &ButtonInput<KeyCode>) -> Vec2 {
    let mut d = Vec2::ZERO;
    for (k, v) in [
        (KeyCode::KeyA, -Vec2::X),
        (KeyCode::ArrowLeft, -Vec2::X),
        (KeyCode::KeyD, Vec2::X),
        (KeyCode::ArrowRight, Vec2::X),
        (KeyCode::KeyW, Vec2::Y),
        (KeyCode::ArrowUp, Vec2::Y),
        (KeyCode::KeyS, -Vec2::Y),
        (KeyCode::ArrowDown, -Vec2::Y),
    ] {
        if keys.pressed(k) {
            d += v;
        }
    }
    d.normalize_or_zero()
}

/// Frame counting, the screenshot and the exit.
#[derive(Resource)]
struct RunState {
    name: &'static str,
    args: ExampleArgs,
    frame: u64,
    fps_from: Option<Instant>,
    fps: f64,
    shot: Option<Arc<AtomicBool>>,
    waited: u64,
}

/// M: next detection method; Space: pause; R: reset; H: hide or show the panel (not while
/// typing into the panel).
fn keys(
    input: Res<ButtonInput<KeyCode>>,
    mut method: ResMut<DetectionMethod>,
    mut time: ResMut<Time<Virtual>>,
    mut commands: Commands,
    #[cfg(feature = "egui")] wants: Res<bevy_egui::input::EguiWantsInput>,
) {
    #[cfg(feature = "egui")]
    if wants.wants_any_keyboard_input() {
        return;
    }
    if input.just_pressed(KeyCode::KeyM) {
        let all = DetectionMethod::ALL;
        let i = all.iter().position(|m| *m == *method).unwrap_or(0);
        *method = all[(i + 1) % all.len()];
        info!("detection method: {}", method.name());
    }
    if input.just_pressed(KeyCode::Space) {
        if time.is_paused() {
            time.unpause();
        } else {
            time.pause();
        }
    }
    if input.just_pressed(KeyCode::KeyR) {
        commands.queue(restart);
    }
    #[cfg(feature = "egui")]
    if input.just_pressed(KeyCode::KeyH) {
        commands.queue(|world: &mut World| {
            let mut state = world.get_resource_or_init::<bevy_ips::ui::PanelState>();
            state.shown = !state.shown;
        });
    }
}

fn run_control(
    mut run: ResMut<RunState>,
    mut commands: Commands,
    mut exit: MessageWriter<AppExit>,
    stats: Res<IpsStats>,
    render: Res<ParticleRenderStats>,
    extra: Res<ExtraJson>,
    effects: Option<Res<EffectStats>>,
) {
    run.frame += 1;
    if run.frame == 60 {
        run.fps_from = Some(Instant::now());
    }
    let Some(frames) = run.args.frames else {
        return;
    };
    if run.frame < frames {
        return;
    }
    if run.frame == frames {
        run.fps = match run.fps_from {
            Some(t) if frames > 60 => (frames - 60) as f64 / t.elapsed().as_secs_f64(),
            _ => 0.0,
        };
    }
    if let Some(path) = run.args.screenshot.clone() {
        if run.shot.is_none() {
            let done = Arc::new(AtomicBool::new(false));
            let flag = done.clone();
            commands
                .spawn(Screenshot::primary_window())
                .observe(save_to_disk(path))
                .observe(move |_: On<ScreenshotCaptured>| flag.store(true, Ordering::SeqCst));
            run.shot = Some(done);
        }
        run.waited += 1;
        let saved = run.shot.as_ref().is_some_and(|d| d.load(Ordering::SeqCst));
        if !saved && run.waited < 300 {
            return;
        }
    }
    let alive: serde_json::Map<String, serde_json::Value> = stats
        .systems
        .iter()
        .map(|s| (s.name.clone(), s.alive.into()))
        .collect();
    let mut line = serde_json::json!({
        "example": run.name,
        "frames": frames,
        "fps": (run.fps * 100.0).round() / 100.0,
        "draws": render.draws(),
        "instances": render.instances(),
        "extract_ms": (render.mean_ms(RenderPhase::Extract) * 1000.0).round() / 1000.0,
        "prepare_ms": (render.mean_ms(RenderPhase::Prepare) * 1000.0).round() / 1000.0,
        "alive": alive,
        "reloads": effects.as_ref().map_or(0, |e| e.reloads),
        "effect_errors": effects.as_ref().map_or(0, |e| e.failures),
    });
    if let Some(map) = line.as_object_mut() {
        map.extend(extra.0.clone());
    }
    println!("{line}");
    exit.write(AppExit::Success);
}
