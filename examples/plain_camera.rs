//! The yardstick for an empty frame: a plain Bevy app with nothing of this crate, the same
//! 1280 × 720 window and clear colour as the examples, and a `Camera2d`. Prints one JSON line
//! with `fps` (the mean after the first 60 frames), to set beside `stress --n 0`.
//!
//! ```text
//! cargo run --release --features winit --example plain_camera -- --frames 400
//! ```

use std::time::Instant;

use bevy::prelude::*;
use bevy::window::WindowResolution;

/// Frames to run, and when the 60th began.
#[derive(Resource)]
struct Run {
    frames: u64,
    frame: u64,
    from: Option<Instant>,
}

fn main() {
    let mut frames = 400;
    let mut parser = lexopt::Parser::from_env();
    while let Some(arg) = parser.next().unwrap_or_else(|e| fail(e.to_string())) {
        match arg {
            lexopt::Arg::Long("frames") => {
                let v = parser.value().unwrap_or_else(|e| fail(e.to_string()));
                frames = v
                    .to_string_lossy()
                    .parse::<u64>()
                    .ok()
                    .filter(|&n| n > 60)
                    .unwrap_or_else(|| {
                        fail(format!("--frames: expected a count above 60, got {v:?}"))
                    });
            }
            other => fail(other.unexpected().to_string()),
        }
    }
    App::new()
        .add_plugins(DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window {
                title: "plain Camera2d".into(),
                resolution: WindowResolution::new(1280, 720),
                ..default()
            }),
            ..default()
        }))
        .insert_resource(ClearColor(Color::srgb(0.1, 0.1, 0.1)))
        .insert_resource(Run {
            frames,
            frame: 0,
            from: None,
        })
        .add_systems(Startup, |mut commands: Commands| {
            commands.spawn(Camera2d);
        })
        .add_systems(Last, count)
        .run();
}

/// Counts frames; after the last, prints the JSON line and exits.
fn count(mut run: ResMut<Run>, mut exit: MessageWriter<AppExit>) {
    run.frame += 1;
    if run.frame == 60 {
        run.from = Some(Instant::now());
    }
    if run.frame < run.frames {
        return;
    }
    let fps = run.from.map_or(0.0, |t| {
        (run.frames - 60) as f64 / t.elapsed().as_secs_f64()
    });
    let fps = (fps * 100.0).round() / 100.0;
    println!(
        "{}",
        serde_json::json!({"example": "plain_camera", "frames": run.frames, "fps": fps})
    );
    exit.write(AppExit::Success);
}

fn fail(message: String) -> ! {
    eprintln!("plain_camera: {message}");
    std::process::exit(2)
}
