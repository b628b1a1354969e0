//! An effect's changes to the fields, in two steps: [`FieldChanges::prepare`] checks every
//! field against the world it will lie on and builds only the fields that are new or get new
//! cells; [`FieldChanges::commit`] puts them in place and cannot fail.

use bevy::prelude::*;

use super::air::AirSpec;
use super::changes::{Respec, check_total};
use super::field::ScalarField;
use super::spec::FieldSpec;
use super::{Fields, MAX_FIELDS};
use crate::error::IpsError;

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
                    // Checked alone here; the whole effect's cells are checked below.
                    let respec = fields.respec(k, spec.clone(), world, 0)?;
                    total += cells(&respec, f);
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

/// The cells field `old` will have with `respec`.
fn cells(respec: &Respec, old: &ScalarField) -> usize {
    match respec {
        Respec::InPlace(_) => old.geometry.cells(),
        Respec::Remade(f) => f.geometry.cells(),
    }
}
