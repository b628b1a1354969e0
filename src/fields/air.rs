//! The air: a wind over the whole world, and the updraft that a hot field lifts it by
//! (buoyancy). The fields the air carries drift with both; so do the particle systems it carries
//! ([`CarriedByWind`](crate::sim::CarriedByWind)).
//!
//! The model is a game's, not a fluid solver's: the air's velocity is the wind plus a vertical
//! updraft per cell that the lifting field's excess over its ambient accelerates and that relaxes
//! back to the wind (no pressure, so the updraft does not pull air in from the sides). Smoke
//! above a fire rises with the heat and bends with the wind; it is stable at any timestep.

use bevy::prelude::*;

use super::field::ScalarField;
use super::spec::{FieldEdges, FieldSpec, MAX_FIELD_RATE};
use crate::error::{IpsError, at_most, finite, non_negative};

/// What the air does: its wind, and which field lifts it and how strongly.
#[derive(Debug, Clone, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields, default))]
pub struct AirSpec {
    /// The air's velocity everywhere before heat lifts it, world units a second.
    pub wind: Vec2,
    /// The field whose excess over its ambient lifts the air (heat); `None`: no buoyancy.
    pub lift_field: Option<String>,
    /// The updraft's acceleration per unit of `lift_field` above its ambient, world units a
    /// second² (a cell 10° above ambient with a lift of 2 accelerates its air upward at 20).
    pub lift: f32,
    /// How fast an updraft falls back to the wind, per second: a steady updraft is
    /// `lift · excess / drag`.
    pub drag: f32,
}

impl Default for AirSpec {
    fn default() -> Self {
        Self {
            wind: Vec2::ZERO,
            lift_field: None,
            lift: 0.0,
            drag: 1.0,
        }
    }
}

impl AirSpec {
    /// Still air: no wind, no buoyancy.
    pub fn still() -> Self {
        Self::default()
    }

    /// With a wind of `wind` world units a second.
    pub fn with_wind(mut self, wind: Vec2) -> Self {
        self.wind = wind;
        self
    }

    /// Lifted by field `field`: `lift` world units a second² per unit above its ambient, the
    /// updraft falling back to the wind at `drag` per second.
    pub fn lifted_by(mut self, field: impl Into<String>, lift: f32, drag: f32) -> Self {
        self.lift_field = Some(field.into());
        self.lift = lift;
        self.drag = drag;
        self
    }

    /// Checks every parameter; the error names it and its value.
    pub fn validate(&self) -> Result<(), IpsError> {
        for (field, v) in [
            ("AirSpec::wind.x", self.wind.x),
            ("AirSpec::wind.y", self.wind.y),
        ] {
            finite(field, v as f64)?;
            at_most(field, v.abs() as f64, MAX_FIELD_RATE as f64)?;
        }
        for (field, v) in [("AirSpec::lift", self.lift), ("AirSpec::drag", self.drag)] {
            non_negative(field, v)?;
            at_most(field, v as f64, MAX_FIELD_RATE as f64)?;
        }
        if self.lift_field.as_deref() == Some("") {
            return Err(IpsError::Unsupported {
                field: "AirSpec::lift_field",
                reason: "is empty (name the field that lifts the air, or leave it out)",
            });
        }
        Ok(())
    }
}

/// The updraft: a vertical velocity per cell of the lifting field (the same cells), beyond the
/// wind.
#[derive(Debug, Clone)]
pub(crate) struct Updraft(pub ScalarField);

impl Updraft {
    /// A still updraft on `over`'s cells.
    fn on(over: &ScalarField) -> Self {
        let mut field = over.clone();
        field.spec = FieldSpec {
            name: "updraft".into(),
            cell_size: Some(over.geometry().cell_size),
            conductivity: 0.0,
            relaxation: 0.0,
            ambient: 0.0,
            edges: FieldEdges::Ambient,
            carried_by_air: false,
            blocked_by: Vec::new(),
        };
        field.values.fill(0.0);
        field.pending.fill(0);
        field.limited_steps = 0;
        Self(field)
    }

    /// The updraft at `p`, world units a second upward.
    pub fn at(&self, p: Vec2) -> f32 {
        self.0.sample(p)
    }

    /// One tick: each cell's air accelerates by `lift · (value − ambient)` of `by`'s cell and
    /// relaxes back at `drag` (exactly, so any timestep is stable); clamped to
    /// [`MAX_FIELD_RATE`].
    fn step(&mut self, by: &ScalarField, spec: &AirSpec, dt: f32) {
        let (lift, ambient) = (spec.lift * dt, by.spec().ambient);
        let keep = (-(spec.drag as f64) * dt as f64).exp() as f32;
        for (u, &t) in self.0.values.iter_mut().zip(by.values()) {
            let next = (*u + lift * (t - ambient)) * keep;
            *u = next.clamp(-MAX_FIELD_RATE, MAX_FIELD_RATE);
        }
        // A wall's air stays still.
        for (u, _) in self.0.values.iter_mut().zip(&by.walls).filter(|(_, w)| **w) {
            *u = 0.0;
        }
    }
}

/// The air of [`Fields`](super::Fields): its spec and, when a field lifts it, the updraft.
#[derive(Debug, Clone, Default)]
pub(crate) struct Air {
    pub spec: AirSpec,
    pub updraft: Option<Updraft>,
}

impl Air {
    /// The air's velocity at `p`.
    pub fn velocity_at(&self, p: Vec2) -> Vec2 {
        let up = self.updraft.as_ref().map_or(0.0, |u| u.at(p));
        self.spec.wind + Vec2::new(0.0, up)
    }

    /// Lifts the air by its field (after the tick's deposits, before the fields are carried):
    /// the updraft is made on the lifting field's cells (and moves with them), and dropped when
    /// there is no such field or no lift.
    pub fn step(&mut self, fields: &[ScalarField], dt: f32) {
        let by = self
            .spec
            .lift_field
            .as_deref()
            .filter(|_| self.spec.lift > 0.0)
            .and_then(|name| fields.iter().find(|f| f.name() == name));
        let Some(by) = by else {
            self.updraft = None;
            return;
        };
        match &mut self.updraft {
            Some(u) => {
                if let Err(e) = u.0.move_onto(by.geometry) {
                    warn_once!("{e} (the air's updraft is dropped this tick)");
                    self.updraft = None;
                    return;
                }
            }
            slot => *slot = Some(Updraft::on(by)),
        }
        if let Some(u) = &mut self.updraft
            && dt > 0.0
            && dt.is_finite()
        {
            u.step(by, &self.spec, dt);
        }
    }

    /// Hashes the wind and, when the air is lifted, the updraft.
    pub fn hash_into(&self, hasher: &mut impl core::hash::Hasher) {
        hasher.write_u32(self.spec.wind.x.to_bits());
        hasher.write_u32(self.spec.wind.y.to_bits());
        if let Some(u) = &self.updraft {
            u.0.hash_into(hasher);
        }
    }
}
