//! [`ParticleSystemRegistry`]: the particle systems in a stable order, with a dense index each.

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
pub struct ParticleSystemRegistry {
    entries: Vec<RegistryEntry>,
    generation: u64,
    duplicates: Vec<String>,
}

impl ParticleSystemRegistry {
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

/// The names more than one entry has, in name order, whatever their draw orders.
fn duplicate_names(entries: &[RegistryEntry]) -> Vec<String> {
    let mut names: Vec<&str> = entries.iter().map(|e| e.name.as_str()).collect();
    names.sort_unstable();
    let mut duplicates: Vec<String> = Vec::new();
    for w in names.windows(2) {
        if w[0] == w[1] && duplicates.last().is_none_or(|d| d != w[0]) {
            duplicates.push(w[0].to_string());
        }
    }
    duplicates
}

/// Rebuilds the registry when systems come, go or change. A system that went is seen by the
/// count, not by `RemovedComponents`: those are cleared at the end of every frame, and a frame
/// with no simulation tick (a paused or slow clock) would lose them.
pub(crate) fn update_registry(
    changed: Query<(), Changed<ParticleSystem>>,
    all: Query<(Entity, &ParticleSystem)>,
    mut registry: ResMut<ParticleSystemRegistry>,
) {
    if changed.is_empty() && all.iter().len() == registry.entries.len() {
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
    let duplicates = duplicate_names(&entries);
    for name in &duplicates {
        error!("{}", IpsError::DuplicateSystem { name: name.clone() });
    }
    if entries != registry.entries || duplicates != registry.duplicates {
        registry.entries = entries;
        registry.duplicates = duplicates;
        registry.generation += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duplicates_are_found_whatever_the_draw_orders() {
        let entry = |name: &str, draw_order: i32| RegistryEntry {
            entity: Entity::PLACEHOLDER,
            name: name.into(),
            draw_order,
        };
        // Sorted by draw order, the two "fire"s are not neighbours.
        let entries = [entry("fire", 0), entry("rain", 1), entry("fire", 2)];
        assert_eq!(duplicate_names(&entries), ["fire"]);
        let entries = [entry("a", 0), entry("b", 0), entry("a", 3), entry("a", 4)];
        assert_eq!(duplicate_names(&entries), ["a"], "each name once");
        assert!(duplicate_names(&[entry("a", 0), entry("b", 0)]).is_empty());
    }
}
