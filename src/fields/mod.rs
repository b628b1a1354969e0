//! Fields on a grid over the world: scalar values (heat, smoke, anything a game names) that
//! particle systems and the game deposit into, that spread and relax each tick, and that rules,
//! forces and gameplay read.
//!
//! ```
//! use bevy::prelude::*;
//! use bevy_ips::fields::{FieldEdges, FieldSpec, Fields};
//!
//! let mut fields = Fields::default();
//! fields.set_world(Rect::new(0.0, 0.0, 100.0, 100.0), 10.0).unwrap();
//! let heat = FieldSpec::new("heat").with_conductivity(50.0).with_edges(FieldEdges::Closed);
//! fields.add(heat).unwrap();
//! fields.get_mut("heat").unwrap().deposit(Vec2::new(50.0, 50.0), 100.0);
//! fields.step(1.0 / 60.0);
//! assert!((fields.get("heat").unwrap().total() - 100.0).abs() < 1e-3);
//! ```

mod air;
#[cfg(test)]
mod air_tests;
mod changes;
#[cfg(test)]
mod edges_tests;
mod field;
mod moving;
#[cfg(feature = "effects")]
mod reload;
mod source;
mod spec;
mod step;
#[cfg(test)]
mod tests;
mod walls;
#[cfg(test)]
mod walls_tests;

use bevy::ecs::schedule::InternedScheduleLabel;
use bevy::prelude::*;

pub use air::AirSpec;
pub use field::ScalarField;
#[cfg(feature = "effects")]
pub(crate) use reload::FieldChanges;
pub use source::FieldSource;
pub use spec::{
    FieldEdges, FieldSpec, MAX_BLOCKING_GROUPS, MAX_FIELD_CELLS, MAX_FIELD_RATE,
    MAX_TOTAL_FIELD_CELLS,
};
pub use step::MAX_DIFFUSION_SUBSTEPS;

use crate::config::IpsConfig;
use crate::error::IpsError;
use crate::schedule::IpsSystems;
use changes::check_total;

/// The most fields an app may have.
pub const MAX_FIELDS: usize = 64;

/// The field stages inside [`IpsSystems::Integrate`], in this order: the fields follow the
/// bounds, colliders block cells, (the particles age and are pushed in the fields and move,)
/// deposits (from particle systems and the game), then each field's step.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FieldSystems {
    /// The fields follow the world's bounds ([`Fields::set_world`]).
    Follow,
    /// Blocking colliders mark the cells they cover (see [`FieldSpec::blocked_by`]).
    Block,
    /// Particle systems and game entities add to the fields' pending deposits.
    Deposit,
    /// Each field takes its deposits, spreads and relaxes.
    Step,
}

/// Every field of the app, over the world's bounds ([`IpsConfig::bounds`]).
#[derive(Resource, Debug, Default, Clone)]
pub struct Fields {
    fields: Vec<ScalarField>,
    /// The bounds and default cell the fields are built on.
    world: Option<(Rect, f32)>,
    /// The air: its wind and its updraft.
    air: air::Air,
}

impl Fields {
    /// Adds a field; refused (naming the field) when a parameter is bad, the name is taken, or
    /// its cells would be too fine for the world.
    pub fn add(&mut self, spec: FieldSpec) -> Result<(), IpsError> {
        spec.validate()?;
        if self.get(&spec.name).is_some() {
            return Err(IpsError::InField {
                name: spec.name.clone(),
                error: Box::new(IpsError::Unsupported {
                    field: "FieldSpec::name",
                    reason: "is already the name of another field",
                }),
            });
        }
        if self.fields.len() >= MAX_FIELDS {
            return Err(IpsError::TooLarge {
                field: "Fields (how many)",
                value: (self.fields.len() + 1) as f64,
                max: MAX_FIELDS as f64,
            });
        }
        let (bounds, cell) = self.world_or_unit();
        let cells = field::field_geometry(&spec.name, bounds, spec.cell_size.unwrap_or(cell))?;
        check_total(self.total_cells() + cells.cells())?;
        self.fields.push(ScalarField::new(spec, bounds, cell)?);
        Ok(())
    }

    /// Gives the field of `spec`'s name these parameters, keeping its values and its pending
    /// deposits, or adds it; refused (nothing changed) like [`add`](Self::add). A change that
    /// keeps the field's cells (every parameter but the cell size) changes it in place:
    /// nothing is allocated or resampled. New cells take the old field's values at their
    /// centres.
    pub fn replace(&mut self, spec: FieldSpec) -> Result<(), IpsError> {
        let Some(k) = self.index_of(&spec.name) else {
            return self.add(spec);
        };
        if self.fields[k].spec() == &spec {
            return Ok(());
        }
        let others = self.total_cells() - self.fields[k].geometry.cells();
        let respec = self.respec(k, spec, self.world_or_unit(), others)?;
        self.fields[k].respecified(respec);
        Ok(())
    }

    /// The bounds and default cell the fields are on (a unit square before any).
    fn world_or_unit(&self) -> (Rect, f32) {
        self.world.unwrap_or((Rect::new(0.0, 0.0, 1.0, 1.0), 1.0))
    }

    /// Cells of every field together.
    pub fn total_cells(&self) -> usize {
        self.fields.iter().map(|f| f.geometry.cells()).sum()
    }

    /// Removes the field called `name`; whether there was one.
    pub fn remove(&mut self, name: &str) -> bool {
        let before = self.fields.len();
        self.fields.retain(|f| f.name() != name);
        self.fields.len() != before
    }

    /// The field called `name`.
    pub fn get(&self, name: &str) -> Option<&ScalarField> {
        self.fields.iter().find(|f| f.name() == name)
    }

    /// The field called `name`, to deposit into or write.
    pub fn get_mut(&mut self, name: &str) -> Option<&mut ScalarField> {
        self.fields.iter_mut().find(|f| f.name() == name)
    }

    /// The index of the field called `name` (stable until a field is added or removed).
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.fields.iter().position(|f| f.name() == name)
    }

    /// The field at `index`, to deposit into.
    pub fn at_mut(&mut self, index: usize) -> Option<&mut ScalarField> {
        self.fields.get_mut(index)
    }

    /// The value of field `name` at `p`, if there is such a field.
    pub fn sample(&self, name: &str, p: Vec2) -> Option<f32> {
        self.get(name).map(|f| f.sample(p))
    }

    /// Every field, in the order they were added.
    pub fn iter(&self) -> impl Iterator<Item = &ScalarField> {
        self.fields.iter()
    }

    /// How many fields there are.
    pub fn len(&self) -> usize {
        self.fields.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.fields.is_empty()
    }

    /// Puts every field over `bounds` (cells of `default_cell` where a field has no size of its
    /// own). Bounds that only moved (a camera panning) move each field by the nearest whole
    /// number of its cells, in place: the values move with them, cells coming in are ambient,
    /// nothing is allocated and nothing blurs. Bounds of another size remake the cells, each
    /// taking the old field's value at its centre. All or nothing: a field whose cells would be
    /// too fine refuses the change and every field stays as it was.
    pub fn set_world(&mut self, bounds: Rect, default_cell: f32) -> Result<(), IpsError> {
        if self.world == Some((bounds, default_cell)) {
            return Ok(());
        }
        let mut total = 0;
        for f in &self.fields {
            total += f.cells_over(bounds, default_cell)?.cells();
        }
        check_total(total)?;
        // Fields on new cells are made first (nothing allocated when every field only moves),
        // so that a refusal changes nothing.
        let mut remade = Vec::new();
        for (k, f) in self.fields.iter().enumerate() {
            let g = f.cells_over(bounds, default_cell)?;
            if !f.moves_in_place(g) {
                remade.push((k, ScalarField::on_cells(f.spec.clone(), g)?));
            }
        }
        for f in &mut self.fields {
            if let Ok(g) = f.cells_over(bounds, default_cell)
                && f.moves_in_place(g)
            {
                f.shift_onto(g);
            }
        }
        for (k, new) in remade {
            self.fields[k].remade_as(new);
        }
        self.world = Some((bounds, default_cell));
        Ok(())
    }

    /// Advances every field by `dt` seconds: its pending deposits, the air's lift, the air's
    /// advection (for a field the air carries), diffusion, relaxation.
    pub fn step(&mut self, dt: f32) {
        for f in &mut self.fields {
            f.take_pending();
        }
        self.air.step(&self.fields, dt);
        for f in &mut self.fields {
            step::step_field(f, dt, &self.air);
        }
    }

    /// The wind: the air's velocity in world units a second before heat lifts it, the same
    /// over the whole world.
    pub fn wind(&self) -> Vec2 {
        self.air.spec.wind
    }

    /// Sets the wind; refused when not finite or faster than [`MAX_FIELD_RATE`] units a second.
    pub fn set_wind(&mut self, wind: Vec2) -> Result<(), IpsError> {
        AirSpec {
            wind,
            ..self.air.spec.clone()
        }
        .validate()?;
        self.air.spec.wind = wind;
        Ok(())
    }

    /// What the air does: its wind and what lifts it.
    pub fn air(&self) -> &AirSpec {
        &self.air.spec
    }

    /// Sets what the air does, keeping the updraft where the same field still lifts it;
    /// refused (nothing changed) when a parameter is bad. A `lift_field` that names no field
    /// lifts nothing.
    pub fn set_air(&mut self, spec: AirSpec) -> Result<(), IpsError> {
        spec.validate()?;
        if spec.lift_field != self.air.spec.lift_field {
            self.air.updraft = None;
        }
        self.air.spec = spec;
        Ok(())
    }

    /// The air's velocity at `p` (world units a second): the wind plus the updraft there.
    pub fn air_velocity(&self, p: Vec2) -> Vec2 {
        self.air.velocity_at(p)
    }

    /// The updraft beyond the wind, world units a second upward, on the lifting field's cells;
    /// `None` when nothing lifts the air.
    pub fn updraft(&self) -> Option<&ScalarField> {
        self.air.updraft.as_ref().map(|u| &u.0)
    }

    /// Hashes every field and, with fields, the air (nothing when there is none, so an app
    /// without fields hashes as before fields existed).
    pub fn hash_into(&self, hasher: &mut impl core::hash::Hasher) {
        for f in &self.fields {
            f.hash_into(hasher);
        }
        if !self.fields.is_empty() {
            self.air.hash_into(hasher);
        }
    }
}

/// `FieldSystems::Follow`: the fields move with the world's bounds.
fn follow_world(config: Res<IpsConfig>, mut fields: ResMut<Fields>) {
    if fields.is_empty() {
        return;
    }
    if let Err(e) = fields.set_world(config.bounds, config.cell_size) {
        warn_once!("{e} (the fields keep their last bounds)");
    }
}

/// `FieldSystems::Step`: steps every field by the tick's time.
fn step_fields(time: Res<Time>, mut fields: ResMut<Fields>) {
    if fields.is_empty() {
        return;
    }
    fields.step(time.delta_secs());
}

/// Adds [`Fields`] and steps them in `schedule`.
pub(crate) struct FieldsPlugin {
    pub schedule: InternedScheduleLabel,
}

impl Plugin for FieldsPlugin {
    fn build(&self, app: &mut App) {
        let world = app
            .world()
            .get_resource::<IpsConfig>()
            .map(|c| (c.bounds, c.cell_size));
        let mut fields = app
            .world_mut()
            .remove_resource::<Fields>()
            .unwrap_or_default();
        if let Some((bounds, cell)) = world
            && let Err(e) = fields.set_world(bounds, cell)
        {
            error!("{e}");
        }
        app.insert_resource(fields)
            .configure_sets(
                self.schedule,
                (
                    FieldSystems::Follow,
                    FieldSystems::Block,
                    FieldSystems::Deposit,
                    FieldSystems::Step,
                )
                    .chain()
                    .in_set(IpsSystems::Integrate),
            )
            .register_type::<FieldSource>()
            .add_systems(
                self.schedule,
                (
                    follow_world.in_set(FieldSystems::Follow),
                    source::deposit_sources.in_set(FieldSystems::Deposit),
                    step_fields.in_set(FieldSystems::Step),
                ),
            );
    }
}
