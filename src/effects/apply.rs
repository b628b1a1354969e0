//! Putting an effect's [`EffectSpec`] in the world, and changing a running one in place.

use bevy::prelude::*;

use super::instance::{EffectParts, PartOfEffect};
use super::update::update_particle_system;
use crate::config::{DetectionMethod, IpsConfig};
use crate::effects::EffectSpec;
use crate::error::IpsError;
use crate::fields::{FieldChanges, Fields};
use crate::rules::ReactionRules;
use crate::rules::colliders::{ColliderRules, IpsCollider};
use crate::rules::forces::ForceRules;
use crate::rules::spawns::SpawnRules;
use crate::sim::{Emitters, ParticlePool, ParticleSystem, Preset};

/// The parts of `effect` now in the world: its systems by name, and its colliders.
struct Parts {
    systems: Vec<(String, Entity)>,
    colliders: Vec<Entity>,
}

impl Parts {
    /// The system of the effect called `name`.
    fn system(&self, name: &str) -> Option<Entity> {
        self.systems.iter().find(|(n, _)| n == name).map(|p| p.1)
    }
}

fn parts_of(world: &World, effect: Entity) -> Parts {
    let mut parts = Parts {
        systems: Vec::new(),
        colliders: Vec::new(),
    };
    let Some(list) = world.get::<EffectParts>(effect) else {
        return parts;
    };
    for &e in list.entities() {
        if let Some(s) = world.get::<ParticleSystem>(e) {
            parts.systems.push((s.name.to_string(), e));
        } else if world.get::<IpsCollider>(e).is_some() {
            parts.colliders.push(e);
        }
    }
    parts
}

/// The emitter of `effect` that feeds `system`, if any.
pub(crate) fn emitter_of(world: &World, effect: Entity, system: Entity) -> Option<Entity> {
    let emitters = world.get::<Emitters>(system)?;
    emitters
        .entities()
        .iter()
        .copied()
        .find(|e| world.get::<PartOfEffect>(*e).is_some_and(|p| p.0 == effect))
}

/// Makes the world run `spec` as `effect`: spawns what is new, despawns what the effect no
/// longer has, and on systems that stay writes every setting that differs from `previous` (all
/// of them when `previous` is `None`).
///
/// Atomic: everything that can fail — the effect's checks, the world's config and cell, the new
/// pools and every changed capacity — is checked and reserved first, and only then is anything
/// changed, by steps that cannot fail. A refused effect leaves the world exactly as it was.
pub(crate) fn apply_spec(
    world: &mut World,
    effect: Entity,
    spec: &EffectSpec,
    previous: Option<&EffectSpec>,
    sets_world: bool,
) -> Result<(), IpsError> {
    let plan = prepare(world, effect, spec, previous, sets_world)?;
    commit(world, effect, spec, previous, plan);
    Ok(())
}

/// What [`prepare`] checked and reserved, for [`commit`] to put in place.
struct Plan {
    parts: Parts,
    /// A pool for each new system, in the effect's order.
    pools: Vec<ParticlePool>,
    /// The world's new config and method, when the effect sets the world and it changed.
    config: Option<(IpsConfig, Option<DetectionMethod>)>,
    /// The effect's changes to the world's fields, checked and built, when it changes them or
    /// the world they lie on.
    fields: Option<FieldChanges>,
}

/// Checks everything and reserves all the memory `spec` needs, changing nothing a tick reads
/// (a reserved capacity is spare storage, not state).
fn prepare(
    world: &mut World,
    effect: Entity,
    spec: &EffectSpec,
    previous: Option<&EffectSpec>,
    sets_world: bool,
) -> Result<Plan, IpsError> {
    // An asset made in code has not been through the loader's checks.
    spec.validate()?;
    let parts = parts_of(world, effect);
    let world_changed = |q: &EffectSpec| {
        q.bounds != spec.bounds || q.cell_size != spec.cell_size || q.method != spec.method
    };
    let config = if sets_world && previous.is_none_or(world_changed) {
        let mut config = world.resource::<IpsConfig>().clone();
        config.bounds = spec.bounds;
        if let Some(cell) = spec.cell_size {
            config.cell_size = cell;
        }
        config.validate()?;
        Some((config, spec.method))
    } else {
        None
    };
    let mut pools = Vec::new();
    for p in &spec.systems {
        let before =
            previous.and_then(|q| q.systems.iter().find(|o| o.system.name == p.system.name));
        match parts.system(&p.system.name) {
            None => pools.push(p.build_pool()?),
            Some(e) if before.is_none_or(|b| b.capacity != p.capacity) => {
                if let Some(mut pool) = world.get_mut::<ParticlePool>(e) {
                    pool.reserve_capacity(p.capacity)?;
                }
            }
            Some(_) => {}
        }
    }
    let fields_changed = match previous {
        Some(q) => q.fields != spec.fields || q.air != spec.air,
        // Nothing to add and nothing to remove: the world's fields stay as they are.
        None => !spec.fields.is_empty() || spec.air.is_some(),
    };
    let has_fields = world
        .get_resource::<Fields>()
        .is_some_and(|f| !f.is_empty());
    // New bounds or a new cell move every field, or give it new cells: checked here too.
    let fields = if fields_changed || (config.is_some() && has_fields) {
        Some(field_changes(
            world,
            config.as_ref().map(|c| &c.0),
            previous,
            spec,
        )?)
    } else {
        None
    };
    Ok(Plan {
        parts,
        pools,
        config,
        fields,
    })
}

/// Puts a [`prepare`]d effect in place: nothing here can fail.
fn commit(
    world: &mut World,
    effect: Entity,
    spec: &EffectSpec,
    previous: Option<&EffectSpec>,
    plan: Plan,
) {
    let Plan {
        parts,
        pools,
        config,
        fields,
    } = plan;
    if let Some(changes) = fields {
        changes.commit(&mut world.get_resource_or_init::<Fields>());
    }
    if let Some((config, method)) = config {
        if let Some(method) = method {
            *world.resource_mut::<DetectionMethod>() = method;
        }
        *world.resource_mut::<IpsConfig>() = config;
    }
    if previous.is_none_or(|q| q.rules != spec.rules) {
        let mut rules = world.resource_mut::<ReactionRules>();
        rules.replace_owned(effect, spec.rules.iter().cloned());
    }
    apply_colliders(world, effect, spec, previous, &parts.colliders);
    apply_forces(world, effect, spec, previous);
    for (name, e) in &parts.systems {
        if !spec.systems.iter().any(|p| &*p.system.name == name) {
            despawn_particle_system(world, effect, *e);
        }
    }
    let mut pools = pools.into_iter();
    for p in &spec.systems {
        let before =
            previous.and_then(|q| q.systems.iter().find(|o| o.system.name == p.system.name));
        match parts.system(&p.system.name) {
            Some(e) => update_particle_system(world, effect, e, p, before),
            // `prepare` made a pool for every new system, in this order.
            None => {
                if let Some(pool) = pools.next() {
                    spawn_particle_system(world, effect, p.clone(), pool);
                }
            }
        }
    }
}

/// Colliders and their rules, replaced whole when the effect's differ from `previous` (the
/// rules in their place among the others').
fn apply_colliders(
    world: &mut World,
    effect: Entity,
    spec: &EffectSpec,
    previous: Option<&EffectSpec>,
    current: &[Entity],
) {
    if previous.is_none_or(|q| q.collider_rules != spec.collider_rules) {
        let mut rules = world.get_resource_or_init::<ColliderRules>();
        // The effect was validated, so its collider rules are.
        if let Err(e) = rules.replace_owned(effect, &spec.collider_rules) {
            error!("{e} (the effect's collider rules stay as they were)");
        }
    }
    if previous.is_none_or(|q| q.colliders != spec.colliders) {
        for &e in current {
            world.despawn(e);
        }
        for (c, t) in &spec.colliders {
            world.spawn((
                c.clone(),
                *t,
                GlobalTransform::from(*t),
                ChildOf(effect),
                PartOfEffect(effect),
            ));
        }
    }
}

/// The force rules, replaced whole in their place among the others' when the effect's differ
/// from `previous`, and the solver's settings where the effect has them and they changed.
fn apply_forces(
    world: &mut World,
    effect: Entity,
    spec: &EffectSpec,
    previous: Option<&EffectSpec>,
) {
    if previous.is_none_or(|q| q.forces != spec.forces) {
        let mut rules = world.get_resource_or_init::<ForceRules>();
        // The effect was validated, so its force rules are.
        if let Err(e) = rules.replace_owned(effect, &spec.forces) {
            error!("{e} (the effect's force rules stay as they were)");
        }
    }
    if let Some(solver) = spec.force_solver
        && previous.is_none_or(|q| q.force_solver != spec.force_solver)
    {
        world.insert_resource(solver);
    }
    if previous.is_none_or(|q| q.spawns != spec.spawns) {
        let mut rules = world.get_resource_or_init::<SpawnRules>();
        if let Err(e) = rules.replace_owned(effect, &spec.spawns) {
            error!("{e} (the effect's spawn rules stay as they were)");
        }
    }
}

/// Spawns `preset` as a part of `effect` (its emitter a child of the effect).
fn spawn_particle_system(world: &mut World, effect: Entity, preset: Preset, pool: ParticlePool) {
    let system = preset.spawn_with_in(pool, world);
    world.entity_mut(system).insert(PartOfEffect(effect));
    if let Some(emitter) = world
        .get::<Emitters>(system)
        .and_then(|e| e.entities().first().copied())
    {
        world
            .entity_mut(emitter)
            .insert((PartOfEffect(effect), ChildOf(effect)));
    }
}

/// Despawns a system of `effect` and the effect's emitters that feed it.
fn despawn_particle_system(world: &mut World, effect: Entity, system: Entity) {
    while let Some(emitter) = emitter_of(world, effect, system) {
        world.despawn(emitter);
    }
    world.despawn(system);
}

/// Removes the rules and collider rules of `effect`.
pub(crate) fn remove_effect_rules(world: &mut World, effect: Entity) {
    if let Some(mut rules) = world.get_resource_mut::<ReactionRules>() {
        rules.remove_owned(effect);
    }
    if let Some(mut rules) = world.get_resource_mut::<ColliderRules>() {
        rules.remove_owned(effect);
    }
    if let Some(mut rules) = world.get_resource_mut::<ForceRules>() {
        rules.remove_owned(effect);
    }
    if let Some(mut rules) = world.get_resource_mut::<SpawnRules>() {
        rules.remove_owned(effect);
    }
}

/// `spec`'s changes to the world's [`Fields`]: the fields `previous` had and `spec` has not
/// are removed, those whose parameters the effect changed from `previous` (all of them without
/// one) take them and keep their values, and the air is the effect's where it changed; over the
/// world the new `config` (or the current one) sets. Only the fields that are new or get new
/// cells are built.
fn field_changes(
    world: &World,
    config: Option<&IpsConfig>,
    previous: Option<&EffectSpec>,
    spec: &EffectSpec,
) -> Result<FieldChanges, IpsError> {
    let config = config.unwrap_or_else(|| world.resource::<IpsConfig>());
    let empty = Fields::default();
    let fields = world.get_resource::<Fields>().unwrap_or(&empty);
    let removed = previous
        .iter()
        .flat_map(|q| &q.fields)
        .filter(|gone| !spec.fields.iter().any(|f| f.name == gone.name))
        .map(|gone| gone.name.clone())
        .collect();
    // Only what the file changed is written, so live edits of the rest stay.
    let air = match (&spec.air, previous) {
        (Some(air), Some(q)) if q.air.as_ref() == Some(air) => None,
        (Some(air), _) => Some(air.clone()),
        // The file no longer sets the air: it goes still.
        (None, Some(q)) if q.air.is_some() => Some(crate::fields::AirSpec::still()),
        (None, _) => None,
    };
    let field_specs: Vec<_> = spec
        .fields
        .iter()
        .filter(|f| previous.is_none_or(|q| !q.fields.contains(f)))
        .cloned()
        .collect();
    let world_cells = (config.bounds, config.cell_size);
    FieldChanges::prepare(fields, world_cells, removed, &field_specs, air)
}
