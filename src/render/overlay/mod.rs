//! The field overlay: one field drawn as a colour map over (or under) the particles, so a
//! designer sees the heat. One extra draw when on, nothing at all when off.
//!
//! The CPU's share is a copy: the field's cells go up as one half-float texture (2 bytes a
//! cell), and the shader maps each value to a colour (transparent at the bottom of the range,
//! through red and orange to a pale yellow at the top).

mod gpu;

use bevy::prelude::*;
use bevy::render::{Extract, ExtractSchedule, Render, RenderApp, RenderSystems};

use crate::error::{IpsError, finite};
use crate::fields::Fields;

/// Which field the renderer draws as a colour map, and how. Off (`field: None`) by default.
#[derive(Resource, Clone, Debug, PartialEq, Reflect)]
#[reflect(Resource)]
pub struct FieldOverlay {
    /// The field drawn; `None`: no overlay.
    pub field: Option<String>,
    /// Drawn over the particles (else under them, over whatever the game draws below).
    pub over_particles: bool,
    /// The values drawn fully transparent and at full colour; `None`: from the field's ambient
    /// to its largest value this frame.
    pub range: Option<(f32, f32)>,
    /// The opacity at the top of the range (`0..=1`).
    pub opacity: f32,
}

impl Default for FieldOverlay {
    fn default() -> Self {
        Self {
            field: None,
            over_particles: false,
            range: None,
            opacity: 0.6,
        }
    }
}

impl FieldOverlay {
    /// Draws field `name` under the particles.
    pub fn of(name: impl Into<String>) -> Self {
        Self {
            field: Some(name.into()),
            ..default()
        }
    }

    /// Checks the range and opacity; the error names the parameter.
    pub fn validate(&self) -> Result<(), IpsError> {
        crate::error::at_most("FieldOverlay::opacity", self.opacity as f64, 1.0)?;
        crate::error::non_negative("FieldOverlay::opacity", self.opacity)?;
        if let Some((lo, hi)) = self.range {
            finite("FieldOverlay::range.0", lo as f64)?;
            finite("FieldOverlay::range.1", hi as f64)?;
            if lo >= hi {
                return Err(IpsError::Unsupported {
                    field: "FieldOverlay::range",
                    reason: "must rise (its first value below its second)",
                });
            }
        }
        Ok(())
    }
}

/// This frame's overlay, as extracted: the field's cells and where they lie.
#[derive(Resource, Default)]
pub(crate) struct ExtractedOverlay {
    /// The cells as half floats, row-major from the lower-left; empty: no overlay this frame.
    pub cells: Vec<u16>,
    pub cols: u32,
    pub rows: u32,
    /// The world rectangle the cells cover.
    pub rect: Rect,
    /// The values drawn transparent and at full colour.
    pub range: (f32, f32),
    pub opacity: f32,
    pub over_particles: bool,
}

/// `ExtractSchedule`: copies the overlay's field, if it is on and valid, as half floats.
fn extract_overlay(
    overlay: Extract<Option<Res<FieldOverlay>>>,
    fields: Extract<Option<Res<Fields>>>,
    mut out: ResMut<ExtractedOverlay>,
) {
    out.cells.clear();
    let (Some(overlay), Some(fields)) = (overlay.as_deref(), fields.as_deref()) else {
        return;
    };
    let Some(name) = overlay.field.as_deref() else {
        return;
    };
    let Some(field) = fields.get(name) else {
        warn_once!(
            "bevy_ips: FieldOverlay::field names '{name}', which is no field (nothing drawn)"
        );
        return;
    };
    if let Err(e) = overlay.validate() {
        warn_once!("{e} (the field overlay is not drawn)");
        return;
    }
    let g = field.geometry();
    let ambient = field.spec().ambient;
    let range = overlay.range.unwrap_or_else(|| {
        let top = field.max();
        (ambient, if top > ambient { top } else { ambient + 1.0 })
    });
    out.cells.extend(
        field
            .values()
            .iter()
            .map(|&v| half::f16::from_f32(v).to_bits()),
    );
    out.cols = g.cols;
    out.rows = g.rows;
    out.rect = Rect::from_corners(
        g.origin,
        g.origin + Vec2::new(g.cols as f32 * g.cell_size, g.rows as f32 * g.cell_height),
    );
    out.range = range;
    out.opacity = overlay.opacity;
    out.over_particles = overlay.over_particles;
}

/// Sets up the overlay in the render app (from [`IpsRenderPlugin`](super::IpsRenderPlugin)'s
/// `finish`).
pub(super) fn setup(app: &mut App, shader: Handle<Shader>) {
    let render_app = app.sub_app_mut(RenderApp);
    render_app
        .insert_resource(gpu::OverlayShader(shader))
        .init_resource::<ExtractedOverlay>()
        .init_resource::<gpu::OverlayGpu>()
        .init_resource::<bevy::render::render_resource::SpecializedRenderPipelines<gpu::OverlayPipeline>>()
        .add_render_command::<bevy::core_pipeline::core_2d::Transparent2d, gpu::DrawOverlay>()
        .add_systems(
            bevy::render::RenderStartup,
            (gpu::init_overlay_pipeline, gpu::spawn_overlay_entity),
        )
        .add_systems(ExtractSchedule, extract_overlay)
        .add_systems(
            Render,
            (
                gpu::prepare_overlay.in_set(RenderSystems::PrepareBindGroups),
                gpu::queue_overlay.in_set(RenderSystems::Queue),
            ),
        );
}

use bevy::render::render_phase::AddRenderCommand;
