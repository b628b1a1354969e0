//! A `--frames` run: the frame count, the screenshot of the last frame and the JSON line.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use bevy::diagnostic::DiagnosticsStore;
use bevy::platform::time::Instant;
use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured, save_to_disk};
use bevy_ips::effects::EffectStats;
use bevy_ips::prelude::*;
use bevy_ips::render::{ParticleRenderStats, RenderPhase};
use serde_json::{Map, Value, json};

use super::ExampleArgs;

/// Fields a tool adds to its JSON line (its own counters), kept up to date as it runs. An
/// example publishes diagnostics under its name instead, which a game keeps without the harness.
#[derive(Resource, Debug, Clone, Default)]
pub struct ExtraJson(pub Map<String, Value>);

/// Frame counting, the screenshot and the exit.
#[derive(Resource)]
pub(crate) struct RunState {
    name: &'static str,
    frame: u64,
    fps_from: Option<Instant>,
    fps: f64,
    shot: Option<Arc<AtomicBool>>,
    waited: u64,
}

impl RunState {
    pub(crate) fn new(name: &'static str) -> Self {
        Self {
            name,
            frame: 0,
            fps_from: None,
            fps: 0.0,
            shot: None,
            waited: 0,
        }
    }
}

/// Counts frames; after `--frames` (and the screenshot, if asked), prints the JSON line and exits.
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_control(
    mut run: ResMut<RunState>,
    args: Res<ExampleArgs>,
    mut commands: Commands,
    mut exit: MessageWriter<AppExit>,
    stats: Option<Res<IpsStats>>,
    render: Option<Res<ParticleRenderStats>>,
    extra: Res<ExtraJson>,
    effects: Option<Res<EffectStats>>,
    diagnostics: Option<Res<DiagnosticsStore>>,
) {
    run.frame += 1;
    if run.frame == 60 {
        run.fps_from = Some(Instant::now());
    }
    let Some(frames) = args.frames else {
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
    if let Some(path) = args.screenshot.clone() {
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
    let alive: Map<String, Value> = stats
        .iter()
        .flat_map(|s| s.systems.iter())
        .map(|s| (s.name.clone(), s.alive.into()))
        .collect();
    let ms = |phase| {
        render
            .as_ref()
            .map_or(0.0, |r| (r.mean_ms(phase) * 1000.0).round() / 1000.0)
    };
    let mut line = json!({
        "example": run.name,
        "frames": frames,
        "fps": (run.fps * 100.0).round() / 100.0,
        "draws": render.as_ref().map_or(0, |r| r.draws()),
        "instances": render.as_ref().map_or(0, |r| r.instances()),
        "extract_ms": ms(RenderPhase::Extract),
        "prepare_ms": ms(RenderPhase::Prepare),
        "alive": alive,
        "reloads": effects.as_ref().map_or(0, |e| e.reloads),
        "effect_errors": effects.as_ref().map_or(0, |e| e.failures),
    });
    if let Some(map) = line.as_object_mut() {
        map.extend(extra.0.clone());
        map.extend(own_diagnostics(run.name, diagnostics.as_deref()));
    }
    println!("{line}");
    exit.write(AppExit::Success);
}

/// The latest value of every diagnostic under `name/`, keyed by the rest of its path.
fn own_diagnostics(name: &str, store: Option<&DiagnosticsStore>) -> Map<String, Value> {
    let prefix = format!("{name}/");
    store
        .into_iter()
        .flat_map(|s| s.iter())
        .filter_map(|d| {
            let key = d.path().as_str().strip_prefix(&prefix)?;
            let v = d.value()?;
            Some((key.to_string(), ((v * 100.0).round() / 100.0).into()))
        })
        .collect()
}
