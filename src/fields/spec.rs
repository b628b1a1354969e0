//! [`FieldSpec`]: what a scalar field is called and how it behaves, checked before it runs.

use bevy::prelude::*;

use crate::error::{IpsError, at_most, finite, non_negative};

/// The most cells a field may have (a 2048 × 2048 grid).
pub const MAX_FIELD_CELLS: usize = 1 << 22;

/// The most cells every field of an app may have together (16 bytes a cell: 256 MiB). A field
/// that would pass it is refused, naming this budget, before anything is allocated.
pub const MAX_TOTAL_FIELD_CELLS: usize = 1 << 24;

/// The highest conductivity, relaxation rate or deposit a field accepts: beyond it nothing a
/// game shows changes, and the fixed-point deposits would overflow.
pub const MAX_FIELD_RATE: f32 = 1.0e6;

/// The most collider groups that may block one field.
pub const MAX_BLOCKING_GROUPS: usize = 16;

/// What a field's edges do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
pub enum FieldEdges {
    /// The cells beyond the edges hold the ambient value, as open air does: diffusion leaks the
    /// field out (or in) there, what the wind carries past an edge is gone, and the air the
    /// wind brings in at the upwind edge holds the ambient value.
    #[default]
    Ambient,
    /// Nothing crosses the edges: with no relaxation, diffusion and the air (wind, updraft,
    /// walls or none) keep the field's total, and what the wind pushes against an edge piles up
    /// in the cells along it.
    Closed,
}

/// A scalar field on a uniform grid over the world (heat, smoke density, anything a game names).
///
/// Each tick it spreads (`conductivity`, a diffusivity in world units² per second) and relaxes
/// toward `ambient` (`relaxation`, per second); particle systems and the game deposit into it.
#[derive(Debug, Clone, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields, default))]
pub struct FieldSpec {
    /// The name rules, deposits and the game use.
    pub name: String,
    /// The side of a field cell in world units; `None`: the interaction cell
    /// ([`IpsConfig::cell_size`](crate::config::IpsConfig::cell_size)).
    pub cell_size: Option<f32>,
    /// How fast the field spreads: the diffusivity `D` in world units² per second (a point
    /// deposit spreads with a variance of `2·D·t` on each axis).
    pub conductivity: f32,
    /// How fast the field returns to `ambient`, per second (the difference falls by `e` in
    /// `1 / relaxation` seconds).
    pub relaxation: f32,
    /// The value the field starts at, relaxes to, and holds beyond [`FieldEdges::Ambient`] edges.
    pub ambient: f32,
    /// What the edges do.
    pub edges: FieldEdges,
    /// Whether the air carries the field ([`Fields::wind`](super::Fields::wind)): heat and
    /// smoke drift with the wind, a field of the ground's wetness would not.
    pub carried_by_air: bool,
    /// The [collider](crate::rules::colliders::IpsCollider) groups whose shapes block the field: nothing
    /// spreads or is carried into or out of the cells their shapes cover (a roof keeps the
    /// heat under it). Empty: nothing blocks it.
    pub blocked_by: Vec<String>,
}

impl Default for FieldSpec {
    fn default() -> Self {
        Self::new("field")
    }
}

impl FieldSpec {
    /// A field called `name` at ambient 0 that neither spreads nor relaxes.
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            cell_size: None,
            conductivity: 0.0,
            relaxation: 0.0,
            ambient: 0.0,
            edges: FieldEdges::Ambient,
            carried_by_air: true,
            blocked_by: Vec::new(),
        }
    }

    /// With cells of `size` world units.
    pub fn with_cell_size(mut self, size: f32) -> Self {
        self.cell_size = Some(size);
        self
    }

    /// With a diffusivity of `d` world units² per second.
    pub fn with_conductivity(mut self, d: f32) -> Self {
        self.conductivity = d;
        self
    }

    /// Relaxing toward the ambient value at `rate` per second.
    pub fn with_relaxation(mut self, rate: f32) -> Self {
        self.relaxation = rate;
        self
    }

    /// At ambient value `value`.
    pub fn with_ambient(mut self, value: f32) -> Self {
        self.ambient = value;
        self
    }

    /// With edges that do `edges`.
    pub fn with_edges(mut self, edges: FieldEdges) -> Self {
        self.edges = edges;
        self
    }

    /// Blocked by the colliders of `group` (as well as any it was blocked by already).
    pub fn blocked_by(mut self, group: impl Into<String>) -> Self {
        self.blocked_by.push(group.into());
        self
    }

    /// Checks every parameter; the error names the field and the parameter.
    pub fn validate(&self) -> Result<(), IpsError> {
        self.check().map_err(|e| IpsError::InField {
            name: self.name.clone(),
            error: Box::new(e),
        })
    }

    fn check(&self) -> Result<(), IpsError> {
        if self.name.is_empty() {
            return Err(IpsError::Unsupported {
                field: "FieldSpec::name",
                reason: "is empty (rules and deposits name a field)",
            });
        }
        if let Some(size) = self.cell_size {
            crate::error::positive("FieldSpec::cell_size", size as f64)?;
        }
        for (name, v) in [
            ("FieldSpec::conductivity", self.conductivity),
            ("FieldSpec::relaxation", self.relaxation),
        ] {
            non_negative(name, v)?;
            at_most(name, v as f64, MAX_FIELD_RATE as f64)?;
        }
        if self.blocked_by.iter().any(String::is_empty) {
            return Err(IpsError::Unsupported {
                field: "FieldSpec::blocked_by",
                reason: "names an empty collider group",
            });
        }
        if self.blocked_by.len() > MAX_BLOCKING_GROUPS {
            return Err(IpsError::TooLarge {
                field: "FieldSpec::blocked_by (collider groups)",
                value: self.blocked_by.len() as f64,
                max: MAX_BLOCKING_GROUPS as f64,
            });
        }
        finite("FieldSpec::ambient", self.ambient as f64)?;
        at_most("FieldSpec::ambient", self.ambient.abs() as f64, 1.0e9)
    }
}
