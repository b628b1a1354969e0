//! A windowless app driven tick by tick: what the runner, the benchmark and the tests use.

use core::time::Duration;

use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;

use super::IpsPlugin;
use crate::config::{DEFAULT_TIMESTEP, IpsConfig};
use crate::schedule::IpsTick;

/// An app with only the task pools, time and [`IpsPlugin`] (in `FixedUpdate`), whose clock
/// advances by `frame` of virtual time per `update()` whatever the wall clock does. Its fixed
/// rate is the config's timestep, or [`DEFAULT_TIMESTEP`] (60 Hz) when that is `None`; with
/// `frame` equal to it every update runs exactly one simulation tick.
pub fn headless_app(config: IpsConfig, frame: Duration) -> App {
    // Bevy's default gives the compute pool only the cores left after one IO and one async
    // thread: one thread on a 2-core machine. The simulation is compute work, so give it every
    // core (the IO and async threads sleep).
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    headless_app_on_threads(config, frame, cores)
}

/// [`headless_app`] with exactly `threads` compute threads (at least 1), for checking that the
/// result does not depend on the thread count. Bevy's task pools are global: the first app of a
/// process decides their size.
pub fn headless_app_on_threads(config: IpsConfig, frame: Duration, threads: usize) -> App {
    let mut app = App::new();
    let mut options = bevy::app::TaskPoolOptions::default();
    options.compute.min_threads = threads.max(1);
    options.compute.max_threads = threads.max(1);
    app.add_plugins((
        bevy::app::TaskPoolPlugin {
            task_pool_options: options,
        },
        bevy::time::TimePlugin,
        bevy::diagnostic::DiagnosticsPlugin,
    ))
    .insert_resource(TimeUpdateStrategy::ManualDuration(frame))
    .insert_resource(Time::<Fixed>::from_seconds(
        config.timestep.unwrap_or(DEFAULT_TIMESTEP),
    ))
    .add_plugins(IpsPlugin::default().with_config(config));
    app.finish();
    app.cleanup();
    app
}

/// Updates `app` until [`IpsTick`] reaches `ticks`, calling `each` after every update that
/// completed a tick.
pub fn run_ticks(app: &mut App, ticks: u64, mut each: impl FnMut(&mut App)) {
    let mut last = app.world().resource::<IpsTick>().0;
    // A frame shorter than the timestep can run zero ticks; bound the loop all the same.
    let mut idle = 0u32;
    while last < ticks {
        app.update();
        let now = app.world().resource::<IpsTick>().0;
        if now > last {
            last = now;
            idle = 0;
            each(app);
        } else {
            idle += 1;
            assert!(
                idle < 100_000,
                "run_ticks: no simulation tick in 100000 updates"
            );
        }
    }
}
