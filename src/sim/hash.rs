//! A hash of the whole simulation state, for determinism checks in tests and the runner.

use core::hash::Hasher;

use bevy::platform::hash::FixedHasher;
use bevy::prelude::*;
use core::hash::BuildHasher;

use super::pool::ParticlePool;
use super::registry::ParticleSystemRegistry;
use crate::schedule::IpsTick;

/// Hashes the tick and every pool's exact bits (positions, velocities, sizes, lives, colours,
/// counters) in registry order. Equal hashes mean bit-identical state (barring collisions of a
/// 64-bit hash).
pub fn state_hash(world: &mut World) -> u64 {
    let mut hasher = FixedHasher.build_hasher();
    let tick = world.get_resource::<IpsTick>().map_or(0, |t| t.0);
    hasher.write_u64(tick);
    let entities: Vec<(Entity, String)> = world
        .get_resource::<ParticleSystemRegistry>()
        .map(|r| {
            r.entries()
                .iter()
                .map(|e| (e.entity, e.name.clone()))
                .collect()
        })
        .unwrap_or_default();
    for (entity, name) in entities {
        hasher.write(name.as_bytes());
        if let Some(pool) = world.get::<ParticlePool>(entity) {
            pool.hash_into(&mut hasher);
        }
    }
    // Nothing when there are no fields: an app without them hashes as before they existed.
    if let Some(fields) = world.get_resource::<crate::fields::Fields>() {
        fields.hash_into(&mut hasher);
    }
    hasher.finish()
}

/// [`state_hash`] as a 16-digit hex string, as the runner prints it.
pub fn state_hash_hex(world: &mut World) -> String {
    format!("{:016x}", state_hash(world))
}
