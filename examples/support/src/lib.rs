//! The examples' harness: what a scripted or tested run needs and a game does not, in one plugin
//! an example adds first, on one line. Delete that line and the example is a plain Bevy app a
//! game can copy.
//!
//! [`ExamplePlugin`] reads the command line (`--frames N`, `--screenshot FILE`, `--method NAME`,
//! `--seed S`, `--effect FILE`, `--overlay FIELD`, `--ticks-per-frame K`, and the example's own
//! options it [allows](ExamplePlugin::allows)), adds the keys (M: next detection method, Space:
//! pause, R: restart, H: hide or show the panel), and at the end of a `--frames` run saves the
//! screenshot and prints one JSON line: the frame rate, the particle draws, the live particles of
//! each system, the effect reloads and every diagnostic the example publishes under its own name
//! (`"demo/heat"` is printed as `"heat"`).

pub mod cli;
mod run;

use std::path::{Path, PathBuf};

use bevy::asset::AssetPath;
use bevy::asset::io::AssetSourceBuilder;
use bevy::prelude::*;
use bevy::window::PrimaryWindow;
use bevy_ips::effects::{ActiveSpec, EffectState, IpsEffect, reset_active_spec, restart_effects};
use bevy_ips::prelude::*;

use cli::{Cli, Long};
pub use run::ExtraJson;

/// The options every example takes, listed in its `--help`.
const USAGE_OPTIONS: &str = "\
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

/// The most frames `--frames` takes (about 46 hours at 60 frames a second).
const MAX_FRAMES: u64 = 10_000_000;

/// The asset source an `--effect` file is read (and watched, and saved) through: its folder,
/// wherever it is.
const EFFECT_SOURCE: &str = "ips_effect";

/// The harness of one example. Add it before `DefaultPlugins` (it registers the asset source of
/// an `--effect` file, which must come before the asset server).
pub struct ExamplePlugin {
    name: &'static str,
    about: &'static str,
    own: Vec<(&'static str, &'static str)>,
    parsed: Option<ExampleArgs>,
}

impl ExamplePlugin {
    /// The harness of the example `name`, whose `--help` starts with `about`.
    pub fn new(name: &'static str, about: &'static str) -> Self {
        Self {
            name,
            about,
            own: Vec::new(),
            parsed: None,
        }
    }

    /// Reads the command line now, handing each option the harness does not know to `extra`
    /// (`extra(cli, flag)` reads `--flag` and its value from `cli` and returns whether it knew
    /// it): for a tool with many options of its own, read before its app is built.
    pub fn parse_with(mut self, extra: impl FnMut(&mut Cli, &str) -> bool) -> Self {
        self.parsed = Some(self.parse(extra));
        self
    }

    /// An option of the example's own, `--flag VALUE`, that the example reads itself: the harness
    /// lists it in `--help` with `help` and lets it pass.
    pub fn allows(mut self, flag: &'static str, help: &'static str) -> Self {
        self.own.push((flag, help));
        self
    }

    fn usage(&self) -> String {
        let mut usage = format!(
            "Usage: {} [OPTIONS]\n\n{}\n\n{USAGE_OPTIONS}",
            self.name, self.about
        );
        for (flag, help) in &self.own {
            usage.push_str(&format!("\n  --{flag} {help}"));
        }
        usage
    }

    fn parse(&self, mut extra: impl FnMut(&mut Cli, &str) -> bool) -> ExampleArgs {
        let mut cli = Cli::from_env(self.name, self.usage());
        let mut a = ExampleArgs::default();
        while let Some(arg) = cli.next_arg() {
            match arg {
                Long("frames") => a.frames = Some(cli.count("frames", MAX_FRAMES)),
                Long("screenshot") => a.screenshot = Some(PathBuf::from(cli.raw("screenshot"))),
                Long("method") => a.method = Some(cli.method("method")),
                Long("seed") => a.seed = Some(cli.value("seed")),
                Long("effect") => a.effect = Some(PathBuf::from(cli.raw("effect"))),
                Long("overlay") => a.overlay = Some(cli.raw("overlay")),
                Long("ticks-per-frame") => match cli.count("ticks-per-frame", 4) {
                    0 => cli.fail("--ticks-per-frame: must be a whole number from 1 to 4"),
                    k => a.ticks_per_frame = Some(k as u32),
                },
                Long(flag) if self.own.iter().any(|(f, _)| *f == flag) => {
                    let flag = flag.to_string();
                    let _ = cli.raw(&flag);
                }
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
}

/// What the command line asked of the harness.
#[derive(Resource, Debug, Clone, Default)]
pub struct ExampleArgs {
    /// Exit after this many frames.
    pub frames: Option<u64>,
    /// Save a PNG of the last frame here.
    pub screenshot: Option<PathBuf>,
    /// Start with this detection method.
    pub method: Option<DetectionMethod>,
    /// The seed.
    pub seed: Option<u64>,
    /// Run this effect file instead of the example's own.
    pub effect: Option<PathBuf>,
    /// Draw this field as a colour map.
    pub overlay: Option<String>,
    /// Advance the game's clock by this many ticks a frame, whatever the wall clock does.
    pub ticks_per_frame: Option<u32>,
}

impl Plugin for ExamplePlugin {
    fn build(&self, app: &mut App) {
        let args = match &self.parsed {
            Some(args) => args.clone(),
            None => self.parse(|_, _| false),
        };
        if let Some(path) = &args.effect {
            register_effect_folder(app, self.name, path);
            app.add_observer(run_effect_file);
        }
        if let Some(m) = args.method {
            // An effect sets its file's method when it first runs: `--method` wins over it.
            app.add_systems(Update, cli_method_wins(m));
        }
        app.insert_resource(args)
            .insert_resource(run::RunState::new(self.name))
            .init_resource::<ExtraJson>()
            .add_systems(Update, (keys, run::run_control));
    }

    fn finish(&self, app: &mut App) {
        let args = app.world().resource::<ExampleArgs>().clone();
        let world = app.world_mut();
        if let Some(seed) = args.seed {
            world.resource_mut::<IpsConfig>().seed = seed;
        }
        if let Some(m) = args.method {
            world.resource_mut::<IpsConfig>().method = m;
            *world.resource_mut::<DetectionMethod>() = m;
        }
        if let Some(k) = args.ticks_per_frame {
            let frame = k as f64 * world.resource::<Time<Fixed>>().timestep().as_secs_f64();
            world.insert_resource(bevy::time::TimeUpdateStrategy::ManualDuration(
                core::time::Duration::from_secs_f64(frame),
            ));
        }
        match args.overlay.as_deref() {
            Some("off") => {
                world.remove_resource::<bevy_ips::render::FieldOverlay>();
            }
            Some(field) => world.insert_resource(bevy_ips::render::FieldOverlay::of(field)),
            None => {}
        }
        let mut windows = world.query_filtered::<&mut Window, With<PrimaryWindow>>();
        if let Ok(mut window) = windows.single_mut(world)
            && window.title == Window::default().title
        {
            window.title = format!("bevy_ips: {}", self.name);
        }
    }
}

/// The `--effect` file's folder as an asset source: read, watched and written wherever it is.
fn register_effect_folder(app: &mut App, name: &str, path: &Path) {
    let folder = path.parent().filter(|p| !p.as_os_str().is_empty());
    let folder = std::fs::canonicalize(folder.unwrap_or(Path::new("."))).unwrap_or_else(|e| {
        cli::fail(name, format!("{}: {e}", path.display()));
    });
    if !path.is_file() {
        cli::fail(name, format!("{}: no such file", path.display()));
    }
    app.register_asset_source(
        EFFECT_SOURCE,
        AssetSourceBuilder::platform_default(&folder.to_string_lossy(), None),
    );
}

/// Every effect the example spawns runs the `--effect` file instead of its own.
fn run_effect_file(
    add: On<Add, IpsEffect>,
    args: Res<ExampleArgs>,
    server: Res<AssetServer>,
    mut effects: Query<&mut IpsEffect>,
) {
    let (Some(path), Ok(mut effect)) = (&args.effect, effects.get_mut(add.entity)) else {
        return;
    };
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    let asset = AssetPath::from(name.into_owned()).with_source(EFFECT_SOURCE);
    effect.handle = server.load(asset);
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

/// Starts the run again: the spec built in code, or the effect files.
pub fn restart(world: &mut World) {
    if world.contains_resource::<ActiveSpec>() {
        reset_active_spec(world);
    } else {
        restart_effects(world);
    }
}

/// M: next detection method; Space: pause; R: restart; H: hide or show the panel (not while
/// typing into the panel).
fn keys(
    input: Res<ButtonInput<KeyCode>>,
    mut method: ResMut<DetectionMethod>,
    mut time: ResMut<Time<Virtual>>,
    mut commands: Commands,
    wants: Option<Res<bevy_egui::input::EguiWantsInput>>,
) {
    if wants.is_some_and(|w| w.wants_any_keyboard_input()) {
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
    if input.just_pressed(KeyCode::KeyH) {
        commands.queue(|world: &mut World| {
            let mut state = world.get_resource_or_init::<bevy_ips::ui::PanelState>();
            state.shown = !state.shown;
        });
    }
}
