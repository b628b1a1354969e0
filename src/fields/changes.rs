//! Changing the fields in two steps: everything that can fail (each parameter, each field's
//! cells over the world, the cell budget, the memory of the fields that get new cells) is
//! checked and built first, and then put in place by steps that cannot fail. The panel's
//! edits ([`Fields::replace`]) and an effect's reload (`FieldChanges`) both go through it.

use bevy::prelude::*;

use super::air::AirSpec;
use super::field::ScalarField;
use super::spec::{FieldSpec, MAX_TOTAL_FIELD_CELLS};
use super::{Fields, MAX_FIELDS};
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

impl Respec {
    fn cells(&self, old: &ScalarField) -> usize {
        match self {
            Respec::InPlace(_) => old.geometry.cells(),
            Respec::Remade(f) => f.geometry.cells(),
        }
    }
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
    /// change) against the budget the other fields leave.
    pub(crate) fn respec(
        &self,
        k: usize,
        spec: FieldSpec,
        (bounds, cell): (Rect, f32),
    ) -> Result<Respec, IpsError> {
        spec.validate()?;
        let old = &self.fields[k];
        let g = old.cells_of(&spec, bounds, cell)?;
        check_total(self.total_cells() - old.geometry.cells() + g.cells())?;
        if old.moves_in_place(g) {
            return Ok(Respec::InPlace(spec));
        }
        Ok(Respec::Remade(ScalarField::on_cells(spec, g)?))
    }
}

/// An effect's changes to the fields, checked and built by [`FieldChanges::prepare`] and put in
/// place by [`FieldChanges::commit`], which cannot fail.
pub(crate) struct FieldChanges {
    /// The world the fields will be on.
    world: (Rect, f32),
    /// Fields that go, by name.
    removed: Vec<String>,
    /// Fields that stay with new parameters, by index.
    changed: Vec<(usize, Respec)>,
    /// Fields that are new.
    added: Vec<ScalarField>,
    /// The new air, if it changes.
    air: Option<AirSpec>,
}

impl FieldChanges {
    /// Checks `specs` (the fields an effect now has; `removed` names those it no longer has)
    /// and `air` against `fields` over `world`: each parameter, every field's cells (those that
    /// stay unchanged too, when the world changes), the cell budget, and the memory of every
    /// field that is new or gets new cells. Only those fields are built; nothing is cloned.
    pub(crate) fn prepare(
        fields: &Fields,
        world: (Rect, f32),
        removed: Vec<String>,
        specs: &[FieldSpec],
        air: Option<AirSpec>,
    ) -> Result<Self, IpsError> {
        if let Some(air) = &air {
            air.validate()?;
        }
        let gone = |name: &str| removed.iter().any(|r| r == name);
        let mut changes = Self {
            world,
            removed: Vec::new(),
            changed: Vec::new(),
            added: Vec::new(),
            air,
        };
        let mut total = 0;
        for (k, f) in fields.fields.iter().enumerate() {
            if gone(f.name()) {
                continue;
            }
            match specs.iter().find(|s| s.name == f.name()) {
                Some(spec) if spec != f.spec() => {
                    let respec = fields.respec(k, spec.clone(), world)?;
                    total += respec.cells(f);
                    changes.changed.push((k, respec));
                }
                _ => total += f.cells_over(world.0, world.1)?.cells(),
            }
        }
        for spec in specs
            .iter()
            .filter(|s| fields.get(&s.name).is_none_or(|f| gone(f.name())))
        {
            let new = ScalarField::new(spec.clone(), world.0, world.1)?;
            total += new.geometry.cells();
            changes.added.push(new);
        }
        check_total(total)?;
        let count = fields.len() - removed.iter().filter(|r| fields.get(r).is_some()).count();
        if count + changes.added.len() > MAX_FIELDS {
            return Err(IpsError::TooLarge {
                field: "Fields (how many)",
                value: (count + changes.added.len()) as f64,
                max: MAX_FIELDS as f64,
            });
        }
        changes.removed = removed;
        Ok(changes)
    }

    /// Puts the changes in place: the fields that stay move onto the world, the changed ones
    /// take their parameters (keeping values and pending deposits), the removed ones go and the
    /// new ones come, then the air.
    pub(crate) fn commit(self, fields: &mut Fields) {
        for (k, respec) in self.changed {
            fields.fields[k].respecified(respec);
        }
        if let Err(e) = fields.set_world(self.world.0, self.world.1) {
            // Checked in `prepare`; only a refused allocation can get here.
            error!("{e} (the fields keep their last bounds)");
        }
        fields
            .fields
            .retain(|f| !self.removed.iter().any(|r| r == f.name()));
        fields.fields.extend(self.added);
        if let Some(air) = self.air
            && let Err(e) = fields.set_air(air)
        {
            error!("{e}");
        }
    }
}
