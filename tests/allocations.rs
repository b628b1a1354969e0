//! A warm simulation allocates nothing: a counting global allocator counts the allocations made
//! inside the simulation's sets (`Emit` to `Apply`: emitters, integration, the grid, detection,
//! the rules, their application and the statistics' record) once warm, on the serial paths
//! (below the size where work splits over the compute pool, whose scopes allocate their tasks).
//! Bevy's own per-frame bookkeeping outside the sets is not counted.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

use bevy::prelude::*;
use bevy_ips::prelude::*;
use bevy_ips::scenes::{Scene, SceneParams};
use bevy_ips::{DEFAULT_TIMESTEP, headless_app, run_ticks};

/// Counts every allocation and reallocation.
struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

// SAFETY: forwards to the system allocator unchanged; only counts.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: the caller's contract is the system allocator's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations counted between the boundaries of the simulation's sets this run:
/// before Emit, Emit, Integrate, BuildGrid, Interact, Apply and the rest.
#[derive(Resource, Default)]
struct PerSet {
    last: u64,
    counts: [u64; 6],
}

fn mark<const K: usize>(mut per: ResMut<PerSet>) {
    let now = ALLOCATIONS.load(Ordering::Relaxed);
    // Mark 0 closes the rest of the previous update (everything outside the sets).
    per.counts[(K + 5) % 6] += now - per.last;
    per.last = now;
}

/// Ticks before counting (the scenes fill up), and ticks counted.
const WARM: u64 = 600;
const TICKS: u64 = 100;

/// Allocations in each set over `TICKS` ticks after `WARM` ticks of `scene` (`None`: no particles),
/// and all allocations per tick.
fn allocations(scene: Option<(&str, SceneParams)>, method: DetectionMethod) -> ([u64; 6], f64) {
    let frame = core::time::Duration::from_secs_f64(DEFAULT_TIMESTEP);
    let mut app = headless_app(
        IpsConfig {
            method,
            ..default()
        },
        frame,
    );
    // One thread runs the systems, so the executor's own allocations (tasks for systems run in
    // parallel) are the same in both apps.
    app.edit_schedule(FixedUpdate, |s| {
        s.set_executor(bevy::ecs::schedule::SingleThreadedExecutor::new());
    });
    if let Some((name, params)) = scene {
        let scene = Scene::by_name(name, params).unwrap();
        app.world_mut().insert_resource(scene.config(IpsConfig {
            method,
            ..default()
        }));
        scene.spawn_in(app.world_mut());
    }
    use bevy_ips::IpsSystems::*;
    app.init_resource::<PerSet>().add_systems(
        FixedUpdate,
        (
            mark::<0>.before(Emit),
            mark::<1>.after(Emit).before(Integrate),
            mark::<2>.after(Integrate).before(BuildGrid),
            mark::<3>.after(BuildGrid).before(Interact),
            mark::<4>.after(Interact).before(Apply),
            mark::<5>.after(Apply),
        ),
    );
    run_ticks(&mut app, WARM, |_| {});
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    app.world_mut().resource_mut::<PerSet>().counts = [0; 6];
    run_ticks(&mut app, WARM + TICKS, |_| {});
    let per = app.world().resource::<PerSet>().counts;
    (
        per,
        (ALLOCATIONS.load(Ordering::Relaxed) - before) as f64 / TICKS as f64,
    )
}

#[test]
fn a_warm_tick_allocates_nothing_in_the_simulation() {
    let params = SceneParams {
        n: 3000,
        ..default()
    };
    for method in [
        DetectionMethod::Naive,
        DetectionMethod::Grid,
        DetectionMethod::Adaptive,
        DetectionMethod::Probabilistic,
        DetectionMethod::Independent,
    ] {
        let (_, empty) = allocations(None, method);
        let scenes: &[&str] = if method == DetectionMethod::Naive {
            &["soup2", "random_emissions"]
        } else {
            &[
                "soup2",
                "soup3",
                "fire_and_rain",
                "fire_and_snow",
                "random_emissions",
            ]
        };
        for scene in scenes {
            let (per, total) = allocations(Some((scene, params)), method);
            println!(
                "{method:?} {scene}: {per:?} in the sets over {TICKS} ticks; {total} a tick in \
                 all (empty app {empty})"
            );
            // A buffer may still grow now and then while a population does (amortised
            // doubling); an allocation every tick would count `TICKS`.
            assert!(
                per[..5].iter().all(|&n| n <= 2),
                "{method:?} {scene}: allocations in Emit, Integrate, BuildGrid, Interact, Apply \
                 over {TICKS} ticks: {:?}",
                &per[..5]
            );
        }
    }
}
