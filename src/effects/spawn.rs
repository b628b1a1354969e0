//! Putting a [`EffectSpec`] in the world: its config, its scaled form, and spawning its systems,
//! rules and colliders.

use bevy::prelude::*;

use crate::config::IpsConfig;
use crate::effects::EffectSpec;
use crate::error::IpsError;
use crate::fields::{AirSpec, FieldSpec, Fields};
use crate::rules::ReactionRule;
use crate::rules::ReactionRules;
use crate::rules::colliders::{ColliderRules, IpsCollider};
use crate::rules::forces::{ForceRule, ForceRules, ForceSolver};
use crate::rules::spawns::{SpawnRule, SpawnRules};
use crate::sim::Preset;

/// Marks the entities an effect spawned besides its particle systems (its colliders), so that a
/// reset removes them with the systems.
#[derive(Component, Debug, Clone, Copy, Default)]
pub struct SpecEntity;

impl EffectSpec {
    /// The effect in units `k` times smaller (`k` pixels per thesis unit): bounds, the cell it
    /// is made for, every preset ([`Preset::scaled`]), rule and collider. Run it with
    /// `scaled.config(base.scaled(k))`: [`config`](Self::config) takes the scaled bounds.
    ///
    /// # Panics
    /// If `k` is not finite and positive.
    pub fn scaled(mut self, k: f32) -> EffectSpec {
        if let Err(e) = crate::sim::check_scale("EffectSpec::scaled", k) {
            panic!("{e}");
        }
        self.bounds = Rect {
            min: self.bounds.min * k,
            max: self.bounds.max * k,
        };
        self.cell_size = self.cell_size.map(|c| c * k);
        self.systems = self.systems.into_iter().map(|p| p.scaled(k)).collect();
        self.rules = self.rules.into_iter().map(|r| r.scaled(k)).collect();
        for f in &mut self.fields {
            f.cell_size = f.cell_size.map(|c| c * k);
            f.conductivity *= k * k;
        }
        if let Some(air) = &mut self.air {
            air.wind *= k;
            air.lift *= k;
        }
        for (c, t) in &mut self.colliders {
            *c = c.clone().scaled(k);
            t.translation *= k;
        }
        self.forces = self.forces.into_iter().map(|r| r.scaled(k)).collect();
        self
    }

    /// `base` with this effect's bounds (and its cell, if it has one).
    pub fn config(&self, base: IpsConfig) -> IpsConfig {
        IpsConfig {
            bounds: self.bounds,
            cell_size: self.cell_size.unwrap_or(base.cell_size),
            ..base
        }
    }

    /// Spawns every system of the effect and its colliders, and adds its rules to
    /// [`ReactionRules`] and [`ColliderRules`] (which the command adds if the app has none).
    pub fn spawn(self, commands: &mut Commands) -> Vec<Entity> {
        let (rules, collider_rules) = (self.rules, self.collider_rules);
        let (fields, air) = (self.fields, self.air);
        let (forces, solver, spawns) = (self.forces, self.force_solver, self.spawns);
        commands.queue(move |world: &mut World| {
            if let Err(e) = add_fields(world, fields, air) {
                error!("{e} (the fields are left out)");
            }
            if let Err(e) = add_forces(world, forces, solver) {
                error!("{e} (the force rules are left out)");
            }
            if let Err(e) = add_spawns(world, spawns) {
                error!("{e} (the spawn rules are left out)");
            }
            world.get_resource_or_init::<ReactionRules>().extend(rules);
            let mut colliders = world.get_resource_or_init::<ColliderRules>();
            for r in collider_rules {
                if let Err(e) = colliders.add(r) {
                    error!("{e} (the collider rule is left out)");
                }
            }
        });
        for (c, t) in self.colliders {
            commands.spawn(collider_bundle(c, t));
        }
        self.systems
            .into_iter()
            .map(|p| p.spawn(commands))
            .collect()
    }

    /// Spawns every system of the effect into `world` and adds its rules.
    ///
    /// # Panics
    /// If the effect is invalid (see [`try_spawn_in`](Self::try_spawn_in)).
    pub fn spawn_in(self, world: &mut World) -> Vec<Entity> {
        self.try_spawn_in(world).unwrap_or_else(|e| panic!("{e}"))
    }

    /// [`spawn_in`](Self::spawn_in), or an error with nothing spawned: every preset and rule is
    /// checked and every pool reserved before anything enters the world.
    pub fn try_spawn_in(self, world: &mut World) -> Result<Vec<Entity>, IpsError> {
        let pools = self
            .systems
            .iter()
            .map(Preset::build_pool)
            .collect::<Result<Vec<_>, _>>()?;
        self.rules.iter().try_for_each(ReactionRule::validate)?;
        self.collider_rules.iter().try_for_each(|r| r.validate())?;
        self.forces.iter().try_for_each(ForceRule::validate)?;
        if let Some(s) = &self.force_solver {
            s.validate()?;
        }
        self.spawns.iter().try_for_each(SpawnRule::validate)?;
        add_fields(world, self.fields, self.air)?;
        add_forces(world, self.forces, self.force_solver)?;
        add_spawns(world, self.spawns)?;
        world
            .get_resource_or_init::<ReactionRules>()
            .extend(self.rules);
        let mut colliders = world.get_resource_or_init::<ColliderRules>();
        for r in self.collider_rules {
            colliders.add(r)?;
        }
        for (c, t) in self.colliders {
            world.spawn(collider_bundle(c, t));
        }
        Ok(self
            .systems
            .into_iter()
            .zip(pools)
            .map(|(p, pool)| p.spawn_with_in(pool, world))
            .collect())
    }
}

/// An effect's collider entity: placed now (its `GlobalTransform` too, so the first tick sees it).
fn collider_bundle(
    c: IpsCollider,
    t: Transform,
) -> (IpsCollider, Transform, GlobalTransform, SpecEntity) {
    (c, t, GlobalTransform::from(t), SpecEntity)
}

/// Adds `field_specs` to the world's [`Fields`] (made if the app has none, over the config's
/// world), each at its ambient value, replacing a field of the same name, and sets the `air`.
/// All or nothing.
pub(crate) fn add_fields(
    world: &mut World,
    field_specs: Vec<FieldSpec>,
    air: Option<AirSpec>,
) -> Result<(), IpsError> {
    if field_specs.is_empty() && air.is_none() {
        return Ok(());
    }
    let config = world
        .get_resource::<IpsConfig>()
        .cloned()
        .unwrap_or_default();
    let mut fields = world.get_resource::<Fields>().cloned().unwrap_or_default();
    fields.set_world(config.bounds, config.cell_size)?;
    for field in field_specs {
        fields.remove(&field.name);
        fields.add(field)?;
    }
    if let Some(air) = air {
        fields.set_air(air)?;
    }
    world.insert_resource(fields);
    Ok(())
}

/// Adds `spawns` to the app's [`SpawnRules`] (every rule checked first: on an error nothing is
/// added).
fn add_spawns(world: &mut World, spawns: Vec<SpawnRule>) -> Result<(), IpsError> {
    spawns.iter().try_for_each(SpawnRule::validate)?;
    let mut rules = world.get_resource_or_init::<SpawnRules>();
    for r in spawns {
        rules.add(r)?;
    }
    Ok(())
}

/// Adds `forces` to the app's [`ForceRules`] and puts `solver` in place (every rule checked
/// first: on an error nothing is added).
fn add_forces(
    world: &mut World,
    forces: Vec<ForceRule>,
    solver: Option<ForceSolver>,
) -> Result<(), IpsError> {
    forces.iter().try_for_each(ForceRule::validate)?;
    if let Some(s) = solver {
        s.validate()?;
        world.insert_resource(s);
    }
    let mut rules = world.get_resource_or_init::<ForceRules>();
    for r in forces {
        rules.add(r)?;
    }
    Ok(())
}
