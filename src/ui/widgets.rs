//! The panel's small editors. Each edits a copy and returns whether the user changed it, so the
//! caller validates the whole value before writing it back (a refused edit never reaches the
//! simulation). Every editable number has an accessible label, which is how the UI tests find it.

use core::ops::RangeInclusive;

use bevy::prelude::*;
use bevy_egui::egui;

use crate::sim::{UniformF32, from_rgba8, to_rgba8};

/// Gives the widget behind `response` the accessible label `label` (egui leaves drag values
/// unlabelled), so screen readers and the UI tests can find it. For a widget beside a visible
/// label, `labelled_by` that label instead.
pub(super) fn label_widget(ui: &egui::Ui, response: &egui::Response, label: &str) {
    ui.ctx()
        .accesskit_node_builder(response.id, |node| node.set_label(label));
}

/// `name [value]`: one number in `range`, dragged at `speed` per point or typed.
pub(super) fn number(
    ui: &mut egui::Ui,
    name: &str,
    value: &mut f32,
    range: RangeInclusive<f32>,
    speed: f32,
) -> bool {
    ui.horizontal(|ui| {
        let label = ui.label(name);
        let r = ui.add(egui::DragValue::new(value).range(range).speed(speed));
        r.labelled_by(label.id).changed()
    })
    .inner
}

/// `name [min] [max]`: a uniform range inside `bounds`; the minimum cannot pass the maximum.
pub(super) fn range(
    ui: &mut egui::Ui,
    name: &str,
    value: &mut UniformF32,
    bounds: RangeInclusive<f32>,
    speed: f32,
) -> bool {
    ui.horizontal(|ui| {
        ui.label(name);
        let (lo, hi) = (*bounds.start(), *bounds.end());
        let max = value.max;
        let a = ui.add(
            egui::DragValue::new(&mut value.min)
                .range(lo..=max.clamp(lo, hi))
                .speed(speed),
        );
        label_widget(ui, &a, &format!("{name} min"));
        let min = value.min;
        let b = ui.add(
            egui::DragValue::new(&mut value.max)
                .range(min.clamp(lo, hi)..=hi)
                .speed(speed),
        );
        label_widget(ui, &b, &format!("{name} max"));
        a.changed() || b.changed()
    })
    .inner
}

/// `name [x] [y]`: a vector with both components in `range`.
pub(super) fn vec2(
    ui: &mut egui::Ui,
    name: &str,
    value: &mut Vec2,
    range: RangeInclusive<f32>,
    speed: f32,
) -> bool {
    ui.horizontal(|ui| {
        ui.label(name);
        let mut changed = false;
        for (axis, v) in [("x", &mut value.x), ("y", &mut value.y)] {
            let r = ui.add(
                egui::DragValue::new(v)
                    .range(range.clone())
                    .speed(speed)
                    .prefix(format!("{axis} ")),
            );
            label_widget(ui, &r, &format!("{name} {axis}"));
            changed |= r.changed();
        }
        changed
    })
    .inner
}

/// A colour button (sRGB) that opens egui's colour picker; the alpha is kept.
pub(super) fn color(ui: &mut egui::Ui, name: &str, value: &mut Color) -> bool {
    ui.horizontal(|ui| {
        let label = ui.label(name);
        color_button(ui, value, label.id)
    })
    .inner
}

/// A bare colour button labelled by the widget `label`.
pub(super) fn color_button(ui: &mut egui::Ui, value: &mut Color, label: egui::Id) -> bool {
    let [r, g, b, a] = to_rgba8(value.to_srgba());
    let mut rgb = [r, g, b];
    let response = egui::color_picker::color_edit_button_srgb(ui, &mut rgb).labelled_by(label);
    if response.changed() {
        *value = from_rgba8([rgb[0], rgb[1], rgb[2], a]).into();
    }
    response.changed()
}

/// A drop-down choosing one of `options` by name; `id` keeps it apart from its namesakes in other
/// sections.
pub(super) fn choice<T: Copy + PartialEq>(
    ui: &mut egui::Ui,
    id: impl core::hash::Hash + core::fmt::Debug,
    name: &str,
    value: &mut T,
    options: &[T],
    label: impl Fn(T) -> String,
) -> bool {
    ui.horizontal(|ui| {
        let mut changed = false;
        let name = ui.label(name);
        let combo = egui::ComboBox::from_id_salt(id)
            .selected_text(label(*value))
            .show_ui(ui, |ui| {
                for &option in options {
                    let picked = ui.selectable_label(*value == option, label(option));
                    if picked.clicked() && *value != option {
                        *value = option;
                        changed = true;
                    }
                }
            });
        combo.response.labelled_by(name.id);
        changed
    })
    .inner
}
