//! The egui tuning panel (feature `egui`): [`IpsEguiPlugin`], added next to
//! [`IpsPlugin`](crate::IpsPlugin) and bevy_egui's `EguiPlugin`.
//!
//! Per system: emission rate, pool capacity (resized live without losing particles), lifetime and
//! gravity; the grid cell size; the detection method; the seed and a reset; live figures (FPS,
//! milliseconds per [`IpsSystems`](crate::IpsSystems) set, alive per system, contacts and
//! reactions per second) and a frame-time plot. Pointer input over the panel is reported by
//! bevy_egui's `EguiWantsInput`; games gate their own input on
//! `bevy_egui::input::egui_wants_any_pointer_input` (the examples do).

mod figures;
mod panel;

pub use figures::PanelFigures;

use bevy::prelude::*;
use bevy_egui::EguiPrimaryContextPass;

/// The tuning panel.
#[derive(Default)]
pub struct IpsEguiPlugin;

impl Plugin for IpsEguiPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<PanelFigures>()
            .add_systems(Update, figures::sample_figures)
            .add_systems(EguiPrimaryContextPass, panel::panel);
    }
}
