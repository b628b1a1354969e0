//! The spec an app runs without a file (built in code), and its reset.

use bevy::prelude::*;

use crate::effects::EffectSpec;
use crate::rules::ReactionRules;

/// The effect an app runs without a file (an [`EffectSpec`] built in code), kept so that it can
/// be started again (the panel's reset button, an example's `R` key).
#[derive(Resource, Debug, Clone)]
pub struct ActiveSpec(pub EffectSpec);

/// Despawns every particle system and emitter, clears the rules, the statistics and the tick, and
/// spawns the [`ActiveSpec`] again (with the current seed): a fresh start without restarting the
/// app.
pub fn reset_active_spec(world: &mut World) {
    let Some(spec) = world.get_resource::<ActiveSpec>().map(|s| s.0.clone()) else {
        return;
    };
    let doomed: Vec<Entity> = world
        .query_filtered::<Entity, Or<(
            With<crate::sim::ParticleSystem>,
            With<crate::sim::Emitter>,
            With<crate::effects::SpecEntity>,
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
    if let Some(mut forces) = world.get_resource_mut::<crate::rules::forces::ForceRules>() {
        forces.clear();
    }
    if let Some(mut spawns) = world.get_resource_mut::<crate::rules::spawns::SpawnRules>() {
        spawns.clear();
    }
    crate::stats::reset_run_counters(world);
    spec.spawn_in(world);
}
