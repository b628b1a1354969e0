//! The live figures the panel shows, sampled every frame.

use std::collections::VecDeque;

use bevy::prelude::*;

use crate::stats::IpsStats;

/// Frame times and per-second rates for the panel.
#[derive(Resource, Debug, Default)]
pub struct PanelFigures {
    /// The last frame times in milliseconds (newest last).
    pub frame_ms: VecDeque<f32>,
    /// Frames per second, smoothed.
    pub fps: f32,
    /// Contacts per second, over the last second.
    pub contacts_per_s: f32,
    /// Reactions per second, over the last second.
    pub reactions_per_s: f32,
    window: f32,
    contacts_at: u64,
    reactions_at: u64,
}

/// How many frame times the plot keeps.
pub const PLOT_FRAMES: usize = 180;

/// `Update`: samples the frame time and, once a second, the contact and reaction rates.
pub fn sample_figures(
    time: Res<Time<Real>>,
    stats: Option<Res<IpsStats>>,
    mut f: ResMut<PanelFigures>,
) {
    let Some(stats) = stats else { return };
    let dt = time.delta_secs();
    if dt <= 0.0 {
        return;
    }
    f.frame_ms.push_back(dt * 1000.0);
    while f.frame_ms.len() > PLOT_FRAMES {
        f.frame_ms.pop_front();
    }
    f.fps = if f.fps == 0.0 {
        1.0 / dt
    } else {
        0.9 * f.fps + 0.1 / dt
    };
    f.window += dt;
    let reactions: u64 = stats.reactions.iter().map(|r| r.total).sum();
    if f.window >= 1.0 {
        f.contacts_per_s = stats.total_contacts.saturating_sub(f.contacts_at) as f32 / f.window;
        f.reactions_per_s = reactions.saturating_sub(f.reactions_at) as f32 / f.window;
        f.contacts_at = stats.total_contacts;
        f.reactions_at = reactions;
        f.window = 0.0;
    }
}
