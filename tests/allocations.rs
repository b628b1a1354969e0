//! A warm simulation allocates nothing per particle: a counting global allocator counts the
//! allocations made inside the simulation's sets (`Emit` to `Apply`: emitters, integration, the
//! grid, detection, the rules, their application and the statistics' record) once warm. On the
//! serial paths (below [`PARALLEL_MIN`] items a pass) there are none; on the parallel paths the
//! compute pool's scopes allocate their tasks, a few for each [`CHUNK`] of a pass and nothing
//! more. Bevy's own per-frame bookkeeping outside the sets is not counted.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

use bevy::prelude::*;
use bevy_ips::DEFAULT_TIMESTEP;
use bevy_ips::IpsTick;
use bevy_ips::config::BoundsFollow;
use bevy_ips::prelude::*;
use bevy_ips::rules::forces::ForceSolver;
use bevy_ips::scenes::SceneParams;
use bevy_ips::testing::{CHUNK, PARALLEL_MIN};
use bevy_ips::testing::{headless_app, run_ticks};

/// Counts every allocation and reallocation.
struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

/// The count is global: the tests of this binary take turns.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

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
    allocations_after(scene, method, WARM)
}

/// [`allocations`] after `warm` ticks.
fn allocations_after(
    scene: Option<(&str, SceneParams)>,
    method: DetectionMethod,
    warm: u64,
) -> ([u64; 6], f64) {
    let (per, total, _) = allocations_with(named(scene), method, warm, |_| {});
    (per, total)
}

/// The shipped scene `name` sized by the parameters.
fn named(scene: Option<(&str, SceneParams)>) -> Option<bevy_ips::effects::EffectSpec> {
    scene.map(|(name, params)| bevy_ips::scenes::scene(name, params).unwrap())
}

/// [`allocations_after`] in an app that `extra` adds to.
fn allocations_with(
    scene: Option<bevy_ips::effects::EffectSpec>,
    method: DetectionMethod,
    warm: u64,
    extra: impl FnOnce(&mut App),
) -> ([u64; 6], f64, App) {
    let frame = core::time::Duration::from_secs_f64(DEFAULT_TIMESTEP);
    let mut app = headless_app(
        IpsConfig {
            method,
            ..IpsConfig::thesis()
        },
        frame,
    );
    if let Some(scene) = scene {
        app.world_mut().insert_resource(scene.config(IpsConfig {
            method,
            ..IpsConfig::thesis()
        }));
        scene.spawn_in(app.world_mut());
    }
    extra(&mut app);
    use bevy_ips::IpsSystems::*;
    app.init_resource::<PerSet>().add_systems(
        bevy_ips::IpsSchedule,
        (
            mark::<0>.before(Emit),
            mark::<1>.after(Emit).before(Integrate),
            mark::<2>.after(Integrate).before(BuildGrid),
            mark::<3>.after(BuildGrid).before(Interact),
            mark::<4>.after(Interact).before(Apply),
            mark::<5>.after(Apply),
        ),
    );
    run_ticks(&mut app, warm, |_| {});
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    app.world_mut().resource_mut::<PerSet>().counts = [0; 6];
    run_ticks(&mut app, warm + TICKS, |_| {});
    let per = app.world().resource::<PerSet>().counts;
    let total = (ALLOCATIONS.load(Ordering::Relaxed) - before) as f64 / TICKS as f64;
    (per, total, app)
}

#[test]
fn a_warm_tick_allocates_nothing_in_the_simulation() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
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
                "fire_and_snow_heat",
                "smoke_in_wind",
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

#[test]
fn a_warm_tick_on_the_parallel_paths_allocates_per_chunk_not_per_particle() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    for method in [
        DetectionMethod::Grid,
        DetectionMethod::Adaptive,
        DetectionMethod::Probabilistic,
    ] {
        for n in [PARALLEL_MIN + 1000, 4 * PARALLEL_MIN] {
            let params = SceneParams {
                n,
                world_scale: 2.0,
                ..default()
            };
            let (per, _) = allocations_after(Some(("soup2", params)), method, 30);
            let per_tick = per[..5].iter().sum::<u64>() as f64 / TICKS as f64;
            let chunks = (2 * n).div_ceil(CHUNK) as f64;
            println!("{method:?} 2 x {n}: {per_tick} allocations a tick, {chunks} chunks");
            // The scopes' tasks: a bounded number for each chunk of each parallel pass.
            assert!(
                per_tick <= 4.0 * chunks + 48.0,
                "{method:?} 2 x {n}: {per_tick} allocations a tick for {chunks} chunks ({per:?})"
            );
        }
    }
}

/// The shipped dam break with `n` drops in `columns`, in a box twice the block's height.
fn big_dam_break(n: usize, columns: u32) -> bevy_ips::effects::EffectSpec {
    let mut spec = bevy_ips::scenes::scene("dam_break", SceneParams::default()).unwrap();
    let water = &mut spec.systems[0];
    let d = water.template.size.max;
    water.capacity = n;
    let (e, at) = water.emitter.as_mut().unwrap();
    e.shape = EmitterShape::Lattice {
        columns,
        spacing: d,
    };
    *at = Vec2::new(
        spec.bounds.min.x + columns as f32 * 0.5 * d,
        spec.bounds.min.y + 0.5 * d,
    );
    spec.bounds.max.x = spec.bounds.min.x + 2.0 * columns as f32 * d;
    spec.bounds.max.y = spec.bounds.min.y + 2.0 * n.div_ceil(columns as usize) as f32 * d;
    spec
}

#[test]
fn warm_liquids_and_sand_allocate_nothing_per_particle() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    // The force pass runs between Integrate and BuildGrid (counted with Integrate).
    for scene in ["dam_break", "sandpile", "lava_and_water"] {
        let spec = named(Some((scene, SceneParams::default())));
        let (per, _, _) = allocations_with(spec, DetectionMethod::Grid, 300, |_| {});
        println!("{scene}: {per:?} in the sets over {TICKS} ticks");
        assert!(
            per[..5].iter().all(|&n| n <= 2),
            "{scene}: allocations in Emit, Integrate + Forces, BuildGrid, Interact, Apply over \
             {TICKS} ticks: {:?}",
            &per[..5]
        );
    }
    // On the parallel paths: the scopes' tasks, a bounded number a chunk of each parallel pass
    // (the force pass has about ten each substep: neighbours, viscosity, per iteration the
    // densities and the displacements, friction, walls), never one a particle. The solver is
    // held at the default's most substeps, so every tick takes as many.
    let n = 2 * PARALLEL_MIN;
    let mut spec = big_dam_break(n, 400);
    let most = ForceSolver::default().max_substeps;
    spec.force_solver = Some(ForceSolver {
        substeps: most,
        ..default()
    });
    let (per, _, _) = allocations_with(Some(spec), DetectionMethod::Grid, 60, |_| {});
    let per_tick = per[..5].iter().sum::<u64>() as f64 / TICKS as f64;
    let chunks = n.div_ceil(CHUNK) as f64;
    println!("dam break of {n}: {per_tick} allocations a tick, {chunks} chunks ({per:?})");
    assert!(
        per_tick <= 16.0 * chunks * most as f64 + 48.0,
        "dam break of {n}: {per_tick} allocations a tick for {chunks} chunks in {most} substeps \
         ({per:?})"
    );
}

/// Swings and turns every emitter each tick, as a player carrying a torch does.
fn swing(mut q: Query<&mut Transform, With<bevy_ips::sim::Emitter>>, tick: Res<IpsTick>) {
    let t = tick.0 as f32 / 60.0;
    for mut tr in &mut q {
        tr.translation.x = 0.8 * (1.7 * t).sin();
        tr.rotation = Quat::from_rotation_z(0.4 * (2.3 * t).sin());
    }
}

#[test]
fn warm_local_space_emitters_allocate_nothing() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let mut spec = named(Some(("fire_and_rain", SceneParams::default()))).unwrap();
    for s in &mut spec.systems {
        if let Some((e, _)) = &mut s.emitter {
            e.space = bevy_ips::sim::SimulationSpace::Local;
        }
    }
    let (per, _, app) = allocations_with(Some(spec), DetectionMethod::Grid, 300, |app| {
        app.add_systems(
            bevy_ips::IpsSchedule,
            swing.before(bevy_ips::IpsSystems::Emit),
        );
    });
    let anchored: usize = app
        .world()
        .iter_entities()
        .filter_map(|e| e.get::<bevy_ips::sim::ParticlePool>())
        .map(|p| p.anchored())
        .sum();
    println!("local fire and rain: {per:?} in the sets over {TICKS} ticks, {anchored} anchored");
    assert!(
        anchored > 1000,
        "the particles follow their emitters: {anchored}"
    );
    assert!(
        per[..5].iter().all(|&n| n <= 2),
        "local fire and rain: allocations in Emit, Integrate, BuildGrid, Interact, Apply over \
         {TICKS} ticks: {:?}",
        &per[..5]
    );
}

/// Moves the followed entity a little each tick: the bounds, and the fields with them, move.
fn pan(mut camera: Query<&mut GlobalTransform, With<BoundsFollow>>, tick: Res<IpsTick>) {
    for mut at in &mut camera {
        *at = GlobalTransform::from_xyz(0.013 * tick.0 as f32, 0.004 * tick.0 as f32, 0.0);
    }
}

#[test]
fn fields_that_follow_a_camera_allocate_nothing_once_warm() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let params = SceneParams {
        n: 3000,
        ..default()
    };
    let follow = |app: &mut App| {
        let half = app.world().resource::<IpsConfig>().bounds.half_size();
        app.world_mut()
            .spawn((BoundsFollow::new(half), GlobalTransform::default()));
        app.add_systems(FixedUpdate, pan.before(bevy_ips::IpsRun));
    };
    for scene in ["fire_and_snow_heat", "smoke_in_wind"] {
        let (per, _, app) = allocations_with(
            named(Some((scene, params))),
            DetectionMethod::Grid,
            WARM,
            follow,
        );
        println!("{scene}, the bounds panning: {per:?} in the sets over {TICKS} ticks");
        // The fields did move with the camera (0.013 × 700 ticks to the right, by whole cells).
        let heat = app.world().resource::<bevy_ips::fields::Fields>();
        let g = *heat.iter().next().unwrap().geometry();
        let centre = g.origin.x + 0.5 * g.cols as f32 * g.cell_size;
        let camera = 0.013 * (WARM + TICKS - 1) as f32;
        assert!(
            (centre - camera).abs() <= g.cell_size,
            "{scene}: the fields are centred at x = {centre}, the camera at {camera}"
        );
        assert!(
            per[..5].iter().all(|&n| n <= 2),
            "{scene}: allocations in Emit, Integrate, BuildGrid, Interact, Apply over {TICKS} \
             ticks while the bounds pan: {:?}",
            &per[..5]
        );
    }
}

/// Centre `x0 + 640 · tick / (WARM + TICKS)`: a 1280 × 720 pixel view panned 640 px to the
/// right over the run, by a fraction of a pixel a tick.
fn pan_from<const X0: u32>(
    mut camera: Query<&mut GlobalTransform, With<BoundsFollow>>,
    tick: Res<IpsTick>,
) {
    let x = X0 as f32 + 640.0 * tick.0 as f32 / (WARM + TICKS) as f32;
    for mut at in &mut camera {
        *at = GlobalTransform::from_xyz(x, 200.0, 0.0);
    }
}

#[test]
fn a_field_panned_far_from_the_origin_keeps_its_shape_and_its_peak_and_allocates_nothing() {
    // The centres where a 1280-wide world stops being exact in f32: its right end passes 2^11,
    // then its ends pass 2^13.
    panned_from::<1408>();
    panned_from::<7552>();
}

/// A pan of 640 px to the right from centre `X0`, a peak of 100 in the middle of its way.
fn panned_from<const X0: u32>() {
    use bevy_ips::fields::{FieldEdges, FieldSpec, Fields};
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let (start, peak) = (X0 as f32, X0 as f32 + 348.0);
    let follow = |app: &mut App| {
        let half = Vec2::new(640.0, 360.0);
        let mut config = app.world().resource::<IpsConfig>().clone();
        config.bounds = Rect::from_center_half_size(Vec2::new(start, 200.0), half);
        config.cell_size = 10.0;
        app.insert_resource(config.clone());
        let mut fields = app.world_mut().resource_mut::<Fields>();
        fields.set_world(config.bounds, 10.0).unwrap();
        let smoke = FieldSpec::new("smoke").with_edges(FieldEdges::Closed);
        fields.add(smoke).unwrap();
        // A peak of 100 inside the view from the first tick to the last.
        let f = fields.get_mut("smoke").unwrap();
        let g = *f.geometry();
        let cell = ((peak - g.origin.x) / 10.0) as usize + 36 * g.cols as usize;
        f.values_mut()[cell] = 100.0;
        app.world_mut()
            .spawn((BoundsFollow::new(half), GlobalTransform::default()));
        app.add_systems(
            FixedUpdate,
            (pan_from::<X0>, check_shape).before(bevy_ips::IpsRun),
        );
    };
    let (per, _, app) = allocations_with(None, DetectionMethod::Grid, WARM, follow);
    let fields = app.world().resource::<Fields>();
    let f = fields.get("smoke").unwrap();
    let g = f.geometry();
    let centre = g.origin.x + 0.5 * g.cols as f32 * g.cell_size;
    assert!(
        (centre - (start + 640.0)).abs() <= 10.0,
        "the field followed the view from {start} to x = {centre}"
    );
    assert_eq!(f.max(), 100.0, "the peak is kept whole: no resampling");
    assert_eq!(f.total(), 100.0 * 100.0, "nothing blurred, nothing lost");
    assert!(
        per[..5].iter().all(|&n| n == 0),
        "allocations in Emit, Integrate, BuildGrid, Interact, Apply over {TICKS} ticks of the \
         pan: {:?}",
        &per[..5]
    );
}

/// Every tick of the pan, the field and the interaction grid have 128 × 72 cells.
fn check_shape(
    fields: Res<bevy_ips::fields::Fields>,
    grid: Res<bevy_ips::detect::ParticleGrid>,
    config: Res<IpsConfig>,
) {
    if grid.cols() > 0 {
        assert_eq!(
            (grid.cols(), grid.rows()),
            (128, 72),
            "the grid over {:?}",
            config.bounds
        );
    }
    for f in fields.iter() {
        let g = f.geometry();
        assert_eq!(
            (g.cols, g.rows),
            (128, 72),
            "bounds {:?} (width {})",
            config.bounds,
            config.bounds.width()
        );
    }
}
