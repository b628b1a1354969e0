//! The panel itself.

use bevy::prelude::*;
use bevy_egui::{EguiContexts, egui};

use super::figures::PanelFigures;
use crate::detect::DetectionMethod;
use crate::plugin::{IpsConfig, IpsSystems};
use crate::scenes::{ActiveScene, reset_active_scene};
use crate::sim::{
    Acceleration, Emitter, Emitters, ParticlePool, ParticleSystem, ParticleTemplate, UniformF32,
};
use crate::stats::IpsStats;

type SystemRow<'a> = (
    Entity,
    &'a ParticleSystem,
    &'a mut ParticlePool,
    &'a mut ParticleTemplate,
    Option<&'a mut Acceleration>,
    Option<&'a Emitters>,
);

/// `EguiPrimaryContextPass`: draws the panel and applies its edits.
#[allow(clippy::too_many_arguments)]
pub(crate) fn panel(
    mut contexts: EguiContexts,
    mut commands: Commands,
    figures: Res<PanelFigures>,
    stats: Res<IpsStats>,
    mut config: ResMut<IpsConfig>,
    mut method: ResMut<DetectionMethod>,
    mut systems: Query<SystemRow>,
    mut emitters: Query<&mut Emitter>,
    scene: Option<Res<ActiveScene>>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    egui::Window::new("bevy_ips")
        .default_pos((10.0, 10.0))
        .default_width(300.0)
        .show(ctx, |ui| {
            ui.label(format!(
                "{:.0} fps · {} particles · {:.0} contacts/s · {:.0} reactions/s",
                figures.fps,
                stats.alive(),
                figures.contacts_per_s,
                figures.reactions_per_s
            ));
            frame_plot(ui, &figures);
            ui.collapsing("Milliseconds per set", |ui| {
                for set in IpsSystems::ALL {
                    ui.label(format!("{:<11} {:.3}", set.name(), stats.set_ms(set)));
                }
            });
            ui.separator();
            egui::ComboBox::from_label("detection")
                .selected_text(method.name())
                .show_ui(ui, |ui| {
                    for m in DetectionMethod::ALL {
                        if ui.selectable_label(*method == m, m.name()).clicked() {
                            *method = m;
                        }
                    }
                });
            let mut cell = config.cell_size;
            if ui
                .add(
                    egui::Slider::new(&mut cell, 0.01..=0.2)
                        .text("grid cell")
                        .logarithmic(true),
                )
                .changed()
                && cell > 0.0
            {
                config.cell_size = cell;
            }
            ui.horizontal(|ui| {
                let mut seed = config.seed;
                if ui
                    .add(egui::DragValue::new(&mut seed).prefix("seed "))
                    .changed()
                {
                    config.seed = seed;
                }
                if scene.is_some() && ui.button("reset").clicked() {
                    commands.queue(|world: &mut World| reset_active_scene(world));
                }
            });
            ui.separator();
            for (_, system, mut pool, mut template, accel, feeders) in &mut systems {
                let alive = pool.len();
                ui.collapsing(
                    format!("{} — {alive} / {}", system.name, pool.capacity()),
                    |ui| {
                        system_controls(
                            ui,
                            &mut pool,
                            &mut template,
                            accel,
                            feeders,
                            &mut emitters,
                        );
                    },
                );
            }
        });
    Ok(())
}

fn system_controls(
    ui: &mut egui::Ui,
    pool: &mut ParticlePool,
    template: &mut ParticleTemplate,
    accel: Option<Mut<Acceleration>>,
    feeders: Option<&Emitters>,
    emitters: &mut Query<&mut Emitter>,
) {
    if let Some(feeders) = feeders {
        for &e in feeders.entities() {
            if let Ok(mut emitter) = emitters.get_mut(e) {
                let mut rate = emitter.rate;
                if ui
                    .add(
                        egui::Slider::new(&mut rate, 0.0..=20_000.0)
                            .text("rate /s")
                            .logarithmic(true),
                    )
                    .changed()
                {
                    // The slider only gives valid rates; set_rate checks anyway.
                    let _ = emitter.set_rate(rate);
                }
            }
        }
    }
    let mut capacity = pool.capacity();
    if ui
        .add(
            egui::Slider::new(&mut capacity, 1..=1_000_000)
                .text("capacity")
                .logarithmic(true),
        )
        .changed()
    {
        let _ = pool.set_capacity(capacity.max(1));
    }
    let UniformF32 { mut min, mut max } = template.lifetime;
    let a = ui.add(
        egui::Slider::new(&mut min, 0.05..=60.0)
            .text("life min s")
            .logarithmic(true),
    );
    let b = ui.add(
        egui::Slider::new(&mut max, 0.05..=60.0)
            .text("life max s")
            .logarithmic(true),
    );
    if a.changed() || b.changed() {
        template.lifetime = UniformF32::new(min.min(max), max.max(min));
    }
    if let Some(mut accel) = accel {
        let mut g = accel.0.y;
        if ui
            .add(egui::Slider::new(&mut g, -3.0..=3.0).text("gravity y"))
            .changed()
        {
            accel.0.y = g;
        }
    }
}

/// The last frame times as a small line plot (0 to 2× the worst frame, or 50 ms).
fn frame_plot(ui: &mut egui::Ui, f: &PanelFigures) {
    let (rect, _) =
        ui.allocate_exact_size(egui::vec2(ui.available_width(), 50.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, egui::Color32::from_gray(30));
    let top = f.frame_ms.iter().copied().fold(16.7f32, f32::max) * 1.2;
    let n = super::figures::PLOT_FRAMES as f32;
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
