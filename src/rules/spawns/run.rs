//! The spawn rules' pass: which pools log what, and the spawns from the logged events.

use bevy::prelude::*;

use std::sync::Arc;

use super::{IpsSpawned, SpawnOn, SpawnRule, SpawnRules};
use crate::config::IpsConfig;
use crate::math::rng::stream_rng;
use crate::schedule::IpsTick;
use crate::sim::{
    LifeEvent, NO_STRAND, ParticlePool, ParticleSystemRegistry, ParticleTemplate, parent_strand,
};

/// The pass's buffers, kept between ticks (nothing allocated once warm), and the rules it has
/// warned about.
#[derive(Resource, Default)]
pub(crate) struct SpawnScratch {
    /// Per registry index: the events its pool logged since the last tick.
    events: Vec<Vec<LifeEvent>>,
    /// The living particles of a rule that fires while alive, by serial.
    alive: Vec<LifeEvent>,
    /// Per registry index: (deaths, births) logged.
    wants: Vec<(bool, bool)>,
    /// The rules' names for their messages, made again only when a rule's name changes.
    names: Vec<Arc<str>>,
    warned: Vec<String>,
}

impl SpawnScratch {
    /// The name of rule `k` (`name`) as shared text.
    fn name(&mut self, k: usize, name: &str) -> Arc<str> {
        if self.names.len() <= k {
            self.names.resize_with(k + 1, || Arc::from(""));
        }
        if &*self.names[k] != name {
            self.names[k] = Arc::from(name);
        }
        self.names[k].clone()
    }
}

/// The registry indices of a rule's two systems, if both exist.
fn ends(rule: &SpawnRule, registry: &ParticleSystemRegistry) -> Option<(usize, usize)> {
    Some((
        registry.index_of(&rule.from)?,
        registry.index_of(&rule.emit)?,
    ))
}

/// `Emit`, before the emitters: which pools log what (deaths, births) for the enabled rules
/// from now on; a system no rule reads keeps no log.
pub(crate) fn log_for_spawn_rules(
    rules: Res<SpawnRules>,
    registry: Res<ParticleSystemRegistry>,
    mut pools: Query<&mut ParticlePool>,
    mut scratch: ResMut<SpawnScratch>,
) {
    let wants = &mut scratch.wants;
    wants.clear();
    wants.resize(registry.entries().len(), (false, false));
    for rule in rules.rules().iter().filter(|r| r.enabled) {
        let Some(from) = registry.index_of(&rule.from) else {
            continue;
        };
        match rule.on {
            SpawnOn::Death { .. } => wants[from].0 = true,
            SpawnOn::Birth => wants[from].1 = true,
            SpawnOn::Alive => {}
        }
    }
    for (k, &(deaths, births)) in wants.iter().enumerate() {
        if let Ok(mut pool) = pools.get_mut(registry.entity(k)) {
            pool.set_logging(deaths, births);
        }
    }
}

/// `Emit`, after the emitters: the spawns of every enabled rule from the events logged since
/// the last tick.
pub(crate) fn run_spawn_rules(
    rules: Res<SpawnRules>,
    registry: Res<ParticleSystemRegistry>,
    (config, tick): (Res<IpsConfig>, Res<IpsTick>),
    mut pools: Query<(&mut ParticlePool, &ParticleTemplate)>,
    mut scratch: ResMut<SpawnScratch>,
    mut messages: MessageWriter<IpsSpawned>,
) {
    let s = &mut *scratch;
    s.events.resize_with(registry.entries().len(), Vec::new);
    for (k, events) in s.events.iter_mut().enumerate() {
        match pools.get_mut(registry.entity(k)) {
            Ok((mut pool, _)) => pool.take_events(events),
            Err(_) => events.clear(),
        }
        // The same order whatever the pool's order: by kind, then by spawn serial.
        events.sort_unstable_by_key(|e| (e.cause, e.serial));
    }
    for (index, rule) in rules.rules().iter().enumerate().filter(|r| r.1.enabled) {
        let Some((from, to)) = ends(rule, &registry) else {
            warn_once(&mut s.warned, &rule.name);
            continue;
        };
        let rule_name = s.name(index, &rule.name);
        if rule.on == SpawnOn::Alive {
            match pools.get(registry.entity(from)) {
                Ok((pool, _)) => living(pool, &mut s.alive),
                Err(_) => s.alive.clear(),
            }
        }
        let Ok((mut pool, template)) = pools.get_mut(registry.entity(to)) else {
            continue;
        };
        let template = *template;
        let rng = &mut stream_rng(config.seed, name_key(&rule.name), tick.0);
        let fired: &[LifeEvent] = match rule.on {
            SpawnOn::Alive => &s.alive,
            _ => &s.events[from],
        };
        let fired = fired.iter().filter(|e| rule.fires_on(e.cause));
        let (shape, direction) = (rule.shape, rule.direction);
        for event in fired {
            let before = pool.counters().spawned;
            pool.spawn_in_strand(parent_strand(from, event.serial));
            let mut k = 0;
            pool.spawn_batch(rule.count as usize, || {
                let offset = shape.offset(k, rng);
                k += 1;
                let mut p = template.sample(event.position + offset, rng);
                p.velocity = direction.velocity(p.velocity, offset);
                if rule.inherit_velocity != 0.0 {
                    p.velocity += event.velocity * rule.inherit_velocity;
                }
                if rule.inherit_color {
                    p.color = event.color;
                }
                p
            });
            messages.write(IpsSpawned {
                rule_name: rule_name.clone(),
                from: registry.entity(from),
                into: registry.entity(to),
                position: event.position,
                spawned: (pool.counters().spawned - before) as u32,
                tick: tick.0,
            });
        }
        pool.spawn_in_strand(NO_STRAND);
    }
}

/// Every living particle of `pool` as an event (no cause), by serial.
fn living(pool: &ParticlePool, out: &mut Vec<LifeEvent>) {
    out.clear();
    out.extend((0..pool.len()).map(|i| LifeEvent {
        serial: pool.ids()[i],
        position: pool.positions()[i],
        velocity: pool.velocities()[i],
        color: pool.colors()[i],
        cause: None,
    }));
    let next = pool.next_id();
    out.sort_unstable_by_key(|e| e.serial.wrapping_sub(next));
}

fn warn_once(warned: &mut Vec<String>, name: &str) {
    if !warned.iter().any(|w| w == name) {
        warn!("spawn rule '{name}' is skipped: a system it names is missing");
        warned.push(name.to_string());
    }
}

/// A stable 64-bit key of a rule's name (its random stream).
fn name_key(name: &str) -> u64 {
    use core::hash::BuildHasher;
    bevy::platform::hash::FixedHasher.hash_one(name) ^ 0x5350_4157_4e00_0000
}
