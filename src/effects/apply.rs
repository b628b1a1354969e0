//! Putting an effect's [`Scene`] in the world, and changing a running one in place.

use bevy::prelude::*;

use super::instance::{EffectParts, PartOfEffect};
use crate::config::{DetectionMethod, IpsConfig};
use crate::error::IpsError;
use crate::rules::ReactionRules;
use crate::rules::colliders::{ColliderRules, IpsCollider};
use crate::scenes::Scene;
use crate::sim::{
    Acceleration, ColorOverLife, Drag, EmitsInto, Emitter, Emitters, OpacityOverLife, ParticlePool,
    ParticleSystem, Preset, SizeOverLife,
};

/// The parts of `effect` now in the world: its systems by name, and its colliders.
struct Parts {
    systems: Vec<(String, Entity)>,
    colliders: Vec<Entity>,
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

/// Makes the world run `scene` as `effect`: spawns what is new, despawns what the scene no
/// longer has, and on systems that stay writes every setting that differs from `previous` (all
/// of them when `previous` is `None`). New pools are reserved first: if one cannot be, nothing
/// changes.
pub(crate) fn apply_scene(
    world: &mut World,
    effect: Entity,
    scene: &Scene,
    previous: Option<&Scene>,
    sets_world: bool,
) -> Result<(), IpsError> {
    // An asset made in code has not been through the loader's checks.
    scene.validate()?;
    let parts = parts_of(world, effect);
    let existing = |name: &str| parts.systems.iter().find(|(n, _)| n == name).map(|p| p.1);
    let mut pools = Vec::new();
    for p in &scene.systems {
        if existing(&p.system.name).is_none() {
            pools.push(p.build_pool()?);
        }
    }
    let world_changed = |q: &Scene| {
        q.bounds != scene.bounds || q.cell_size != scene.cell_size || q.method != scene.method
    };
    if sets_world && previous.is_none_or(world_changed) {
        set_world(world, scene)?;
    }
    let same_rules = previous.is_some_and(|q| q.rules == scene.rules);
    if !same_rules {
        let mut rules = world.resource_mut::<ReactionRules>();
        rules.remove_owned(effect);
        rules.extend_owned(Some(effect), scene.rules.iter().cloned());
    }
    apply_colliders(world, effect, scene, previous, &parts.colliders)?;
    for (name, e) in &parts.systems {
        if !scene.systems.iter().any(|p| &*p.system.name == name) {
            despawn_system(world, effect, *e);
        }
    }
    let mut pools = pools.into_iter();
    for p in &scene.systems {
        let before =
            previous.and_then(|q| q.systems.iter().find(|o| o.system.name == p.system.name));
        match existing(&p.system.name) {
            Some(e) => update_system(world, effect, e, p, before)?,
            None => {
                let pool = pools.next().expect("a pool for every new system");
                spawn_system(world, effect, p.clone(), pool);
            }
        }
    }
    Ok(())
}

/// The world's bounds, cell and method from the scene, checked whole.
fn set_world(world: &mut World, scene: &Scene) -> Result<(), IpsError> {
    if let Some(method) = scene.method {
        *world.resource_mut::<DetectionMethod>() = method;
    }
    let mut config = world.resource::<IpsConfig>().clone();
    config.bounds = scene.bounds;
    if let Some(cell) = scene.cell_size {
        config.cell_size = cell;
    }
    config.validate()?;
    *world.resource_mut::<IpsConfig>() = config;
    Ok(())
}

/// Colliders and their rules, replaced whole when the scene's differ from `previous`.
fn apply_colliders(
    world: &mut World,
    effect: Entity,
    scene: &Scene,
    previous: Option<&Scene>,
    current: &[Entity],
) -> Result<(), IpsError> {
    if previous.is_none_or(|q| q.collider_rules != scene.collider_rules) {
        scene.collider_rules.iter().try_for_each(|r| r.validate())?;
        let mut rules = world.get_resource_or_init::<ColliderRules>();
        rules.remove_owned(effect);
        for r in &scene.collider_rules {
            rules.add_owned(Some(effect), r.clone())?;
        }
    }
    if previous.is_none_or(|q| q.colliders != scene.colliders) {
        for &e in current {
            world.despawn(e);
        }
        for (c, t) in &scene.colliders {
            world.spawn((
                c.clone(),
                *t,
                GlobalTransform::from(*t),
                ChildOf(effect),
                PartOfEffect(effect),
            ));
        }
    }
    Ok(())
}

/// Spawns `preset` as a part of `effect` (its emitter a child of the effect).
fn spawn_system(world: &mut World, effect: Entity, preset: Preset, pool: ParticlePool) {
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
fn despawn_system(world: &mut World, effect: Entity, system: Entity) {
    while let Some(emitter) = emitter_of(world, effect, system) {
        world.despawn(emitter);
    }
    world.despawn(system);
}

/// Inserts `value`, or removes the component when it is `None`.
fn set_optional<T: Component + Clone>(world: &mut World, e: Entity, value: &Option<T>) {
    match value {
        Some(v) => {
            world.entity_mut(e).insert(v.clone());
        }
        None => {
            world.entity_mut(e).remove::<T>();
        }
    }
}

/// Writes the settings of `p` that differ from `before` (all when `None`) on system `e`.
fn update_system(
    world: &mut World,
    effect: Entity,
    e: Entity,
    p: &Preset,
    before: Option<&Preset>,
) -> Result<(), IpsError> {
    macro_rules! changed {
        ($field:ident) => {
            before.is_none_or(|b| b.$field != p.$field)
        };
    }
    if changed!(capacity) || changed!(overflow) {
        let mut pool = world
            .get_mut::<ParticlePool>(e)
            .expect("a particle system has a pool");
        pool.set_capacity(p.capacity)?;
        pool.drop_over_capacity();
        pool.set_overflow(p.overflow);
    }
    if changed!(system) {
        world.entity_mut(e).insert(p.system.clone());
    }
    if changed!(template) {
        world.entity_mut(e).insert(p.template);
    }
    if changed!(edge) {
        world.entity_mut(e).insert(p.edge);
    }
    if changed!(texture) || changed!(blend) {
        world.entity_mut(e).insert((p.texture, p.blend));
    }
    if changed!(acceleration) {
        set_optional::<Acceleration>(world, e, &p.acceleration);
    }
    if changed!(drag) {
        set_optional::<Drag>(world, e, &p.drag);
    }
    if changed!(color_over_life) {
        set_optional::<ColorOverLife>(world, e, &p.color_over_life);
    }
    if changed!(opacity_over_life) {
        set_optional::<OpacityOverLife>(world, e, &p.opacity_over_life);
    }
    if changed!(size_over_life) {
        set_optional::<SizeOverLife>(world, e, &p.size_over_life);
    }
    if changed!(layer) {
        set_optional(world, e, &p.layer);
    }
    if changed!(rotation) {
        set_optional(world, e, &p.rotation);
    }
    let emitter_changed = before.is_none_or(|b| match (&b.emitter, &p.emitter) {
        (Some((x, xp)), Some((y, yp))) => !x.same_settings(y) || xp != yp,
        (None, None) => false,
        _ => true,
    });
    if emitter_changed {
        update_emitter(world, effect, e, p.emitter.as_ref());
    }
    Ok(())
}

/// Gives system `e` of `effect` the emitter `wanted` (changing the one it has in place).
fn update_emitter(world: &mut World, effect: Entity, e: Entity, wanted: Option<&(Emitter, Vec2)>) {
    let current = emitter_of(world, effect, e);
    match (current, wanted) {
        (Some(em), Some((settings, pos))) => {
            let mut entity = world.entity_mut(em);
            if let Some(mut emitter) = entity.get_mut::<Emitter>() {
                emitter.set_settings(settings);
            }
            if let Some(mut t) = entity.get_mut::<Transform>() {
                t.translation = pos.extend(t.translation.z);
            }
        }
        (None, Some((settings, pos))) => {
            world.spawn((
                settings.clone(),
                Transform::from_translation(pos.extend(0.0)),
                EmitsInto(e),
                ChildOf(effect),
                PartOfEffect(effect),
            ));
        }
        (Some(em), None) => {
            world.despawn(em);
        }
        (None, None) => {}
    }
}

/// Removes the rules and collider rules of `effect`.
pub(crate) fn remove_effect_rules(world: &mut World, effect: Entity) {
    if let Some(mut rules) = world.get_resource_mut::<ReactionRules>() {
        rules.remove_owned(effect);
    }
    if let Some(mut rules) = world.get_resource_mut::<ColliderRules>() {
        rules.remove_owned(effect);
    }
}
