//! [`IpsEffect`]: an effect asset put in the world, the [`PartOfEffect`] relationship that ties
//! its systems, emitters and colliders to it, and the systems that spawn, reload and remove it.

use bevy::asset::AssetLoadFailedEvent;
use bevy::prelude::*;

use super::apply::{apply_spec, remove_effect_rules};
use super::asset::IpsEffectAsset;
use crate::effects::EffectSpec;
use crate::effects::effect_to_ron;

/// Spawns the effect in `0` on this entity: its particle systems, emitters, rules, colliders
/// and collider rules, once the asset has loaded. The emitters and colliders are children of the
/// entity, so its `Transform` moves them. Despawning the entity removes everything it spawned.
///
/// When the asset changes (a hot reload, or [`Assets::insert`]) the effect changes in place:
/// systems are matched by name, so live particles stay; what the file changed is written, what
/// it did not is left as the game or the panel set it (see [`IpsEffect::revert`]).
///
/// Several effects can run at once. System names are global: a rule of one effect can name a
/// system of another (listed in its file's `uses`), and two effects must not both define a
/// system of the same name.
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(Component)]
#[require(Transform, EffectState)]
pub struct IpsEffect {
    /// The effect file.
    pub handle: Handle<IpsEffectAsset>,
    /// Whether the effect also sets the world: [`IpsConfig::bounds`](crate::IpsConfig::bounds)
    /// and, if the file has one, the cell size (for an app whose whole world is one effect).
    pub world: bool,
}

impl IpsEffect {
    /// The effect in `handle`, leaving the world settings to the game.
    pub fn new(handle: Handle<IpsEffectAsset>) -> Self {
        Self {
            handle,
            world: false,
        }
    }

    /// The effect also sets the world's bounds and cell ([`world`](Self::world)).
    pub fn with_world(mut self) -> Self {
        self.world = true;
        self
    }

    /// Writes every setting of the effect's asset again on the next update, undoing live edits
    /// (the panel's Revert).
    pub fn revert(world: &mut World, effect: Entity) {
        if let Some(mut state) = world.get_mut::<EffectState>(effect) {
            state.pending = Pending::Revert;
        }
    }
}

/// Ties a particle system, an emitter or a collider to the [`IpsEffect`] that spawned it.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq)]
#[relationship(relationship_target = EffectParts)]
pub struct PartOfEffect(pub Entity);

/// What an [`IpsEffect`] spawned (kept by Bevy from [`PartOfEffect`]); despawned with it.
#[derive(Component, Debug, Default)]
#[relationship_target(relationship = PartOfEffect, linked_spawn)]
pub struct EffectParts(Vec<Entity>);

impl EffectParts {
    /// The entities.
    pub fn entities(&self) -> &[Entity] {
        &self.0
    }
}

/// What an effect entity must do next.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) enum Pending {
    /// Spawn its parts when the asset is there.
    #[default]
    Spawn,
    /// Nothing.
    None,
    /// The asset changed: write what changed.
    Reload,
    /// Write every setting.
    Revert,
}

/// The version of the asset an effect entity runs, and what it must do next.
#[derive(Component, Debug, Clone, Default)]
pub struct EffectState {
    pub(crate) pending: Pending,
    /// The effect last applied (what a reload compares against).
    pub(crate) applied: Option<EffectSpec>,
    /// Counts the times the running effect became its file whole: loaded, reverted or saved.
    pub(crate) baseline: u64,
}

impl EffectState {
    /// The effect's spec as last applied (`None` until its asset has loaded).
    pub fn applied(&self) -> Option<&EffectSpec> {
        self.applied.as_ref()
    }

    /// How many times the running effect became its file whole: it was loaded, reverted or
    /// saved (a reload writes only what the file changed, so it is not counted). A tool that
    /// notes an edit with this number knows whether the file has caught up since.
    pub fn baseline(&self) -> u64 {
        self.baseline
    }
}

/// What happened to effect files: reloads applied, files refused, the last refusal.
#[derive(Resource, Debug, Clone, Default, Reflect)]
#[reflect(Resource)]
pub struct EffectStats {
    /// Reloads applied to running effects (one per effect entity and change).
    pub reloads: u64,
    /// Effect files that failed to load or reload (the running effect kept its last good
    /// version).
    pub failures: u64,
    /// The last failure, as one line naming the file and the place.
    pub last_error: Option<String>,
}

/// Marks the effects whose asset changed, and counts failed loads.
pub(crate) fn note_asset_events(
    mut events: MessageReader<AssetEvent<IpsEffectAsset>>,
    mut failed: MessageReader<AssetLoadFailedEvent<IpsEffectAsset>>,
    mut effects: Query<(&IpsEffect, &mut EffectState)>,
    mut stats: ResMut<EffectStats>,
) {
    for event in events.read() {
        let AssetEvent::Modified { id } = event else {
            continue;
        };
        for (effect, mut state) in &mut effects {
            if effect.handle.id() == *id && state.pending == Pending::None {
                state.pending = Pending::Reload;
            }
        }
    }
    // Bevy may tell one failure more than once in a frame: count each asset once.
    let mut seen: Vec<AssetId<IpsEffectAsset>> = Vec::new();
    for f in failed.read() {
        if seen.contains(&f.id) {
            continue;
        }
        seen.push(f.id);
        let line = refusal_line(&f.error);
        error!("{line} (running effects keep their last good version)");
        stats.failures += 1;
        stats.last_error = Some(line);
    }
}

/// One line for a failed load: the file's own error (the file, the place, the value) when the
/// loader refused it, without the backtrace Bevy's error may carry; Bevy's first line otherwise.
fn refusal_line(error: &bevy::asset::AssetLoadError) -> String {
    if let bevy::asset::AssetLoadError::AssetLoaderError(e) = error
        && let Some(refused) = e.error().downcast_ref::<crate::effects::EffectError>()
    {
        return refused.to_string();
    }
    let text = error.to_string();
    text.lines().next().unwrap_or_default().to_string()
}

/// Spawns, reloads or reverts every effect that needs it and whose asset is loaded.
pub(crate) fn apply_effects(world: &mut World) {
    let mut todo: Vec<(Entity, Pending, bool, Handle<IpsEffectAsset>)> = Vec::new();
    let mut query = world.query::<(Entity, &IpsEffect, &EffectState)>();
    for (entity, effect, state) in query.iter(world) {
        if state.pending != Pending::None {
            todo.push((entity, state.pending, effect.world, effect.handle.clone()));
        }
    }
    for (entity, pending, sets_world, handle) in todo {
        let Some(spec) = world
            .resource::<Assets<IpsEffectAsset>>()
            .get(&handle)
            .map(|a| a.0.clone())
        else {
            continue;
        };
        let previous = match pending {
            Pending::Reload => world
                .get::<EffectState>(entity)
                .and_then(|s| s.applied.clone()),
            _ => None,
        };
        // A reload that changes nothing (the file saved as it was) is not counted.
        let changed = previous
            .as_ref()
            .is_none_or(|p| effect_to_ron(p) != effect_to_ron(&spec));
        let result = apply_spec(world, entity, &spec, previous.as_ref(), sets_world);
        let Some(mut state) = world.get_mut::<EffectState>(entity) else {
            continue;
        };
        state.pending = Pending::None;
        match result {
            Ok(()) => {
                state.applied = Some(spec);
                if pending != Pending::Reload {
                    state.baseline += 1;
                }
                if pending == Pending::Reload && changed {
                    world.resource_mut::<EffectStats>().reloads += 1;
                }
            }
            Err(e) => {
                let line = format!("effect '{}': {e}", spec.name);
                error!("{line} (the effect keeps its last good version)");
                let mut stats = world.resource_mut::<EffectStats>();
                stats.failures += 1;
                stats.last_error = Some(line);
            }
        }
    }
}

/// An effect entity lost its [`IpsEffect`] (or was despawned): its rules go with it.
/// Removing the component from a living entity despawns what it spawned too.
pub(crate) fn on_effect_removed(remove: On<Remove, IpsEffect>, mut commands: Commands) {
    let effect = remove.entity;
    commands.queue(move |world: &mut World| {
        clear_effect(world, effect);
    });
}

/// Despawns what `effect` spawned and removes its rules; it spawns again when its asset is there.
fn clear_effect(world: &mut World, effect: Entity) {
    remove_effect_rules(world, effect);
    let parts = world
        .get::<EffectParts>(effect)
        .map(|p| p.entities().to_vec())
        .unwrap_or_default();
    for e in parts {
        world.despawn(e);
    }
    if let Some(mut state) = world.get_mut::<EffectState>(effect) {
        *state = EffectState::default();
    }
}

/// Starts every effect afresh: despawns what each spawned, clears the run's counters
/// ([`reset_run_counters`](crate::stats::reset_run_counters)) and spawns each again from its
/// asset on the next update (the examples' R key, the panel's reset).
pub fn restart_effects(world: &mut World) {
    let effects: Vec<Entity> = world
        .query_filtered::<Entity, With<IpsEffect>>()
        .iter(world)
        .collect();
    for effect in effects {
        clear_effect(world, effect);
    }
    crate::stats::reset_run_counters(world);
}

/// In an app without an asset server an [`IpsEffect`] cannot load: say so once.
pub fn warn_without_assets(added: Query<(), Added<IpsEffect>>, mut warned: Local<bool>) {
    if !*warned && !added.is_empty() {
        *warned = true;
        warn!(
            "an IpsEffect was spawned in an app without an asset server (AssetPlugin): it will \
             not load; read the file with bevy_ips::effects::parse_effect and spawn the \
             spec instead"
        );
    }
}
