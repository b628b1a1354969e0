//! [`IpsStats`]: particle accounting per system and time per [`IpsSystems`] set, also published
//! through Bevy's diagnostics.

use bevy::diagnostic::{
    Diagnostic, DiagnosticMeasurement, DiagnosticPath, DiagnosticsStore, RegisterDiagnostic,
};
use bevy::ecs::schedule::InternedScheduleLabel;
use bevy::platform::time::Instant;
use bevy::prelude::*;

use crate::detect::ContactSet;
use crate::detect::ParticleGrid;
use crate::rules::ReactionCounts;
use crate::rules::colliders::ColliderContacts;
pub use crate::rules::{RuleStats, TransformStats};
use crate::schedule::{
    ApplySystems, IpsSystems, IpsTick, TickBudget, TickGate, TickSystems, tick_admitted,
};
use crate::sim::{DeathCause, ParticlePool, ParticleSystemRegistry, PoolCounters};

/// Accounting of one particle system.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParticleSystemStats {
    /// The system's name.
    pub name: String,
    /// Live particles.
    pub alive: usize,
    /// The pool's capacity.
    pub capacity: usize,
    /// Spawned, died by cause, dropped, rejected.
    pub counters: PoolCounters,
}

impl ParticleSystemStats {
    /// Deaths of one cause.
    pub fn died(&self, cause: DeathCause) -> u64 {
        self.counters.died_of(cause)
    }

    /// Whether `spawned == alive + died` holds.
    pub fn is_balanced(&self) -> bool {
        self.counters.spawned == self.alive as u64 + self.counters.died_total()
    }
}

/// Accounting and timing of the last tick. Updated at the end of `Apply`.
#[derive(Resource, Debug, Clone, Default)]
pub struct IpsStats {
    /// Ticks completed.
    pub tick: u64,
    /// Per system, in [`ParticleSystemRegistry`] order.
    pub systems: Vec<ParticleSystemStats>,
    /// Milliseconds spent in each [`IpsSystems`] set in the last tick, in [`IpsSystems::ALL`]
    /// order.
    pub set_ms: [f64; 6],
    /// Distinct contacting pairs found in the last tick (exact methods).
    pub contacts: u64,
    /// Contacting pairs found since start.
    pub total_contacts: u64,
    /// Per rule name: reactions in the last tick and since start.
    pub reactions: Vec<RuleStats>,
    /// Transformations of particles from one system into another since start.
    pub transforms: Vec<TransformStats>,
    /// Particle–collider contacts in the last tick and since start
    /// ([`ColliderContacts`]).
    pub collider_hits: (u64, u64),
    /// Ticks skipped since start because a frame owed more than
    /// [`IpsConfig::max_ticks_per_frame`](crate::IpsConfig::max_ticks_per_frame) (as of the last
    /// tick run; [`TickBudget`] has the live count).
    pub skipped_ticks: u64,
    /// The simulated seconds those ticks would have covered.
    pub skipped_seconds: f64,
    /// Contacts found since start but not listed, past
    /// [`IpsConfig::max_listed_contacts`](crate::IpsConfig::max_listed_contacts).
    pub unlisted_contacts: u64,
    /// Reaction buffer writes refused since start
    /// ([`ReactionCounts::refused`](crate::rules::ReactionCounts::refused)).
    pub refused_reactions: u64,
}

impl IpsStats {
    /// The statistics of the system called `name`.
    pub fn system(&self, name: &str) -> Option<&ParticleSystemStats> {
        self.systems.iter().find(|s| s.name == name)
    }

    /// Live particles over all systems.
    pub fn alive(&self) -> usize {
        self.systems.iter().map(|s| s.alive).sum()
    }

    /// Whether every system balances.
    pub fn is_balanced(&self) -> bool {
        self.systems.iter().all(ParticleSystemStats::is_balanced)
    }

    /// Reactions of the rule called `name` since start.
    pub fn reactions_of(&self, name: &str) -> u64 {
        self.reactions
            .iter()
            .find(|r| r.name == name)
            .map_or(0, |r| r.total)
    }

    /// Transformations from `from` into `to` since start.
    pub fn transforms_of(&self, from: &str, to: &str) -> u64 {
        self.transforms
            .iter()
            .find(|t| t.from == from && t.to == to)
            .map_or(0, |t| t.total)
    }

    /// Milliseconds of one set in the last tick.
    pub fn set_ms(&self, set: IpsSystems) -> f64 {
        self.set_ms[set as usize]
    }

    /// Milliseconds of the last tick, every set together.
    pub fn tick_ms(&self) -> f64 {
        self.set_ms.iter().sum()
    }
}

/// Diagnostic paths published by the plugin. Per system also `ips/<name>/alive`, `spawned`,
/// `died`, `died/<cause>` and `dropped`; per rule `ips/rule/<name>` (reactions in the last tick).
pub mod paths {
    use bevy::diagnostic::DiagnosticPath;

    /// Live particles over all systems.
    pub const ALIVE: DiagnosticPath = DiagnosticPath::const_new("ips/alive");
    /// Contacts found in the last tick.
    pub const CONTACTS: DiagnosticPath = DiagnosticPath::const_new("ips/contacts");
    /// Milliseconds per set, in [`IpsSystems::ALL`](crate::IpsSystems::ALL) order.
    pub const SET_MS: [DiagnosticPath; 6] = [
        DiagnosticPath::const_new("ips/ms/emit"),
        DiagnosticPath::const_new("ips/ms/integrate"),
        DiagnosticPath::const_new("ips/ms/forces"),
        DiagnosticPath::const_new("ips/ms/build_grid"),
        DiagnosticPath::const_new("ips/ms/interact"),
        DiagnosticPath::const_new("ips/ms/apply"),
    ];
}

/// The per-set clock: `stamps[k]` is when set `k` began; `stamps[6]` when the tick ended.
#[derive(Resource, Debug, Default)]
struct SetClock {
    stamps: [Option<Instant>; 7],
}

fn stamp<const K: usize>(mut clock: ResMut<SetClock>) {
    clock.stamps[K] = Some(Instant::now());
}

/// The diagnostic paths of one system, built once per name (not every tick).
struct SystemPaths {
    name: String,
    alive: DiagnosticPath,
    spawned: DiagnosticPath,
    died: DiagnosticPath,
    dropped: DiagnosticPath,
    died_of: [DiagnosticPath; 5],
}

impl SystemPaths {
    fn new(name: &str) -> Self {
        let path = |what: &str| DiagnosticPath::new(format!("ips/{name}/{what}"));
        Self {
            name: name.to_string(),
            alive: path("alive"),
            spawned: path("spawned"),
            died: path("died"),
            dropped: path("dropped"),
            died_of: DeathCause::ALL.map(|c| path(&format!("died/{}", c.name()))),
        }
    }
}

/// The per-system and per-rule paths, kept between ticks and rebuilt only for a name that
/// changed.
#[derive(Default)]
struct PathCache {
    systems: Vec<SystemPaths>,
    rules: Vec<(String, DiagnosticPath)>,
}

impl PathCache {
    fn sync(&mut self, stats: &IpsStats) {
        self.systems.truncate(stats.systems.len());
        for (k, s) in stats.systems.iter().enumerate() {
            match self.systems.get(k) {
                Some(p) if p.name == s.name => {}
                Some(_) => self.systems[k] = SystemPaths::new(&s.name),
                None => self.systems.push(SystemPaths::new(&s.name)),
            }
        }
        self.rules.truncate(stats.reactions.len());
        for (k, r) in stats.reactions.iter().enumerate() {
            let path = || {
                (
                    r.name.clone(),
                    DiagnosticPath::new(format!("ips/rule/{}", r.name)),
                )
            };
            match self.rules.get(k) {
                Some((name, _)) if *name == r.name => {}
                Some(_) => self.rules[k] = path(),
                None => self.rules.push(path()),
            }
        }
    }
}

/// After the tick advanced: records the set times and publishes the diagnostics.
fn finish_tick(
    mut clock: ResMut<SetClock>,
    mut stats: ResMut<IpsStats>,
    tick: Res<IpsTick>,
    store: Option<ResMut<DiagnosticsStore>>,
    mut cache: Local<PathCache>,
) {
    let now = Instant::now();
    clock.stamps[6] = Some(now);
    for k in 0..6 {
        if let (Some(a), Some(b)) = (clock.stamps[k], clock.stamps[k + 1]) {
            stats.set_ms[k] = (b - a).as_secs_f64() * 1e3;
        }
    }
    stats.tick = tick.0;
    let Some(mut store) = store else { return };
    let mut put = |path: &DiagnosticPath, value: f64| {
        if store.get(path).is_none() {
            store.add(Diagnostic::new(path.clone()));
        }
        if let Some(d) = store.get_mut(path) {
            d.add_measurement(DiagnosticMeasurement { time: now, value });
        }
    };
    put(&paths::ALIVE, stats.alive() as f64);
    put(&paths::CONTACTS, stats.contacts as f64);
    for (k, p) in paths::SET_MS.iter().enumerate() {
        put(p, stats.set_ms[k]);
    }
    cache.sync(&stats);
    for (s, p) in stats.systems.iter().zip(&cache.systems) {
        let c = &s.counters;
        put(&p.alive, s.alive as f64);
        put(&p.spawned, c.spawned as f64);
        put(&p.died, c.died_total() as f64);
        put(&p.dropped, c.dropped as f64);
        for (cause, path) in DeathCause::ALL.iter().zip(&p.died_of) {
            put(path, c.died_of(*cause) as f64);
        }
    }
    for (r, (_, path)) in stats.reactions.iter().zip(&cache.rules) {
        put(path, r.last as f64);
    }
}

/// `Apply` (last): copies the counters that the pools, detection and the rules own into
/// [`IpsStats`]. Nothing in the simulation reads them back.
fn update_stats(
    registry: Res<ParticleSystemRegistry>,
    pools: Query<&ParticlePool>,
    contacts: Option<Res<ContactSet>>,
    counts: Option<Res<ReactionCounts>>,
    (budget, colliders): (Res<TickBudget>, Option<Res<ColliderContacts>>),
    mut stats: ResMut<IpsStats>,
) {
    let stats = &mut *stats;
    if let Some(c) = colliders {
        stats.collider_hits = (c.last(), c.total());
    }
    stats.skipped_ticks = budget.skipped_ticks();
    stats.skipped_seconds = budget.skipped_seconds();
    if let Some(contacts) = contacts {
        stats.contacts = contacts.total();
        stats.total_contacts = contacts.found_since_start();
        stats.unlisted_contacts = contacts.overflow_since_start();
    }
    if let Some(counts) = counts {
        copy_reactions(&counts, stats);
        stats.refused_reactions = counts.refused;
    }
    stats
        .systems
        .resize_with(registry.len(), ParticleSystemStats::default);
    for (entry, s) in registry.entries().iter().zip(stats.systems.iter_mut()) {
        if s.name != entry.name {
            s.name.clone_from(&entry.name);
        }
        if let Ok(pool) = pools.get(entry.entity) {
            s.alive = pool.len();
            s.capacity = pool.capacity();
            s.counters = *pool.counters();
        }
    }
}

/// Copies the reaction counts field by field, so that the names' buffers are reused (a derived
/// `clone_from` clones each name anew: two allocations a rule a tick).
fn copy_reactions(counts: &ReactionCounts, stats: &mut IpsStats) {
    stats
        .reactions
        .resize_with(counts.reactions.len(), Default::default);
    for (to, from) in stats.reactions.iter_mut().zip(&counts.reactions) {
        to.name.clone_from(&from.name);
        (to.last, to.total) = (from.last, from.total);
    }
    stats
        .transforms
        .resize_with(counts.transforms.len(), Default::default);
    for (to, from) in stats.transforms.iter_mut().zip(&counts.transforms) {
        to.from.clone_from(&from.from);
        to.to.clone_from(&from.to);
        to.total = from.total;
    }
}

/// Adds [`IpsStats`], the per-set clock and the diagnostics.
pub(crate) struct StatsPlugin {
    /// The schedule the simulation runs in.
    pub schedule: InternedScheduleLabel,
}

impl Plugin for StatsPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<IpsStats>()
            .init_resource::<SetClock>()
            .register_diagnostic(Diagnostic::new(paths::ALIVE))
            .register_diagnostic(Diagnostic::new(paths::CONTACTS));
        for p in paths::SET_MS {
            app.register_diagnostic(Diagnostic::new(p));
        }
        use IpsSystems::*;
        app.add_systems(
            self.schedule,
            (
                stamp::<0>.after(TickGate).before(Emit),
                stamp::<1>.after(Emit).before(Integrate),
                stamp::<2>.after(Integrate).before(Forces),
                stamp::<3>.after(Forces).before(BuildGrid),
                stamp::<4>.after(BuildGrid).before(Interact),
                stamp::<5>.after(Interact).before(Apply),
                update_stats.in_set(ApplySystems::Record),
                finish_tick.after(TickSystems),
            )
                .run_if(tick_admitted),
        );
    }
}

/// Bytes the simulation holds in buffers that grow with particles or contacts: every pool's
/// storage and cell keys, the grid (with its reordering scratch), the contact lists and fine
/// grids, and the rules' scratch (matching, claims, draws, probability fields, the reaction
/// buffer, the application's scratch). Capacities, not lengths: what is really reserved.
pub fn simulation_bytes(world: &mut World) -> usize {
    let mut q = world.query::<&ParticlePool>();
    let pools: usize = q.iter(world).map(ParticlePool::storage_bytes).sum();
    let grid = world
        .get_resource::<ParticleGrid>()
        .map_or(0, ParticleGrid::bytes);
    let contacts = world
        .get_resource::<ContactSet>()
        .map_or(0, ContactSet::bytes);
    let rules = crate::rules::scratch_bytes(world);
    pools + grid + contacts + rules
}

/// Clears the statistics, the reaction counts, the contact count and the tick: what a fresh
/// start of a scene or an effect begins from.
pub fn reset_run_counters(world: &mut World) {
    if let Some(mut stats) = world.get_resource_mut::<IpsStats>() {
        *stats = default();
    }
    if let Some(mut counts) = world.get_resource_mut::<crate::rules::ReactionCounts>() {
        *counts = default();
    }
    if let Some(mut contacts) = world.get_resource_mut::<crate::detect::ContactSet>() {
        contacts.reset_count();
    }
    world.resource_mut::<crate::schedule::IpsTick>().0 = 0;
}
