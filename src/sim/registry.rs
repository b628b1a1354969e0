//! [`SystemRegistry`]: the particle systems in a stable order, with a dense index each.

use bevy::prelude::*;

use super::system::ParticleSystem;
use crate::error::IpsError;

/// One registered particle system.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RegistryEntry {
    /// The system's entity.
    pub entity: Entity,
    /// Its name.
    pub name: String,
    /// Its draw order.
    pub draw_order: i32,
}

/// Every particle system, sorted by (draw order, name, entity), each with a dense index `0..len()`
/// that the grid, the rules and the statistics use. Rebuilt at the start of `Emit` whenever a
/// [`ParticleSystem`] is added, changed or removed.
#[derive(Resource, Debug, Default, Clone)]
pub struct SystemRegistry {
    entries: Vec<RegistryEntry>,
    generation: u64,
    duplicates: Vec<String>,
}

impl SystemRegistry {
    /// Number of systems.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether there is no system.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The systems in index order.
    pub fn entries(&self) -> &[RegistryEntry] {
        &self.entries
    }

    /// The entity of system `index`.
    pub fn entity(&self, index: usize) -> Entity {
        self.entries[index].entity
    }

    /// The index of the system called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.entries.iter().position(|e| e.name == name)
    }

    /// The index of the system called `name`, or an [`IpsError`] naming `context`.
    pub fn resolve(&self, name: &str, context: &str) -> Result<usize, IpsError> {
        if self.duplicates.iter().any(|d| d == name) {
            return Err(IpsError::DuplicateSystem { name: name.into() });
        }
        self.index_of(name).ok_or_else(|| IpsError::UnknownSystem {
            context: context.into(),
            name: name.into(),
        })
    }

    /// The index of the system on `entity`.
    pub fn index_of_entity(&self, entity: Entity) -> Option<usize> {
        self.entries.iter().position(|e| e.entity == entity)
    }

    /// Increases every time the set or order of systems changes; rules re-resolve their names
    /// when it does.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Names shared by more than one system (an error: rules naming them are refused).
    pub fn duplicates(&self) -> &[String] {
        &self.duplicates
    }
}

/// Rebuilds the registry when systems come, go or change.
pub(crate) fn update_registry(
    changed: Query<(), Changed<ParticleSystem>>,
    mut removed: RemovedComponents<ParticleSystem>,
    all: Query<(Entity, &ParticleSystem)>,
    mut registry: ResMut<SystemRegistry>,
) {
    let removed_any = removed.read().count() > 0;
    if changed.is_empty() && !removed_any {
        return;
    }
    let mut entries: Vec<RegistryEntry> = all
        .iter()
        .map(|(entity, s)| RegistryEntry {
            entity,
            name: s.name.to_string(),
            draw_order: s.draw_order,
        })
        .collect();
    entries
        .sort_by(|a, b| (a.draw_order, &a.name, a.entity).cmp(&(b.draw_order, &b.name, b.entity)));
    let mut duplicates = Vec::new();
    for w in entries.windows(2) {
        if w[0].name == w[1].name && !duplicates.contains(&w[0].name) {
            duplicates.push(w[0].name.clone());
        }
    }
    for name in &duplicates {
        error!("{}", IpsError::DuplicateSystem { name: name.clone() });
    }
    if entries != registry.entries || duplicates != registry.duplicates {
        registry.entries = entries;
        registry.duplicates = duplicates;
        registry.generation += 1;
    }
}
