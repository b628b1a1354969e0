//! The running state of an effect as a [`EffectSpec`] again (what the panel's Save writes), and
//! writing it back to its file.

use bevy::prelude::*;

use super::apply::emitter_of;
use super::asset::IpsEffectAsset;
use super::instance::{EffectParts, EffectState, IpsEffect};
use crate::config::{DetectionMethod, IpsConfig};
use crate::effects::EffectSpec;
use crate::effects::effect_to_ron;
use crate::rules::ReactionRules;
use crate::rules::colliders::{ColliderRules, IpsCollider};
use crate::rules::forces::{ForceRules, ForceSolver};
use crate::sim::{
    Acceleration, CarriedByWind, ColorOverLife, Drag, EdgeBehavior, Emitter, FieldAgings,
    FieldDeposits, FieldPushes, OpacityOverLife, ParticleBlend, ParticleLayer, ParticleLiquid,
    ParticlePool, ParticleRibbon, ParticleRotation, ParticleSystem, ParticleTemplate,
    ParticleTexture, Preset, SizeOverLife,
};

/// Marks an emitter or a collider of an effect whose live place [`save_effect`] (and
/// [`capture_effect`]) writes. Without it they write the place the file gave: where the game
/// moves an emitter or a collider at run time (a torch in the player's hand, a platform) is
/// the game's, not an edit of the effect. The tuning panel puts it on an emitter whose position
/// it edits; a game may put it on a part it places by hand to have the place saved.
#[derive(Component, Debug, Clone, Copy, Default, PartialEq, Eq, Reflect)]
#[reflect(Component)]
pub struct SavesPlace;

/// The effect on `effect` as it runs now: its systems with their live settings (in the order of
/// its file), its rules, its colliders' shapes and rules as the game or the panel left them, and
/// its world (from [`IpsConfig`] if the effect sets the world). Emitters and colliders are at the
/// places the file gives them (relative to the effect), or at their live places where marked
/// [`SavesPlace`]. `None` if the entity runs no effect yet.
pub fn capture_effect(world: &World, effect: Entity) -> Option<EffectSpec> {
    let applied = world.get::<EffectState>(effect)?.applied()?;
    let mut spec = applied.clone();
    let parts = world.get::<EffectParts>(effect)?.entities().to_vec();
    let mut systems: Vec<(Option<usize>, Preset)> = parts
        .iter()
        .filter_map(|&e| preset_of(world, effect, e, applied))
        .map(|p| {
            let order = applied
                .systems
                .iter()
                .position(|a| a.system.name == p.system.name);
            (order, p)
        })
        .collect();
    systems.sort_by(|a, b| {
        (a.0.is_none(), a.0, &a.1.system.name).cmp(&(b.0.is_none(), b.0, &b.1.system.name))
    });
    spec.systems = systems.into_iter().map(|(_, p)| p).collect();
    spec.rules = world
        .get_resource::<ReactionRules>()
        .map(|r| r.owned(effect).cloned().collect())
        .unwrap_or_default();
    if let Some(fields) = world.get_resource::<crate::fields::Fields>() {
        for f in &mut spec.fields {
            if let Some(live) = fields.get(&f.name) {
                *f = live.spec().clone();
            }
        }
        if spec.air.is_some() {
            spec.air = Some(fields.air().clone());
        }
    }
    spec.forces = world
        .get_resource::<ForceRules>()
        .map(|r| r.owned(effect).cloned().collect())
        .unwrap_or_default();
    if spec.force_solver.is_some() {
        spec.force_solver = world.get_resource::<ForceSolver>().copied();
    }
    spec.spawns = world
        .get_resource::<crate::rules::spawns::SpawnRules>()
        .map(|r| r.owned(effect).cloned().collect())
        .unwrap_or_default();
    spec.collider_rules = world
        .get_resource::<ColliderRules>()
        .map(|r| r.owned(effect).cloned().collect())
        .unwrap_or_default();
    let colliders: Vec<(IpsCollider, Transform, bool)> = parts
        .iter()
        .filter_map(|&e| {
            Some((
                world.get::<IpsCollider>(e)?.clone(),
                *world.get::<Transform>(e)?,
                world.get::<SavesPlace>(e).is_some(),
            ))
        })
        .collect();
    // The colliders are spawned in the file's order: the k-th is the file's k-th.
    let same_list = colliders.len() == applied.colliders.len();
    spec.colliders = colliders
        .into_iter()
        .enumerate()
        .map(|(k, (c, live, keeps))| match same_list && !keeps {
            true => (c, applied.colliders[k].1),
            false => (c, live),
        })
        .collect();
    if world.get::<IpsEffect>(effect).is_some_and(|f| f.world) {
        let config = world.resource::<IpsConfig>();
        spec.bounds = config.bounds;
        if spec.cell_size.is_some() {
            spec.cell_size = Some(config.cell_size);
        }
        if spec.method.is_some() {
            spec.method = world.get_resource::<DetectionMethod>().copied();
        }
    }
    Some(spec)
}

/// The live settings of particle system `e` (a part of `effect`) as a preset, its emitter at
/// the place `applied` gives it unless marked [`SavesPlace`].
fn preset_of(world: &World, effect: Entity, e: Entity, applied: &EffectSpec) -> Option<Preset> {
    let system = world.get::<ParticleSystem>(e)?.clone();
    let pool = world.get::<ParticlePool>(e)?;
    let filed = applied
        .systems
        .iter()
        .find(|p| p.system.name == system.name)
        .and_then(|p| p.emitter.as_ref().map(|(_, at)| *at));
    let emitter = emitter_of(world, effect, e).and_then(|em| {
        let emitter = world.get::<Emitter>(em)?.clone();
        let live = world.get::<Transform>(em)?.translation.truncate();
        let at = match filed {
            Some(at) if world.get::<SavesPlace>(em).is_none() => at,
            _ => live,
        };
        Some((emitter, at))
    });
    Some(Preset {
        system,
        capacity: pool.capacity(),
        overflow: pool.overflow(),
        template: *world.get::<ParticleTemplate>(e)?,
        acceleration: world.get::<Acceleration>(e).copied(),
        drag: world.get::<Drag>(e).copied(),
        color_over_life: world.get::<ColorOverLife>(e).cloned(),
        opacity_over_life: world.get::<OpacityOverLife>(e).cloned(),
        size_over_life: world.get::<SizeOverLife>(e).cloned(),
        edge: world.get::<EdgeBehavior>(e).copied().unwrap_or_default(),
        texture: world.get::<ParticleTexture>(e).copied().unwrap_or_default(),
        blend: world.get::<ParticleBlend>(e).copied().unwrap_or_default(),
        layer: world.get::<ParticleLayer>(e).copied(),
        rotation: world.get::<ParticleRotation>(e).copied(),
        liquid: world.get::<ParticleLiquid>(e).copied(),
        ribbon: world.get::<ParticleRibbon>(e).copied(),
        emitter,
        carried_by_wind: world.get::<CarriedByWind>(e).is_some(),
        deposits: world
            .get::<FieldDeposits>(e)
            .map(|d| d.0.clone())
            .unwrap_or_default(),
        ages_in: world
            .get::<FieldAgings>(e)
            .map(|a| a.0.clone())
            .unwrap_or_default(),
        pushed_by: world
            .get::<FieldPushes>(e)
            .map(|p| p.0.clone())
            .unwrap_or_default(),
    })
}

/// Writes the effect on `effect` as it runs now ([`capture_effect`]) back to the file it was
/// loaded from, through the asset source's writer, formatted (the file's comments are not
/// kept). The written version becomes the one [`IpsEffect::revert`] returns to. Returns the
/// file's asset path, or a one-line reason.
pub fn save_effect(world: &mut World, effect: Entity) -> Result<String, String> {
    let spec = capture_effect(world, effect).ok_or("the effect has not loaded yet")?;
    spec.validate()
        .map_err(|e| format!("the running effect is not valid: {e}"))?;
    let handle = world
        .get::<IpsEffect>(effect)
        .ok_or("not an effect entity")?
        .handle
        .clone();
    let server = world.resource::<AssetServer>();
    let path = server
        .get_path(handle.id())
        .ok_or("the effect was not loaded from a file")?
        .into_owned();
    let source = server
        .get_source(path.source())
        .map_err(|e| e.to_string())?;
    let writer = source.writer().map_err(|e| format!("{path}: {e}"))?;
    let text = effect_to_ron(&spec);
    bevy::tasks::block_on(writer.write_bytes(path.path(), text.as_bytes()))
        .map_err(|e| format!("{path}: {e}"))?;
    if let Some(mut state) = world.get_mut::<EffectState>(effect) {
        state.applied = Some(spec.clone());
        state.baseline += 1;
    }
    let _ = world
        .resource_mut::<Assets<IpsEffectAsset>>()
        .insert(handle.id(), IpsEffectAsset(spec));
    Ok(path.to_string())
}
