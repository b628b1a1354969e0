//! The order of one tick: [`IpsSchedule`], the schedule of the crate's own that holds it, the
//! [`IpsSystems`] sets, the sets inside them ([`RuleSystems`], [`ApplySystems`]), and
//! [`IpsTick`] with the system that advances it. Modules order their systems against each other
//! only through these sets.

use bevy::ecs::schedule::{InternedScheduleLabel, ScheduleLabel, SingleThreadedExecutor};
use bevy::prelude::*;

use crate::config::IpsConfig;

/// The schedule of one simulation tick: every system of the crate, in the [`IpsSystems`] sets.
/// The plugin runs it once per step of the game's schedule (`FixedUpdate` by default), from
/// [`IpsRun`] there, on one thread: the crate's passes that are worth it split themselves over
/// the compute task pool, and a tick with nothing to do costs no hand-off of ~40 systems to
/// other threads (a millisecond on two cores). Your own rule systems go here:
/// `app.add_systems(IpsSchedule, my_rule.in_set(RuleSystems))`.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct IpsSchedule;

/// The set in the game's schedule (`FixedUpdate` by default) that runs [`IpsSchedule`]: order a
/// game system `.before(IpsRun)` to act before the tick (moving what the particles meet), or
/// `.after(IpsRun)` to read its result.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct IpsRun;

/// [`IpsRun`]: one simulation tick.
fn run_tick(world: &mut World) {
    world.run_schedule(IpsSchedule);
}

/// The stages of one simulation tick, chained in this order in [`IpsSchedule`].
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum IpsSystems {
    /// Emitters add particles to their pools (and the system registry is refreshed).
    Emit,
    /// Ageing, forces, drag, motion; deaths by age, bounds and invalid state.
    Integrate,
    /// The force rules push the particles of the systems they name (after they move, before
    /// the grid is built).
    Forces,
    /// The [`ParticleGrid`](crate::detect::ParticleGrid) is rebuilt from every pool.
    BuildGrid,
    /// Built-in and user rules read the grid and pools and write the
    /// [`ReactionBuffer`](crate::rules::ReactionBuffer). Nothing is killed or spawned here, so
    /// every rule sees the same state.
    Interact,
    /// Kills and spawns from the buffer are applied; counters and statistics are updated.
    Apply,
}

impl IpsSystems {
    /// Every set, in order.
    pub const ALL: [IpsSystems; 6] = [
        IpsSystems::Emit,
        IpsSystems::Integrate,
        IpsSystems::Forces,
        IpsSystems::BuildGrid,
        IpsSystems::Interact,
        IpsSystems::Apply,
    ];

    /// A short lower-case name, used in JSON output and diagnostics.
    pub fn name(self) -> &'static str {
        match self {
            IpsSystems::Emit => "emit",
            IpsSystems::Integrate => "integrate",
            IpsSystems::Forces => "forces",
            IpsSystems::BuildGrid => "build_grid",
            IpsSystems::Interact => "interact",
            IpsSystems::Apply => "apply",
        }
    }
}

/// The set inside [`IpsSystems::Interact`] where rules run (built-in and user rules), after
/// contacts are found.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RuleSystems;

/// The sets inside [`IpsSystems::Apply`], in this order.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ApplySystems {
    /// The reaction buffer is applied to the pools.
    Reactions,
    /// Counters are read into [`IpsStats`](crate::stats::IpsStats).
    Record,
}

/// After [`IpsSystems::Apply`]: the system that advances [`IpsTick`]. Whatever reports on a
/// finished tick runs after it.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TickSystems;

/// Simulation ticks completed so far (the counter that per-tick random draws are keyed on).
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq, Reflect)]
#[reflect(Resource)]
pub struct IpsTick(pub u64);

/// After `Apply`: one more tick completed.
fn advance_tick(mut tick: ResMut<IpsTick>) {
    tick.0 += 1;
}

/// How many simulation ticks this frame has run, and the ticks skipped so far because a frame
/// owed more than [`IpsConfig::max_ticks_per_frame`](crate::config::IpsConfig).
#[derive(Resource, Debug, Clone, Default, PartialEq, Reflect)]
#[reflect(Resource)]
pub struct TickBudget {
    this_frame: u32,
    admitted: bool,
    skipped_ticks: u64,
    skipped_seconds: f64,
}

impl TickBudget {
    /// Ticks run in the current frame.
    pub fn this_frame(&self) -> u32 {
        self.this_frame
    }

    /// Ticks skipped since start.
    pub fn skipped_ticks(&self) -> u64 {
        self.skipped_ticks
    }

    /// Simulated seconds skipped since start (the skipped ticks' timesteps).
    pub fn skipped_seconds(&self) -> f64 {
        self.skipped_seconds
    }
}

/// The set before [`IpsSystems::Emit`] that decides whether this fixed step runs a tick.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) struct TickGate;

/// `First`: a new frame, no ticks run in it yet.
fn new_frame(mut budget: ResMut<TickBudget>) {
    budget.this_frame = 0;
}

/// [`TickGate`]: admits the step as a tick while the frame has run fewer than
/// `max_ticks_per_frame`; otherwise counts it as skipped.
fn admit_tick(config: Res<IpsConfig>, time: Res<Time>, mut budget: ResMut<TickBudget>) {
    let budget = &mut *budget;
    budget.admitted = budget.this_frame < config.max_ticks_per_frame;
    if budget.admitted {
        budget.this_frame += 1;
    } else {
        budget.skipped_ticks += 1;
        budget.skipped_seconds += time.delta_secs_f64();
    }
}

/// Whether the current step runs a simulation tick (the run condition of every set of the tick).
pub(crate) fn tick_admitted(budget: Res<TickBudget>) -> bool {
    budget.admitted
}

/// Adds [`IpsSchedule`] (on one thread) and runs it from [`IpsRun`] in `runner`, configures
/// its sets, and adds [`IpsTick`] with its advance.
pub(crate) struct SchedulePlugin {
    /// The game's schedule that runs the tick.
    pub runner: InternedScheduleLabel,
}

impl Plugin for SchedulePlugin {
    fn build(&self, app: &mut App) {
        use IpsSystems::*;
        // Edited, not replaced: systems a game added to it before the plugin stay.
        app.init_schedule(IpsSchedule)
            .edit_schedule(IpsSchedule, |tick| {
                tick.set_executor(SingleThreadedExecutor::new());
            })
            .add_systems(self.runner, run_tick.in_set(IpsRun));
        let schedule = IpsSchedule.intern();
        app.init_resource::<IpsTick>()
            .init_resource::<TickBudget>()
            .register_type::<IpsTick>()
            .register_type::<TickBudget>()
            .configure_sets(
                schedule,
                (
                    TickGate,
                    Emit,
                    Integrate,
                    Forces,
                    BuildGrid,
                    Interact,
                    Apply,
                    TickSystems,
                )
                    .chain(),
            )
            .configure_sets(
                schedule,
                (
                    Emit,
                    Integrate,
                    Forces,
                    BuildGrid,
                    Interact,
                    Apply,
                    TickSystems,
                )
                    .run_if(tick_admitted),
            )
            .add_systems(First, new_frame)
            .add_systems(schedule, admit_tick.in_set(TickGate))
            .configure_sets(schedule, RuleSystems.in_set(Interact))
            .configure_sets(
                schedule,
                (ApplySystems::Reactions, ApplySystems::Record)
                    .chain()
                    .in_set(Apply),
            )
            .add_systems(schedule, advance_tick.in_set(TickSystems));
    }
}
