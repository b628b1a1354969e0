//! Finding particle–collider contacts through the grid, and what they do.

use std::sync::Arc;

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;

use super::rule::{ColliderOutcome, ColliderRule, ColliderRules};
use super::shape::{IpsCollider, Placed};
use crate::config::DetectionMethod;
use crate::detect::ParticleGrid;
use crate::rules::buffer::{ReactionBuffer, RuleId};
use crate::schedule::IpsTick;
use crate::sim::{ParticlePool, ParticleSystemRegistry};

/// A particle touched a collider of a rule that notifies: sent in `Interact` of the tick, read
/// with `MessageReader<IpsColliderHit>`. One message per particle–collider contact.
#[derive(Message, Debug, Clone, PartialEq)]
pub struct IpsColliderHit {
    /// The collider rule's name (shared, cheap to clone).
    pub rule: Arc<str>,
    /// The collider's entity.
    pub collider: Entity,
    /// The particle's system entity.
    pub system: Entity,
    /// The particle's position.
    pub position: Vec2,
    /// The simulation tick.
    pub tick: u64,
}

/// The observer form of [`IpsColliderHit`], triggered on the collider's entity (the roof hears
/// the rain).
#[derive(EntityEvent, Debug, Clone, PartialEq)]
pub struct IpsColliderHitEvent {
    /// The collider's entity.
    pub entity: Entity,
    /// The contact.
    pub hit: IpsColliderHit,
}

/// A particle's new motion after a bounce or a stop, applied at the start of `Apply`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Move {
    pub system: usize,
    pub index: u32,
    pub position: Vec2,
    pub velocity: Vec2,
}

/// Particle–collider contacts: counted here (owned by the collider rules, read by the stats),
/// with the motion changes they cause.
#[derive(Resource, Debug, Default)]
pub struct ColliderContacts {
    last: u64,
    total: u64,
    pub(crate) moves: Vec<Move>,
}

impl ColliderContacts {
    /// Particle–collider contacts in the last tick, over all collider rules.
    pub fn last(&self) -> u64 {
        self.last
    }

    /// Contacts since start.
    pub fn total(&self) -> u64 {
        self.total
    }
}

/// Scratch kept between ticks: the placed colliders and, per rule, the cells they reach.
#[derive(Default)]
pub(crate) struct ColliderScratch {
    placed: Vec<(Entity, Placed)>,
    mine: Vec<usize>,
    start: Vec<u32>,
    fill: Vec<u32>,
    list: Vec<u32>,
    names: Vec<Arc<str>>,
    warned: Vec<bool>,
}

/// What the collider rules read.
#[derive(SystemParam)]
pub(crate) struct ColliderWorld<'w, 's> {
    method: Res<'w, DetectionMethod>,
    tick: Res<'w, IpsTick>,
    registry: Res<'w, ParticleSystemRegistry>,
    grid: Res<'w, ParticleGrid>,
    rules: Res<'w, ColliderRules>,
    colliders: Query<'w, 's, (Entity, &'static IpsCollider, &'static GlobalTransform)>,
    pools: Query<'w, 's, &'static ParticlePool>,
}

/// `Interact` ([`RuleSystems`](crate::schedule::RuleSystems)): every collider rule's contacts.
pub(crate) fn run_collider_rules(
    w: ColliderWorld,
    mut buffer: ResMut<ReactionBuffer>,
    mut contacts: ResMut<ColliderContacts>,
    mut scratch: Local<ColliderScratch>,
    mut hits: MessageWriter<IpsColliderHit>,
    mut commands: Commands,
) {
    contacts.last = 0;
    contacts.moves.clear();
    if !w.rules.rules().iter().any(|r| r.enabled) {
        return;
    }
    // Under `independent` no grid is built: each particle is tested against every collider of
    // the rule (colliders are few), in the order the grid's cell lists hold them, so the
    // contacts and what they do are the same as through the grid.
    let gridded = *w.method != DetectionMethod::Independent && w.grid.systems() == w.registry.len();
    let s = &mut *scratch;
    place_colliders(s, &w);
    let mut tell = |hit: IpsColliderHit| {
        commands.trigger(IpsColliderHitEvent {
            entity: hit.collider,
            hit: hit.clone(),
        });
        hits.write(hit);
    };
    for (k, rule) in w.rules.rules().iter().enumerate() {
        let Some((subject, pool, into)) = rule_target(&w, s, k, rule) else {
            continue;
        };
        let rid = buffer.rule(&rule.name);
        if !select_colliders(&w, s, rule) {
            continue;
        }
        if gridded {
            cells_of_colliders(s, &w.grid, subject);
        } else {
            every_collider(s);
        }
        let keys = gridded.then(|| w.grid.keys(subject));
        let run = Run {
            rule,
            rid,
            subject,
            system: w.registry.entity(subject),
            tick: w.tick.0,
            name: &s.names[k],
            into,
        };
        let moves = &mut contacts.moves;
        let n = scan(&run, pool, keys, s, &mut buffer, moves, &mut tell);
        contacts.last += n;
    }
    contacts.total += contacts.last;
}

/// The colliders in the world, placed and in entity order, and the rules' shared names.
fn place_colliders(s: &mut ColliderScratch, w: &ColliderWorld) {
    s.placed.clear();
    for (e, c, t) in &w.colliders {
        if let Some(p) = Placed::new(c.shape, t) {
            s.placed.push((e, p));
        }
    }
    s.placed.sort_unstable_by_key(|(e, _)| *e);
    if s.names.len() != w.rules.rules().len() {
        s.names = w
            .rules
            .rules()
            .iter()
            .map(|r| Arc::from(r.name.as_str()))
            .collect();
    }
}

/// Rule `k`'s subject system, its pool and the system it turns particles into; `None` when the
/// rule is off or names a system that is not there (warned once).
fn rule_target<'w>(
    w: &'w ColliderWorld,
    s: &mut ColliderScratch,
    k: usize,
    rule: &ColliderRule,
) -> Option<(usize, &'w ParticlePool, Option<usize>)> {
    if !rule.enabled {
        return None;
    }
    let subject = w.registry.index_of(&rule.subject)?;
    let pool = w.pools.get(w.registry.entity(subject)).ok()?;
    if *s.names[k] != *rule.name {
        s.names[k] = Arc::from(rule.name.as_str());
    }
    let into = match &rule.outcome {
        ColliderOutcome::TurnInto(name) => match w.registry.index_of(name) {
            Some(i) => Some(i),
            None => {
                warn_once(s, k, rule, name);
                return None;
            }
        },
        _ => None,
    };
    Some((subject, pool, into))
}

/// The placed colliders of `rule`'s group, into `s.mine`; false when there are none.
fn select_colliders(w: &ColliderWorld, s: &mut ColliderScratch, rule: &ColliderRule) -> bool {
    let group = |e: Entity| {
        w.colliders
            .get(e)
            .is_ok_and(|(_, c, _)| c.group == rule.group.as_str())
    };
    s.mine.clear();
    s.mine
        .extend((0..s.placed.len()).filter(|&i| group(s.placed[i].0)));
    !s.mine.is_empty()
}

/// For the colliders `s.mine`, the cells of `grid` each can touch a particle of `system` in:
/// its box widened by the system's largest radius (clamped to the grid like the particles'
/// cells, so a particle outside the bounds still meets a collider there). Into `s.start` and
/// `s.list` (cell `c`'s colliders are `list[start[c]..start[c + 1]]`).
fn cells_of_colliders(s: &mut ColliderScratch, grid: &ParticleGrid, system: usize) {
    let reach = 0.5 * grid.max_size(system) * (1.0 + 1e-5) + 1e-7;
    let cells = grid.cells();
    let cols = grid.cols() as usize;
    s.start.clear();
    s.start.resize(cells + 1, 0);
    let range = |p: &Placed| {
        let b = p.aabb();
        let (lo, hi) = (grid.cell_xy(b.min - reach), grid.cell_xy(b.max + reach));
        (lo.y..=hi.y).flat_map(move |y| (lo.x..=hi.x).map(move |x| y as usize * cols + x as usize))
    };
    for &m in &s.mine {
        for c in range(&s.placed[m].1) {
            s.start[c + 1] += 1;
        }
    }
    for c in 0..cells {
        s.start[c + 1] += s.start[c];
    }
    s.list.clear();
    s.list.resize(s.start[cells] as usize, 0);
    // The scatter's cursors, in a buffer kept between ticks.
    s.fill.clear();
    s.fill.extend_from_slice(&s.start);
    for &m in &s.mine {
        for c in range(&s.placed[m].1) {
            s.list[s.fill[c] as usize] = m as u32;
            s.fill[c] += 1;
        }
    }
}

/// The colliders `s.mine` as one list that every particle reads (no grid).
fn every_collider(s: &mut ColliderScratch) {
    s.list.clear();
    s.list.extend(s.mine.iter().map(|&m| m as u32));
}

/// One collider rule's run.
struct Run<'a> {
    rule: &'a ColliderRule,
    rid: RuleId,
    subject: usize,
    system: Entity,
    tick: u64,
    name: &'a Arc<str>,
    /// The registry index of the system a transformation makes.
    into: Option<usize>,
}

/// Tests every particle of `pool` against the colliders of its cell (by the grid's `keys`), or
/// against every collider of the rule without a grid; returns the contacts.
fn scan(
    run: &Run,
    pool: &ParticlePool,
    keys: Option<&[u32]>,
    s: &ColliderScratch,
    buffer: &mut ReactionBuffer,
    moves: &mut Vec<Move>,
    tell: &mut impl FnMut(IpsColliderHit),
) -> u64 {
    let (pos, size, vel) = (pool.positions(), pool.sizes(), pool.velocities());
    if keys.is_some_and(|k| k.len() != pos.len()) {
        return 0;
    }
    let near_of = |i: usize| match keys {
        Some(keys) => {
            let cell = keys[i] as usize;
            &s.list[s.start[cell] as usize..s.start[cell + 1] as usize]
        }
        None => &s.list[..],
    };
    let mut found = 0;
    for i in 0..pos.len() {
        let near = near_of(i);
        let (p, r) = (pos[i], 0.5 * size[i]);
        let mut first = None;
        for &m in near {
            let (entity, placed) = &s.placed[m as usize];
            if !placed.touches(p, r) {
                continue;
            }
            found += 1;
            first.get_or_insert(placed);
            if run.rule.notify {
                tell(IpsColliderHit {
                    rule: run.name.clone(),
                    collider: *entity,
                    system: run.system,
                    position: p,
                    tick: run.tick,
                });
            }
        }
        if let Some(placed) = first {
            react(run, i as u32, (p, r, vel[i]), placed, buffer, moves);
        }
    }
    found
}

/// What particle `i` (at `p`, radius `r`, velocity `v`) does on touching `placed`.
fn react(
    run: &Run,
    i: u32,
    (p, r, v): (Vec2, f32, Vec2),
    placed: &Placed,
    buffer: &mut ReactionBuffer,
    moves: &mut Vec<Move>,
) {
    let (system, rid) = (run.subject, run.rid);
    let motion = |position, velocity| Move {
        system,
        index: i,
        position,
        velocity,
    };
    match &run.rule.outcome {
        ColliderOutcome::Detect => buffer.detected(rid),
        ColliderOutcome::Die => buffer.kill(system, i, rid),
        ColliderOutcome::TurnInto(_) => match run.into {
            Some(into) => buffer.turn_into(system, i, into, rid),
            None => buffer.kill(system, i, rid),
        },
        ColliderOutcome::LoseLife { seconds } => buffer.lose_life(system, i, *seconds, None, rid),
        ColliderOutcome::Bounce { restitution } => {
            let t = placed.touch(p, r, v);
            let vn = v.dot(t.normal);
            let v2 = if vn < 0.0 {
                v - (1.0 + restitution) * vn * t.normal
            } else {
                v
            };
            moves.push(motion(p + t.normal * t.depth.max(0.0), v2));
            buffer.detected(rid);
        }
        ColliderOutcome::Stop => {
            let t = placed.touch(p, r, v);
            moves.push(motion(p + t.normal * t.depth.max(0.0), Vec2::ZERO));
            buffer.detected(rid);
        }
    }
}

/// Logs once that collider rule `k` turns particles into a system that does not exist (the
/// rule is skipped until it does).
fn warn_once(s: &mut ColliderScratch, k: usize, rule: &ColliderRule, name: &str) {
    s.warned.resize(s.warned.len().max(k + 1), false);
    if !s.warned[k] {
        s.warned[k] = true;
        let e = crate::error::IpsError::UnknownSystem {
            context: format!("collider rule '{}'", rule.name),
            name: name.to_string(),
        };
        error!("{e} (the rule is skipped)");
    }
}

/// `Apply`, before the reactions: the bounces and stops of this tick.
pub(crate) fn apply_collider_moves(
    registry: Res<ParticleSystemRegistry>,
    mut contacts: ResMut<ColliderContacts>,
    mut pools: Query<&mut ParticlePool>,
) {
    for m in contacts.moves.drain(..) {
        let Some(e) = registry.entries().get(m.system).map(|e| e.entity) else {
            continue;
        };
        let Ok(mut pool) = pools.get_mut(e) else {
            continue;
        };
        let i = m.index as usize;
        if i < pool.len() {
            pool.positions_mut()[i] = m.position;
            pool.velocities_mut()[i] = m.velocity;
        }
    }
}
