//! The panel's window and its top part: live figures, the detection method, the grid cell, the
//! seed and reset. The particle systems and the rules follow in their own sections.

use bevy::prelude::*;
use bevy_egui::{EguiContext, PrimaryEguiContext, egui};

use super::figures::{PLOT_FRAMES, PanelFigures};
use super::{particle_systems, rules, widgets};
use crate::config::{DetectionMethod, IpsConfig};
use crate::effects::{ActiveSpec, reset_active_spec};
use crate::error::IpsError;
use crate::schedule::IpsSystems;
use crate::stats::IpsStats;

/// What the panel remembers between frames besides egui's own state.
#[derive(Resource, Debug)]
pub struct PanelState {
    /// The last refused edit, shown in the panel until dismissed.
    pub refusal: Option<String>,
    /// How many particles an emitter's "burst" button queues.
    pub burst: u32,
    /// Whether [`IpsEguiPlugin`](super::IpsEguiPlugin) draws its window (true by default). A
    /// hidden panel costs nothing to draw: set it false for a player's build or a measurement
    /// of the game's own frame, and bind a key to toggle it (the examples use H).
    pub shown: bool,
}

impl Default for PanelState {
    fn default() -> Self {
        Self {
            refusal: None,
            burst: 100,
            shown: true,
        }
    }
}

impl PanelState {
    /// Keeps `result`'s error, if any, to show it (and logs it); the caller has not applied the
    /// edit, so the last good value stays.
    pub(super) fn check(&mut self, result: Result<(), IpsError>) {
        if let Err(e) = result {
            warn!("tuning panel: {e} (edit refused, last good value kept)");
            self.refusal = Some(e.to_string());
        }
    }
}

/// `EguiPrimaryContextPass`: draws the panel in its own window on the primary egui context,
/// unless [`PanelState::shown`] is false.
pub(crate) fn draw_panel(world: &mut World) {
    if world.get_resource::<PanelState>().is_some_and(|s| !s.shown) {
        return;
    }
    let mut contexts = world.query_filtered::<&mut EguiContext, With<PrimaryEguiContext>>();
    let Ok(mut context) = contexts.single_mut(world) else {
        return;
    };
    let ctx = context.get_mut().clone();
    // The window fits its content (it grows as sections open) up to the screen's height, past
    // which the content scrolls.
    let max_height = (ctx.content_rect().height() - 60.0).max(200.0);
    egui::Window::new("bevy_ips")
        .default_pos((10.0, 10.0))
        .default_width(320.0)
        .resizable(false)
        .show(&ctx, |ui| {
            egui::ScrollArea::vertical()
                .max_height(max_height)
                .min_scrolled_height(max_height)
                .show(ui, |ui| tuning_ui(ui, world));
        });
}

/// Draws the whole tuning panel into `ui` and applies its edits to `world`: use it to put the
/// panel inside a window or side panel of your own instead of [`IpsEguiPlugin`](super::IpsEguiPlugin)'s.
///
/// Every edit is checked before it is written; a refused one is shown in the panel with the
/// validation message and the last good value stays.
pub fn tuning_ui(ui: &mut egui::Ui, world: &mut World) {
    world.init_resource::<PanelState>();
    world.init_resource::<PanelFigures>();
    figures(ui, world);
    ui.separator();
    // The pass's edits get a change tick of their own, so that they are told from the game's.
    #[cfg(feature = "effects")]
    let start = world.increment_change_tick();
    world.resource_scope(|world, mut state: Mut<PanelState>| {
        refusal(ui, &mut state);
        #[cfg(feature = "effects")]
        super::effects::effect_sections(ui, world, &mut state);
        world_controls(ui, world, &mut state);
        ui.separator();
        particle_systems::system_sections(ui, world, &mut state);
        ui.separator();
        rules::rule_sections(ui, world, &mut state);
        super::colliders::collider_sections(ui, world, &mut state);
        super::forces::force_sections(ui, world, &mut state);
        super::spawns::spawn_sections(ui, world, &mut state);
        super::fields::field_sections(ui, world, &mut state);
    });
    #[cfg(feature = "effects")]
    super::effects::note_edits(world, start);
}

/// The live figures, two to a row so that no line wraps at the panel's width.
fn figures(ui: &mut egui::Ui, world: &World) {
    let f = world.resource::<PanelFigures>();
    let stats = world.get_resource::<IpsStats>();
    let alive = stats.map_or(0, IpsStats::alive);
    egui::Grid::new("ips-figures")
        .num_columns(2)
        .spacing([16.0, 2.0])
        .show(ui, |ui| {
            ui.label(format!("{:.0} fps", f.fps));
            ui.label(format!("{alive} particles"));
            ui.end_row();
            ui.label(format!("{:.0} contacts/s", f.contacts_per_s));
            ui.label(format!("{:.0} reactions/s", f.reactions_per_s));
            ui.end_row();
        });
    frame_plot(ui, f);
    if let Some(stats) = stats {
        egui::CollapsingHeader::new("Milliseconds per set")
            .id_salt("ips-set-ms")
            .show(ui, |ui| {
                for set in IpsSystems::ALL {
                    ui.monospace(format!("{:<11} {:.3}", set.name(), stats.set_ms(set)));
                }
            });
    }
}

/// The last refused edit, in red, with a button to dismiss it.
fn refusal(ui: &mut egui::Ui, state: &mut PanelState) {
    let Some(message) = state.refusal.clone() else {
        return;
    };
    ui.horizontal_wrapped(|ui| {
        ui.colored_label(egui::Color32::LIGHT_RED, format!("refused: {message}"));
        if ui.small_button("dismiss").clicked() {
            state.refusal = None;
        }
    });
}

/// The detection method, the grid cell, the seed and reset.
fn world_controls(ui: &mut egui::Ui, world: &mut World, state: &mut PanelState) {
    if let Some(mut method) = world.get_resource_mut::<DetectionMethod>() {
        let mut m = *method;
        if widgets::choice(
            ui,
            "ips-method",
            "detection",
            &mut m,
            &DetectionMethod::ALL,
            |m| m.name().to_string(),
        ) {
            *method = m;
        }
    }
    let Some(config) = world.get_resource::<IpsConfig>() else {
        return;
    };
    let mut edited = config.clone();
    let extent = config.bounds.size().max_element();
    let cell = ui.add(
        egui::Slider::new(&mut edited.cell_size, extent / 2000.0..=extent / 8.0)
            .text("grid cell")
            .logarithmic(true),
    );
    let seed = ui
        .horizontal(|ui| {
            let label = ui.label("seed");
            let r = ui
                .add(egui::DragValue::new(&mut edited.seed))
                .labelled_by(label.id);
            if ui.button("reset").clicked() {
                restart(world);
            }
            r.changed()
        })
        .inner;
    if cell.changed() || seed {
        match edited.validate() {
            Ok(()) => *world.resource_mut::<IpsConfig>() = edited,
            Err(e) => state.check(Err(e)),
        }
    }
}

/// Starts the run again: the active scene, and every effect.
fn restart(world: &mut World) {
    if world.contains_resource::<ActiveSpec>() {
        reset_active_spec(world);
    }
    #[cfg(feature = "effects")]
    crate::effects::restart_effects(world);
}

/// The last frame times as a small line plot (0 to 1.2× the worst frame, at least 16.7 ms).
fn frame_plot(ui: &mut egui::Ui, f: &PanelFigures) {
    let (rect, _) =
        ui.allocate_exact_size(egui::vec2(ui.available_width(), 50.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, egui::Color32::from_gray(30));
    let top = f.frame_ms.iter().copied().fold(16.7f32, f32::max) * 1.2;
    let n = PLOT_FRAMES as f32;
    let points: Vec<egui::Pos2> = f
        .frame_ms
        .iter()
        .enumerate()
        .map(|(i, ms)| {
            egui::pos2(
                rect.left() + rect.width() * i as f32 / n,
                rect.bottom() - rect.height() * (ms / top).min(1.0),
            )
        })
        .collect();
    painter.add(egui::Shape::line(
        points,
        egui::Stroke::new(1.5, egui::Color32::LIGHT_GREEN),
    ));
    painter.text(
        rect.left_top() + egui::vec2(4.0, 2.0),
        egui::Align2::LEFT_TOP,
        format!("frame ms (max {top:.0})"),
        egui::FontId::monospace(10.0),
        egui::Color32::GRAY,
    );
}

#[cfg(test)]
mod tests {
    use core::time::Duration;

    use super::*;

    /// The shapes one egui pass of the panel's window paints over `world`.
    fn painted(world: &mut World) -> usize {
        let mut contexts = world.query_filtered::<&mut EguiContext, With<PrimaryEguiContext>>();
        let ctx = contexts.single_mut(world).unwrap().get_mut().clone();
        ctx.begin_pass(egui::RawInput::default());
        draw_panel(world);
        let mut output = ctx.end_pass();
        // The font atlas's upload, which a renderer would take.
        output.textures_delta.clear();
        output.shapes.len()
    }

    #[test]
    fn a_hidden_panel_paints_nothing() {
        let step = Duration::from_secs_f64(crate::config::DEFAULT_TIMESTEP);
        let mut app = crate::plugin::headless::headless_app(IpsConfig::thesis(), step);
        let world = app.world_mut();
        world.spawn(PrimaryEguiContext);
        world.init_resource::<PanelState>();
        assert!(painted(world) > 0, "the panel shown paints its window");
        world.resource_mut::<PanelState>().shown = false;
        assert_eq!(painted(world), 0, "the panel hidden painted");
        world.resource_mut::<PanelState>().shown = true;
        assert!(painted(world) > 0, "shown again");
    }
}
