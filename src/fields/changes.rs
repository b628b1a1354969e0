//! Changing a field in two steps: everything that can fail (its parameters, its cells over the
//! world, the cell budget, the memory of new cells) is checked and built first, and then put in
//! place by a step that cannot fail. The panel's edits ([`Fields::replace`]) and an effect's
//! reload (`reload.rs`) both go through it.

use bevy::prelude::*;

use super::Fields;
use super::field::ScalarField;
use super::spec::{FieldSpec, MAX_TOTAL_FIELD_CELLS};
use crate::error::IpsError;

/// Refuses `cells` cells of fields in all past [`MAX_TOTAL_FIELD_CELLS`].
pub(super) fn check_total(cells: usize) -> Result<(), IpsError> {
    if cells > MAX_TOTAL_FIELD_CELLS {
        return Err(IpsError::TooLarge {
            field: "Fields (cells of every field together, MAX_TOTAL_FIELD_CELLS)",
            value: cells as f64,
            max: MAX_TOTAL_FIELD_CELLS as f64,
        });
    }
    Ok(())
}

/// A field's new parameters, checked: on the cells it has (moved by whole cells at most), or
/// on new cells, made and waiting for the old values.
pub(crate) enum Respec {
    InPlace(FieldSpec),
    Remade(ScalarField),
}

impl ScalarField {
    /// Takes the parameters of `respec` (nothing here can fail): in place, keeping values,
    /// pending deposits and memory; or onto the new cells, resampled.
    pub(crate) fn respecified(&mut self, respec: Respec) {
        match respec {
            Respec::InPlace(spec) => self.spec = spec,
            Respec::Remade(new) => self.remade_as(new),
        }
    }
}

impl Fields {
    /// Field `k` with `spec`'s parameters over `world`, checked (and made, when its cells
    /// change) against the budget that `others` cells of other fields leave.
    pub(crate) fn respec(
        &self,
        k: usize,
        spec: FieldSpec,
        (bounds, cell): (Rect, f32),
        others: usize,
    ) -> Result<Respec, IpsError> {
        spec.validate()?;
        let old = &self.fields[k];
        let g = old.cells_of(&spec, bounds, cell)?;
        check_total(others + g.cells())?;
        if old.moves_in_place(g) {
            return Ok(Respec::InPlace(spec));
        }
        Ok(Respec::Remade(ScalarField::on_cells(spec, g)?))
    }
}
