//! The scene an app is running, and its reset.

use bevy::prelude::*;

use crate::effects::EffectSpec;
use crate::rules::ReactionRules;

/// The scene an app is running, kept so that it can be reset (the examples' `R` key and the
/// panel's reset button).
#[derive(Resource, Debug, Clone)]
pub struct ActiveScene(pub EffectSpec);

/// Despawns every particle system and emitter, clears the rules, the statistics and the tick, and
/// spawns the [`ActiveScene`] again (with the current seed): a fresh start without restarting the
/// app.
pub fn reset_active_scene(world: &mut World) {
    let Some(scene) = world.get_resource::<ActiveScene>().map(|s| s.0.clone()) else {
        return;
    };
    let doomed: Vec<Entity> = world
        .query_filtered::<Entity, Or<(
            With<crate::sim::ParticleSystem>,
            With<crate::sim::Emitter>,
            With<crate::effects::SceneEntity>,
        )>>()
        .iter(world)
        .collect();
    for e in doomed {
        world.despawn(e);
    }
    world.resource_mut::<ReactionRules>().clear();
    if let Some(mut colliders) = world.get_resource_mut::<crate::rules::colliders::ColliderRules>()
    {
        *colliders = default();
    }
    crate::stats::reset_run_counters(world);
    scene.spawn_in(world);
}
