//! What a game gets with no settings, in a real window: `DefaultPlugins`, `IpsPlugin::default()`,
//! a plain `Camera2d` and a preset spawned in code show particles; `rules_in_code` (no file, no
//! harness) puts flames out with its rain.

use std::io::Read;
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured, save_to_disk};
use bevy::window::WindowResolution;
use bevy_ips::prelude::*;

use super::{Shot, example_path};

/// Runs the plain game in this process (a window's event loop can be made once a process: run it
/// last) and checks its screenshot: fire, orange, around the fire preset's place (0, −288), and
/// the clear colour elsewhere.
pub fn the_default_plugin_shows_a_preset_in_a_plain_camera2d() -> Result<(), String> {
    let path = std::env::temp_dir().join(format!("ips_defaults_{}.png", std::process::id()));
    let shot_path = path.clone();
    let done = Arc::new(AtomicBool::new(false));
    let flag = done.clone();
    let mut frame = 0u32;
    App::new()
        .add_plugins(DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window {
                resolution: WindowResolution::new(1280, 720),
                ..default()
            }),
            ..default()
        }))
        .add_plugins(IpsPlugin::default())
        .insert_resource(ClearColor(Color::BLACK))
        .add_systems(Startup, |mut commands: Commands| {
            commands.spawn(Camera2d);
            presets::fire().spawn(&mut commands);
        })
        .add_systems(
            Update,
            move |mut commands: Commands, mut exit: MessageWriter<AppExit>| {
                frame += 1;
                if frame == 120 {
                    let flag = flag.clone();
                    commands
                        .spawn(Screenshot::primary_window())
                        .observe(save_to_disk(shot_path.clone()))
                        .observe(move |_: On<ScreenshotCaptured>| {
                            flag.store(true, Ordering::SeqCst)
                        });
                }
                if frame > 120 && (done.load(Ordering::SeqCst) || frame > 600) {
                    exit.write(AppExit::Success);
                }
            },
        )
        .run();
    let shot = Shot::load(&path)?;
    let _ = std::fs::remove_file(&path);
    let (w, h) = shot.size();
    let fire_like = |c: [u8; 3]| c[0] > 120 && c[2] < 80 && c[1] < c[0];
    // World (0, −288) is 288 px below the window's centre; the flames rise from there.
    let (cx, base) = (w / 2, h / 2 + 288 * h / 720);
    let near = shot.count(cx - 150, cx + 150, h / 4, (base + 30).min(h), &fire_like);
    let far = shot.count(0, w / 5, 0, h, &fire_like) + shot.count(w * 4 / 5, w, 0, h, &fire_like);
    let report = format!("{w}x{h}: fire near its place {near}, at the sides {far}");
    println!("    {report}");
    if near < 300 {
        return Err(format!("no fire around the preset's place ({report})"));
    }
    if far > 0 {
        return Err(format!("fire far from the preset's place ({report})"));
    }
    Ok(())
}

/// Runs `rules_in_code` for a while and reads its log: the rain puts flames out, and steam rises.
pub fn rules_in_code_puts_out_flames() -> Result<(), String> {
    let path = example_path("rules_in_code");
    let mut child = Command::new(&path)
        .env("BEVY_ASSET_ROOT", env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run {}: {e}", path.display()))?;
    // Read both pipes as it runs, so a full pipe never stops it.
    let readers: Vec<_> = [
        child
            .stdout
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
        child
            .stderr
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
    ]
    .into_iter()
    .flatten()
    .map(|mut pipe| {
        std::thread::spawn(move || {
            let mut text = String::new();
            let _ = pipe.read_to_string(&mut text);
            text
        })
    })
    .collect();
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(12) {
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            return Err(format!("rules_in_code exited by itself with {status}"));
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    let _ = child.kill();
    let _ = child.wait();
    let log: String = readers.into_iter().filter_map(|r| r.join().ok()).collect();
    let last = log
        .lines()
        .rev()
        .find(|l| l.contains("flames put out:"))
        .ok_or_else(|| format!("no report in the log: {}", tail(&log)))?;
    let number = |key: &str| -> Option<u64> {
        let at = last.find(key)? + key.len();
        last[at..]
            .trim_start()
            .split(|c: char| !c.is_ascii_digit())
            .next()?
            .parse()
            .ok()
    };
    let (out, steam) = (number("flames put out:"), number("steam rising:"));
    println!("    {last}");
    match (out, steam) {
        (Some(out), Some(_)) if out > 0 => Ok(()),
        _ => Err(format!("the rain put no flame out: {last}")),
    }
}

fn tail(log: &str) -> String {
    let lines: Vec<&str> = log.lines().rev().take(6).collect();
    lines.into_iter().rev().collect::<Vec<_>>().join(" | ")
}
