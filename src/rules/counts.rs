//! [`ReactionCounts`]: what the rules did, owned by the rules and read by the statistics.

use bevy::prelude::*;

use crate::sim::ParticleSystemRegistry;

/// Reactions of one rule.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RuleStats {
    /// The rule's name.
    pub name: String,
    /// Reactions in the last tick.
    pub last: u64,
    /// Reactions since start.
    pub total: u64,
}

/// Particles of one system turned into another.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TransformStats {
    /// The system they came from.
    pub from: String,
    /// The system they turned into.
    pub to: String,
    /// How many since start.
    pub total: u64,
}

/// Reactions per rule name and transformations per pair of systems, updated at the end of
/// [`ApplySystems::Reactions`](crate::schedule::ApplySystems::Reactions).
#[derive(Resource, Debug, Clone, Default)]
pub struct ReactionCounts {
    /// Per rule name, in the order the names first reacted. Variants of one rule (exact and
    /// probabilistic) share a name and a line.
    pub reactions: Vec<RuleStats>,
    /// Per (from, to) pair, in the order they first happened.
    pub transforms: Vec<TransformStats>,
    /// Writes to the [`ReactionBuffer`](super::ReactionBuffer) refused since start: a system or
    /// a target past the registry, or a rule id never registered (the first is logged).
    pub refused: u64,
}

impl ReactionCounts {
    /// Adds one tick: `applied[i]` reactions of the rule called `names[i]`, and one
    /// transformation per `(from, to)` registry index pair.
    pub(crate) fn record(
        &mut self,
        names: &[String],
        applied: &[u64],
        transforms: &[(usize, usize)],
        registry: &ParticleSystemRegistry,
    ) {
        for r in &mut self.reactions {
            r.last = 0;
        }
        for (name, n) in names.iter().zip(applied) {
            let k = match self.reactions.iter().position(|r| &r.name == name) {
                Some(k) => k,
                None => {
                    self.reactions.push(RuleStats {
                        name: name.clone(),
                        ..default()
                    });
                    self.reactions.len() - 1
                }
            };
            self.reactions[k].last += n;
            self.reactions[k].total += n;
        }
        for &(from, to) in transforms {
            let (from, to) = (&registry.entries()[from].name, &registry.entries()[to].name);
            match self
                .transforms
                .iter_mut()
                .find(|t| &t.from == from && &t.to == to)
            {
                Some(t) => t.total += 1,
                None => self.transforms.push(TransformStats {
                    from: from.clone(),
                    to: to.clone(),
                    total: 1,
                }),
            }
        }
    }
}

/// Bytes held by the rules' scratch, which grows with particles and contacts: matching, claims,
/// draws, probability fields (written in `Interact`), the reaction buffer and the application's
/// scratch (written in `Apply`). Summed when the memory report asks, never during a tick.
pub(crate) fn scratch_bytes(world: &World) -> usize {
    let interact = world
        .get_resource::<super::builtin::RuleScratch>()
        .map_or(0, |s| s.bytes());
    let apply = world
        .get_resource::<super::apply::ApplyScratch>()
        .map_or(0, |s| s.bytes());
    let buffer = world
        .get_resource::<super::ReactionBuffer>()
        .map_or(0, |b| {
            core::mem::size_of::<super::Reaction>() * b.reactions.capacity()
                + core::mem::size_of::<super::FreeSpawn>() * b.spawns.capacity()
        });
    let forces = world
        .get_resource::<super::forces::ForceScratch>()
        .map_or(0, |s| s.bytes());
    interact + apply + buffer + forces
}
