//! Campfire in a storm: the game-style demo.
//!
//! A campfire burns at the bottom of the screen. Clouds drift overhead dropping rain and snow,
//! and the storm grows stronger every second. Rain that falls into fire puts it out but
//! evaporates into steam. Both fires warm the air (a heat field): snow melts into rain where
//! the air is above 0°, rain boils into steam above 100°, and steam condenses back into rain
//! where it has cooled below 60°. You carry a torch: its flame boils the rain it meets into
//! steam and its heat melts the snow; its flame moves with it (a local-space emitter) and keeps
//! some of the way you swing it; hold it
//! above the campfire to stop the storm before it reaches it. The campfire feeds on the heat at
//! its bed, which the torch warms too little to keep it alive by itself, so once it weakens it
//! dies fast. Keep it burning as long as you can.
//!
//! Left alone, the storm puts the fire out in about 35 s (`--autoplay idle`: 34.4 s); the torch
//! held under the heaviest rain keeps it burning past two minutes (`--autoplay guard`); "best"
//! keeps the longest survival across restarts. The game runs on the simulation's clock (ticks of `Time<Fixed>`),
//! so a slow frame does not shorten the fight.
//!
//! Keys: move the torch with the mouse, or with WASD / the arrow keys; M next detection method,
//! Space pause, R restart. `--autoplay idle|guard`: the torch plays itself (idle: parked in a
//! corner; guard: held under the heaviest rain coming down on the fire), each frame advancing
//! the game four ticks (1/15 s), so the run is the same on any machine. The game publishes its
//! figures as diagnostics: `demo/heat` (0 when the fire is out), `demo/survived_s` and
//! `demo/best_s`.
//!
//! ```text
//! cargo run --release --features egui,winit --example demo
//! ```

use bevy::diagnostic::{Diagnostic, DiagnosticPath, Diagnostics, RegisterDiagnostic};
use bevy::prelude::*;
use bevy::window::PrimaryWindow;
use bevy_ips::IpsRun;
use bevy_ips::config::THESIS_BOUNDS;
use bevy_ips::fields::Fields;
use bevy_ips::prelude::*;
use bevy_ips::render::world_camera;
use bevy_ips::sim::ParticleSystemRegistry;
use bevy_ips::ui::IpsEguiPlugin;

/// The heat field of the effect file.
const HEAT: &str = "heat";
/// The game's figures.
const HEAT_NOW: DiagnosticPath = DiagnosticPath::const_new("demo/heat");
const SURVIVED: DiagnosticPath = DiagnosticPath::const_new("demo/survived_s");
const BEST: DiagnosticPath = DiagnosticPath::const_new("demo/best_s");

/// Degrees above the air's ambient at the campfire's bed when it burns at full heat.
const FULL_HEAT: f32 = 120.0;
/// The campfire's emission at full heat.
const CAMPFIRE_RATE: f32 = 450.0;
/// Seconds of kindling: the fire is lit at full rate before its heat counts.
const KINDLING_S: f32 = 5.0;
/// Below this share of its full heat the campfire is out.
const OUT_BELOW: f32 = 0.15;
/// Seconds for the storm to grow by its starting strength.
const STORM_GROWTH_S: f32 = 60.0;
/// Torch speed with the keys, world units per second.
const TORCH_SPEED: f32 = 1.6;

/// How the torch moves by itself.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Eq)]
enum Autoplay {
    /// Parked in the top-right corner, far from the fire.
    Idle,
    /// Held under the heaviest rain coming down on the fire.
    Guard,
}

/// The game's clock: 60 ticks a second.
const TICK_HZ: f64 = 60.0;

/// The ticks in each frame of an autoplayed run: a fixed step, so the run is the same on any
/// machine; four, the most the plugin runs in a frame by default, so none is put off.
const AUTOPLAY_TICKS: u32 = 4;

/// The game's state.
#[derive(Resource, Default)]
struct Game {
    /// Simulated seconds since the fire was lit.
    elapsed: f32,
    heat: f32,
    out: bool,
    best: f32,
}

fn main() {
    let autoplay = autoplay_from_args();
    let mut app = App::new();
    // The examples' harness (keys, --frames, --screenshot, the JSON line): delete to copy.
    app.add_plugins(
        bevy_ips_examples::ExamplePlugin::new("demo", ABOUT).allows("autoplay", "idle|guard"),
    );
    app.add_plugins(DefaultPlugins)
        .add_plugins(IpsPlugin::default().with_config(IpsConfig {
            method: DetectionMethod::Probabilistic,
            ..IpsConfig::thesis()
        }))
        .add_plugins((bevy_egui::EguiPlugin::default(), IpsEguiPlugin))
        .insert_resource(Time::<Fixed>::from_hz(TICK_HZ))
        .insert_resource(ClearColor(Color::srgb(0.1, 0.1, 0.1)))
        .register_diagnostic(Diagnostic::new(HEAT_NOW))
        .register_diagnostic(Diagnostic::new(SURVIVED))
        .register_diagnostic(Diagnostic::new(BEST))
        .init_resource::<Game>()
        .add_systems(Startup, setup)
        .add_systems(FixedUpdate, (storm, campfire).chain().before(IpsRun))
        .add_systems(Update, (title, report))
        .add_systems(bevy_egui::EguiPrimaryContextPass, game_window);
    if let Some(a) = autoplay {
        app.insert_resource(a)
            .insert_resource(bevy::time::TimeUpdateStrategy::ManualDuration(
                Time::<Fixed>::from_hz(TICK_HZ).timestep() * AUTOPLAY_TICKS,
            ))
            .add_systems(FixedUpdate, play.before(IpsRun));
    } else {
        app.add_systems(
            PostUpdate,
            move_torch.after(bevy_egui::EguiPostUpdateSet::ProcessOutput),
        );
    }
    app.run();
}

const ABOUT: &str = "Campfire in a storm: carry the torch (mouse or WASD) to keep the campfire burning. Keys: M next method, Space pause, R restart.";

/// `--autoplay idle|guard` from the command line, if given; anything else exits 2.
fn autoplay_from_args() -> Option<Autoplay> {
    let args: Vec<String> = std::env::args().collect();
    let i = args.iter().position(|a| a == "--autoplay")?;
    match args.get(i + 1).map(String::as_str) {
        Some("idle") => Some(Autoplay::Idle),
        Some("guard") => Some(Autoplay::Guard),
        other => {
            eprintln!("demo: --autoplay: expected idle or guard, got {other:?}");
            std::process::exit(2)
        }
    }
}

/// The camera on the thesis world and the effect, which sets the world.
fn setup(mut commands: Commands, assets: Res<AssetServer>) {
    commands.spawn(world_camera(THESIS_BOUNDS));
    let effect = assets.load("effects/demo.ips.ron");
    commands.spawn(IpsEffect::new(effect).with_world());
}

/// The emitter feeding the system called `name`.
fn emitter_of<'a>(
    name: &str,
    registry: &ParticleSystemRegistry,
    emitters: &'a mut Query<(&mut Emitter, &mut Transform, &EmitsInto)>,
) -> Option<(Mut<'a, Emitter>, Mut<'a, Transform>)> {
    let target = registry.entity(registry.index_of(name)?);
    emitters
        .iter_mut()
        .find(|(_, _, into)| into.0 == target)
        .map(|(e, t, _)| (e, t))
}

/// The torch follows the mouse (unless the pointer is over the panel) or the keys.
///
/// With the panel it runs in `PostUpdate` after egui's pass, when `EguiWantsInput` describes this
/// frame's pointer: in `Update` it still describes the last frame's, and a pointer that has just
/// jumped onto the panel would pull the torch under it.
fn move_torch(
    keys: Res<ButtonInput<KeyCode>>,
    time: Res<Time>,
    window: Single<&Window, With<PrimaryWindow>>,
    camera: Single<(&Camera, &GlobalTransform)>,
    registry: Res<ParticleSystemRegistry>,
    mut emitters: Query<(&mut Emitter, &mut Transform, &EmitsInto)>,
    wants: Res<bevy_egui::input::EguiWantsInput>,
) {
    // The panel keeps the pointer while it is over it, and the keys while one of its fields has
    // focus (typing "w" into a field must not move the torch).
    let (over_panel, typing) = (
        wants.wants_any_pointer_input(),
        wants.wants_any_keyboard_input(),
    );
    let Some((_, mut t)) = emitter_of("torch", &registry, &mut emitters) else {
        return;
    };
    let (camera, cam_t) = *camera;
    if !over_panel
        && let Some(cursor) = window.cursor_position()
        && let Ok(world) = camera.viewport_to_world_2d(cam_t, cursor)
    {
        t.translation = world.extend(0.0);
        return;
    }
    if typing {
        return;
    }
    let d = wasd(&keys);
    let b = THESIS_BOUNDS;
    let p = (t.translation.truncate() + d * TORCH_SPEED * time.delta_secs()).clamp(b.min, b.max);
    t.translation = p.extend(0.0);
}

/// The clouds drift and the storm grows, on the simulation's clock (one call a tick).
fn storm(
    time: Res<Time>,
    mut game: ResMut<Game>,
    registry: Res<ParticleSystemRegistry>,
    mut emitters: Query<(&mut Emitter, &mut Transform, &EmitsInto)>,
) {
    if !game.out {
        game.elapsed += time.delta_secs();
    }
    let t = game.elapsed;
    let strength = storm_strength(t);
    if let Some((mut e, mut tr)) = emitter_of("rain", &registry, &mut emitters) {
        tr.translation.x = 0.5 * (0.31 * t).sin();
        e.rate = 150.0 * strength;
    }
    if let Some((mut e, mut tr)) = emitter_of("snow", &registry, &mut emitters) {
        tr.translation.x = -0.9 * (0.23 * t + 1.0).sin();
        e.rate = 25.0 * strength;
    }
}

/// How many times stronger than at the start the storm is after `t` seconds.
fn storm_strength(t: f32) -> f32 {
    1.0 + t / STORM_GROWTH_S
}

/// The campfire feeds on its own heat: the heat field at its bed (what rain and snow take from
/// it, and the torch cannot replace) sets the rate of its flames, so once weakened it dies
/// fast.
fn campfire(
    stats: Res<IpsStats>,
    fields: Res<Fields>,
    mut game: ResMut<Game>,
    registry: Res<ParticleSystemRegistry>,
    mut emitters: Query<(&mut Emitter, &mut Transform, &EmitsInto)>,
) {
    // Restarted (R): the scene was respawned and the fire is alive again.
    if game.out && stats.tick < 30 {
        *game = Game {
            best: game.best,
            ..default()
        };
    }
    let Some((mut e, bed)) = emitter_of("fire", &registry, &mut emitters) else {
        return;
    };
    let bed = bed.translation.truncate();
    let warmth = fields
        .get(HEAT)
        .map_or(0.0, |h| h.sample(bed) - h.spec().ambient);
    game.heat = (warmth / FULL_HEAT).clamp(0.0, 1.0);
    if game.elapsed > KINDLING_S && game.heat < OUT_BELOW && !game.out {
        game.out = true;
        game.heat = 0.0;
        game.best = game.best.max(game.elapsed);
    }
    // Kindling: the first seconds burn at the full rate whatever the heat.
    let kindling = if game.elapsed < KINDLING_S { 1.0 } else { 0.05 };
    e.rate = if game.out {
        0.0
    } else {
        CAMPFIRE_RATE * game.heat.powf(0.75).max(kindling)
    };
}

/// The torch by itself (`--autoplay`), one move a tick: parked in a corner, or guarding the fire
/// from the heaviest rain above it.
fn play(
    mode: Res<Autoplay>,
    time: Res<Time>,
    registry: Res<ParticleSystemRegistry>,
    pools: Query<&ParticlePool>,
    mut emitters: Query<(&mut Emitter, &mut Transform, &EmitsInto)>,
) {
    let target = match *mode {
        Autoplay::Idle => Vec2::new(1.6, 0.85),
        Autoplay::Guard => {
            let rain = registry
                .index_of("rain")
                .and_then(|i| pools.get(registry.entity(i)).ok());
            Vec2::new(rain.map_or(0.0, heaviest_rain_x), -0.45)
        }
    };
    let Some((_, mut t)) = emitter_of("torch", &registry, &mut emitters) else {
        return;
    };
    let at = t.translation.truncate();
    let step = (target - at).clamp_length_max(TORCH_SPEED * time.delta_secs());
    t.translation = (at + step).extend(0.0);
}

/// The x of the heaviest rain coming down on the fire: of the drops above it (within 0.6 of its
/// x, between y = −0.5 and 0.5), the centre of the 0.1-wide column with the most.
fn heaviest_rain_x(rain: &ParticlePool) -> f32 {
    let mut columns = [0u32; 12];
    for p in rain.positions() {
        if p.y > -0.5 && p.y < 0.5 && p.x.abs() < 0.6 {
            let k = ((p.x + 0.6) / 0.1) as usize;
            columns[k.min(11)] += 1;
        }
    }
    let (k, _) = columns
        .iter()
        .enumerate()
        .max_by_key(|(k, n)| (**n, core::cmp::Reverse(k.abs_diff(6))))
        .unwrap_or((6, &0));
    -0.55 + 0.1 * k as f32
}

/// The game's figures, as diagnostics.
fn report(game: Res<Game>, mut diagnostics: Diagnostics) {
    diagnostics.add_measurement(&HEAT_NOW, || game.heat as f64);
    diagnostics.add_measurement(&SURVIVED, || game.elapsed as f64);
    diagnostics.add_measurement(&BEST, || game.best as f64);
}

/// The unit direction WASD or the arrow keys point (zero when none or opposite keys are held).
fn wasd(keys: &ButtonInput<KeyCode>) -> Vec2 {
    let key = |a: KeyCode, b: KeyCode| (keys.pressed(a) || keys.pressed(b)) as i32 as f32;
    let x = key(KeyCode::KeyD, KeyCode::ArrowRight) - key(KeyCode::KeyA, KeyCode::ArrowLeft);
    let y = key(KeyCode::KeyW, KeyCode::ArrowUp) - key(KeyCode::KeyS, KeyCode::ArrowDown);
    Vec2::new(x, y).normalize_or_zero()
}

fn status(game: &Game) -> String {
    if game.out {
        format!(
            "The campfire is out after {:.1} s. R to try again.",
            game.elapsed
        )
    } else {
        format!(
            "Campfire heat {:.0}% · survived {:.1} s",
            game.heat * 100.0,
            game.elapsed
        )
    }
}

/// The score in the window title.
fn title(game: Res<Game>, mut window: Single<&mut Window, With<PrimaryWindow>>) {
    window.title = format!(
        "bevy_ips demo — {} · best {:.1} s",
        status(&game),
        game.best
    );
}

/// The score beside the panel.
fn game_window(game: Res<Game>, mut contexts: bevy_egui::EguiContexts) -> Result {
    use bevy_egui::egui;
    egui::Window::new("Campfire")
        .anchor(egui::Align2::RIGHT_TOP, [-10.0, 10.0])
        .resizable(false)
        .show(contexts.ctx_mut()?, |ui| {
            ui.add(egui::ProgressBar::new(game.heat).text("heat"));
            ui.label(status(&game));
            ui.label(format!(
                "best {:.1} s · storm ×{:.1}",
                game.best,
                storm_strength(game.elapsed)
            ));
            ui.label("Hold the torch (mouse or WASD) over the fire.");
        });
    Ok(())
}
