//! The egui tuning panel (feature `egui`): [`IpsEguiPlugin`], added next to
//! [`IpsPlugin`](crate::IpsPlugin) and bevy_egui's `EguiPlugin`.
//!
//! - **Effect files** (feature `effects`): per running [`IpsEffect`](crate::effects::IpsEffect)
//!   its file, "edited" when what runs differs from it, **Save** (writes the running effect back
//!   to its file, formatted; the file's comments are not kept) and **Revert** (every setting back
//!   to the file's), the reload count and the last refused file.
//! - **World:** live figures (FPS, particles, contacts and reactions per second, a frame-time
//!   plot, milliseconds per [`IpsSystems`](crate::IpsSystems) set), the detection method, the
//!   grid cell, the seed and a reset of the active scene.
//! - **Per particle system**, in (draw order, name) order, one section each: every emitter's
//!   on/off, rate, burst, shape and extents, and position; the pool's capacity (resized live
//!   without losing particles) and overflow policy; the spawn distributions (velocity per axis,
//!   size, lifetime, colour); acceleration (gravity is its `y`), drag, edge behaviour; the colour
//!   stops over life, opacity and size over life, the texture, blend, draw order, layer z and
//!   rotation.
//! - **Colliders**: each collider rule's on/off, notify and amount (restitution, seconds of
//!   life), each collider's radius or half size.
//! - **Per rule**, in rank order: on/off, partner weights, `within`, the outcome's amount and
//!   target system, and its reactions (last tick and since start).
//! - **Forces**: the solver's iterations, substeps and neighbour cap, what the pass did
//!   (particles, the neighbours each, the fastest, the capped), and per force rule its on/off,
//!   radius, separation, cohesion, friction, pressure and viscosity.
//!
//! Sections are keyed by the system's or rule's name, so they stay open while the counts in
//! their headings change, across method switches and resets. Every value is edited on a copy and
//! validated before it is written: invalid values are clamped by the widgets or refused with the
//! validation message shown at the top of the panel, and the last good value stays.
//!
//! **Input.** While the pointer is over the panel or a field has keyboard focus, bevy_egui's
//! [`EguiWantsInput`](bevy_egui::input::EguiWantsInput) says so; gate the game's own input on it,
//! e.g. `.run_if(not(bevy_egui::input::egui_wants_any_keyboard_input))` for keys and
//! `egui_wants_any_pointer_input` for the mouse. The examples do both: their keys are ignored
//! while a field has focus, and the demo's torch does not follow a pointer that is over the panel.
//!
//! [`tuning_ui`] draws the same panel into a `Ui` of your own (a side panel, a tab).

mod colliders;
mod curves;
#[cfg(feature = "effects")]
mod effects;
mod emitters;
mod fields;
mod figures;
mod forces;
mod panel;
mod particle_systems;
mod rules;
mod spawns;
mod widgets;

pub use figures::PanelFigures;
pub use panel::{PanelState, tuning_ui};

use bevy::prelude::*;
use bevy_egui::EguiPrimaryContextPass;

/// The tuning panel, in a window of its own on the primary egui context.
#[derive(Default)]
pub struct IpsEguiPlugin;

impl Plugin for IpsEguiPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<PanelFigures>()
            .init_resource::<PanelState>()
            .add_systems(Update, figures::sample_figures)
            .add_systems(EguiPrimaryContextPass, panel::draw_panel);
    }
}
