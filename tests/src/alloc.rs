//! The plugin's tick allocates nothing once it is running: its systems alone, in a
//! schedule of their own on this thread, counted by an allocator that counts per thread.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::common::{Rng, init_pools};
use bevy::ecs::schedule::ScheduleLabel;
use bevy::ecs::schedule::SingleThreadedExecutor;
use bevy::prelude::*;
use bevy_grass_wind::prelude::*;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

/// Every allocation of the process, on any thread.
static ALL_ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

/// The system allocator, counting the allocations made on each thread, and in all.
struct Counting;

// SAFETY: every call is passed to the system allocator unchanged; the counts are a
// thread-local `Cell` (const-initialised, so touching it does not allocate) and an atomic.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        ALL_ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: the caller's contract is the one `System.alloc` needs.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System` through `alloc` or `realloc` above.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        ALL_ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: as for `dealloc`, and the new size is the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
struct Grass;

/// Allocations made by `runs` runs of `schedule`, after `warm` runs not counted; the
/// clock moves on before each run.
fn count(world: &mut World, schedule: &mut Schedule, warm: usize, runs: usize) -> u64 {
    count_with(allocations, world, schedule, warm, runs)
}

/// [`count`] by the counter `counter`.
fn count_with(
    counter: fn() -> u64,
    world: &mut World,
    schedule: &mut Schedule,
    warm: usize,
    runs: usize,
) -> u64 {
    let mut tick = |world: &mut World, i: usize| {
        *world.resource_mut::<GrassClock>() = GrassClock::Manual(1.0 + i as f64 / 60.0);
        schedule.run(world);
    };
    for i in 0..warm {
        tick(world, i);
    }
    let before = counter();
    for i in warm..warm + runs {
        tick(world, i);
    }
    counter() - before
}

/// Allocations of the schedule and executor themselves, with one empty system, over
/// `runs` runs after 5 not counted: the baseline a tick is held to.
fn baseline(runs: usize) -> u64 {
    let mut empty_world = World::new();
    empty_world.insert_resource(GrassClock::Manual(0.0));
    let mut empty = Schedule::new(Grass);
    empty.set_executor(SingleThreadedExecutor::new());
    empty.add_systems(|| {});
    count(&mut empty_world, &mut empty, 5, runs)
}

/// A headless app with the plugin in a schedule of its own, the clock set by hand.
fn grass_app() -> App {
    init_pools();
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, TransformPlugin, GrassWindPlugin::new(Grass)));
    app.world_mut().insert_resource(GrassClock::Manual(0.0));
    app
}

/// Finishes `app`, updates it once (transforms propagated, as the game's own schedules
/// would) and takes out the plugin's schedule, to run on this thread alone.
fn grass_schedule(app: &mut App) -> Schedule {
    app.finish();
    app.cleanup();
    app.update();
    let mut grass = app
        .world_mut()
        .resource_mut::<Schedules>()
        .remove(Grass)
        .expect("the plugin's schedule");
    grass.set_executor(SingleThreadedExecutor::new());
    grass
}

/// Spawns `count` blades at random roots within 10 units of the origin (random
/// heights from 0.3 to 1.5, `segments(i)` segments, `influence`), drawn from a
/// generator seeded with `seed`, and an attachment at the tip of every `attach_every`th.
fn spawn_blades(
    app: &mut App,
    seed: u64,
    count: u32,
    segments: impl Fn(u32) -> u32,
    influence: Influence,
    attach_every: u32,
) {
    let mut rng = Rng(seed);
    for i in 0..count {
        let root = Vec3::new(
            rng.range(-10.0, 10.0) as f32,
            0.0,
            rng.range(-10.0, 10.0) as f32,
        );
        let blade = app
            .world_mut()
            .spawn((
                Blade::new(rng.range(0.3, 1.5) as f32, segments(i)).with_influence(influence),
                Transform::from_translation(root),
            ))
            .id();
        if i % attach_every == 0 {
            app.world_mut().spawn(BladeAttachment::tip(blade));
        }
    }
}

#[test]
fn a_running_tick_allocates_nothing() {
    let baseline = baseline(400);

    let mut app = grass_app();
    app.world_mut().spawn(Wind::default().with_wave_speed(4.0));
    app.world_mut().spawn((
        Wind::steady(0.6).with_region(WindRegion::sphere(5.0, 1.0).with_radial(true)),
        Transform::from_xyz(2.0, 0.0, 1.0),
    ));
    // Fewer blades than one task takes, so the poses are written on this thread.
    spawn_blades(&mut app, 11, 600, |i| 2 + i % 9, Influence::Power(1.5), 50);
    let mut grass = grass_schedule(&mut app);
    let counted = count(app.world_mut(), &mut grass, 5, 400);
    assert_eq!(
        counted, baseline,
        "400 ticks of the plugin's systems allocated {counted} times; the schedule alone {baseline}"
    );
    // And it did pose the blades.
    let mut poses = app.world_mut().query::<&BladePose>();
    assert!(poses.iter(app.world()).all(|p| p.tip().is_some()));
}

/// Trampling and cutting too: a walker that tramples and a mower that cuts, each going
/// round a circle (so the map keeps gaining and forgetting cells), over blades they
/// bend and cut. Once the map has held a lap's cells, a tick allocates nothing more.
#[test]
fn a_running_tick_allocates_nothing_while_tramplers_and_cutters_move() {
    use bevy_grass_wind::trample::{GrassCutter, GrassTrampler, TrampleMap};
    let baseline = baseline(400);
    let mut app = grass_app();
    app.world_mut().spawn(Wind::default().with_wave_speed(4.0));
    spawn_blades(&mut app, 12, 600, |i| 2 + i % 5, Influence::Linear, 1_000);
    let walker = app
        .world_mut()
        .spawn((GrassTrampler::default(), Transform::default()))
        .id();
    let mower = app
        .world_mut()
        .spawn((GrassCutter::default(), Transform::default()))
        .id();
    let mut grass = grass_schedule(&mut app);
    // Round a circle of 4 units every 3 s (the recovery time), the mower half a lap
    // behind, at 60 ticks a second.
    let mut tick = |world: &mut World, i: usize| {
        let t = 1.0 + i as f64 / 60.0;
        *world.resource_mut::<GrassClock>() = GrassClock::Manual(t);
        for (entity, phase) in [(walker, 0.0), (mower, std::f64::consts::PI)] {
            let a = t * std::f64::consts::TAU / 3.0 + phase;
            let at = Vec3::new(4.0 * a.cos() as f32, 0.0, 4.0 * a.sin() as f32);
            *world.get_mut::<GlobalTransform>(entity).expect("placed") =
                GlobalTransform::from_translation(at);
        }
        grass.run(world);
    };
    // Ten laps to fill the map's table, then 400 ticks counted.
    for i in 0..1_800 {
        tick(app.world_mut(), i);
    }
    let cells = app.world().resource::<TrampleMap>().len();
    assert!(cells > 300, "the trail holds {cells} cells");
    let before = allocations();
    for i in 1_800..2_200 {
        tick(app.world_mut(), i);
    }
    let counted = allocations() - before;
    assert_eq!(
        counted, baseline,
        "400 ticks with a trampler and a cutter allocated {counted} times; the schedule \
         alone {baseline}"
    );
    let map = app.world().resource::<TrampleMap>();
    assert!(map.len() > 300, "still trampling: {} cells", map.len());
    let mut poses = app.world_mut().query::<&BladePose>();
    assert!(
        poses
            .iter(app.world())
            .all(|p| p.tip().is_some_and(|t| t.is_finite()))
    );
}

/// A GPU field's systems too: its build, its chunks near a camera, the winds' and the
/// trample map's uploads for the renderer, anchors. A tick hands the renderer fresh
/// buffers, so it allocates a few times (21 a tick when this was written), but no more
/// for a 4 km field than for an 80 m one: what a tick allocates does not grow with the
/// field's blades.
#[test]
fn a_tick_with_a_gpu_field_allocates_a_few_times_whatever_its_size() {
    use bevy_grass_wind::field::GrassField;
    use bevy_grass_wind::trample::GrassTrampler;
    let baseline = baseline(400);
    let counts: Vec<u64> = [40.0f32, 2_000.0]
        .iter()
        .map(|&half| {
            init_pools();
            let mut app = App::new();
            app.add_plugins(
                grass_wind_tests::windowless_plugins().set(bevy::render::RenderPlugin {
                    render_creation: bevy::render::settings::WgpuSettings {
                        backends: None,
                        ..default()
                    }
                    .into(),
                    ..default()
                }),
            )
            .add_plugins(GrassWindPlugin::new(Grass));
            app.world_mut().insert_resource(GrassClock::Manual(0.0));
            app.world_mut().spawn(Wind::default().with_wave_speed(4.0));
            app.world_mut().spawn((
                Camera3d::default(),
                Transform::from_xyz(0.0, 2.0, 5.0).looking_at(Vec3::ZERO, Vec3::Y),
            ));
            // Drawn out to 25 m of the camera, well inside either field.
            let mut field = GrassField::new(Vec2::splat(2.0 * half)).with_density(50.0);
            field.fade_start = Some(20.0);
            field.fade_distance = 5.0;
            app.world_mut().spawn(field);
            app.world_mut()
                .spawn((GrassTrampler::default(), Transform::default()));
            let mut grass = grass_schedule(&mut app);
            count(app.world_mut(), &mut grass, 60, 400)
        })
        .collect();
    let per_tick = |c: u64| c.saturating_sub(baseline) as f64 / 400.0;
    eprintln!(
        "allocations a tick over the schedule's own: {:.2} with an 80 m field, {:.2} with a 4 km one",
        per_tick(counts[0]),
        per_tick(counts[1])
    );
    assert_eq!(counts[0], counts[1], "the same for either size");
    assert!(
        per_tick(counts[0]) <= 32.0,
        "a tick allocates {:.2} times",
        per_tick(counts[0])
    );
}

/// A long session: 1,000 blades (a few with attachments) and three winds (one with
/// spatial waves and two layers, one local and radial, one local box with falloff),
/// `ticks` ticks with the clock stepped by hand at 60 per second: no allocation after
/// the warm-up, and no NaN in any pose, checked every 1,000 ticks and at the end.
fn soak(ticks: usize) {
    let baseline = baseline(1_000);

    let mut app = grass_app();
    let mut waves = Wind::default().with_wave_speed(6.0);
    waves.noise = WindNoise {
        layers: vec![
            NoiseLayer::new(0.7, 0.9).expect("a layer"),
            NoiseLayer::new(0.3, 0.2).expect("a layer"),
        ],
    };
    app.world_mut().spawn(waves);
    app.world_mut().spawn((
        Wind::steady(0.8).with_region(WindRegion::sphere(4.0, 1.5).with_radial(true)),
        Transform::from_xyz(2.0, 0.0, 1.0),
    ));
    app.world_mut().spawn((
        Wind::steady(0.5)
            .with_direction(Vec3::new(0.0, 0.0, 1.0))
            .with_region(WindRegion::cuboid(Vec3::new(6.0, 4.0, 6.0), 1.0)),
        Transform::from_xyz(-4.0, 0.0, -2.0),
    ));
    spawn_blades(
        &mut app,
        23,
        1_000,
        |i| 1 + i % 12,
        Influence::PowerPlusLinear(1.5),
        100,
    );
    let mut grass = grass_schedule(&mut app);
    let world = app.world_mut();
    let mut poses = world.query::<&BladePose>();
    let mut places = world.query_filtered::<&GlobalTransform, With<BladeAttachment>>();
    let mut check = |world: &World, tick: usize| {
        for pose in poses.iter(world) {
            assert!(
                pose.joints().iter().all(|j| j.is_finite()),
                "tick {tick}: a pose is not finite"
            );
            assert!(pose.tip().is_some(), "tick {tick}: a blade has no pose");
        }
        for place in places.iter(world) {
            assert!(
                place.translation().is_finite(),
                "tick {tick}: an attachment"
            );
        }
    };
    let warm = 5;
    for i in 0..warm {
        *world.resource_mut::<GrassClock>() = GrassClock::Manual(i as f64 / 60.0);
        grass.run(world);
    }
    let mut extra = 0;
    for block in 0..ticks / 1_000 {
        let before = allocations();
        for i in 0..1_000 {
            let tick = warm + block * 1_000 + i;
            *world.resource_mut::<GrassClock>() = GrassClock::Manual(tick as f64 / 60.0);
            grass.run(world);
        }
        extra += (allocations() - before).saturating_sub(baseline);
        check(world, warm + (block + 1) * 1_000);
    }
    assert_eq!(
        extra, 0,
        "{ticks} ticks allocated {extra} times more than the schedule alone"
    );
}

#[test]
fn a_long_session_stays_finite_and_allocates_nothing() {
    soak(100_000);
}

/// Ten times longer: run with `--ignored` (a few minutes).
#[test]
#[ignore]
fn a_very_long_session_stays_finite_and_allocates_nothing() {
    soak(1_000_000);
}

/// Allocations per tick on every thread of the process, at `blades` blades and
/// `attachments` attachments (more than the thresholds that send poses and attachments
/// to the task pool), over 200 ticks after 5.
fn allocations_per_tick_at(blades: u32, attachments: u32) -> f64 {
    let mut app = grass_app();
    app.world_mut().spawn(Wind::default().with_wave_speed(4.0));
    app.world_mut().spawn((
        Wind::steady(0.6).with_region(WindRegion::sphere(5.0, 1.0).with_radial(true)),
        Transform::from_xyz(2.0, 0.0, 1.0),
    ));
    spawn_blades(
        &mut app,
        5,
        blades,
        |i| 2 + i % 9,
        Influence::Power(1.5),
        blades / attachments,
    );
    let mut grass = grass_schedule(&mut app);
    let runs = 200;
    let counted = count_with(
        || ALL_ALLOCATIONS.load(Ordering::Relaxed),
        app.world_mut(),
        &mut grass,
        5,
        runs,
    );
    let mut poses = app.world_mut().query::<&BladePose>();
    assert!(poses.iter(app.world()).all(|p| p.tip().is_some()));
    counted as f64 / runs as f64
}

/// At scale, where poses and attachments are shared out to the task pool, a tick
/// allocates on every thread only what Bevy's task scopes do for their tasks: a few a
/// task, and the tasks stop growing at four a pool thread for each table of blades
/// (blades with attachments are a table of their own), so the count is the same for
/// 80,000 blades and 32,000 attachments as for 160,000 and 64,000; nothing per blade.
/// Counted on all threads, so it runs in a process of its own (this test alone).
#[test]
fn ticks_at_scale_allocate_a_few_times_a_task_on_all_threads() {
    if !grass_wind_tests::in_own_process(
        "alloc::ticks_at_scale_allocate_a_few_times_a_task_on_all_threads",
    ) {
        return;
    }
    init_pools();
    let threads = bevy::tasks::ComputeTaskPool::get().thread_num();
    let baseline = {
        let mut world = World::new();
        world.insert_resource(GrassClock::Manual(0.0));
        let mut empty = Schedule::new(Grass);
        empty.set_executor(SingleThreadedExecutor::new());
        empty.add_systems(|| {});
        count_with(
            || ALL_ALLOCATIONS.load(Ordering::Relaxed),
            &mut world,
            &mut empty,
            5,
            200,
        ) as f64
            / 200.0
    };
    let at = [(5_000, 2_000), (80_000, 32_000), (160_000, 64_000)];
    let counts: Vec<f64> = at
        .iter()
        .map(|&(b, a)| allocations_per_tick_at(b, a))
        .collect();
    eprintln!(
        "allocations per tick on all threads ({threads} pool threads), by (blades, \
         attachments): {:?}; the schedule alone {baseline}",
        at.iter().zip(&counts).collect::<Vec<_>>()
    );
    // Nothing per blade or per attachment: twice the work past the tasks' cap, the
    // same count.
    assert!(
        (counts[2] - counts[1]).abs() <= 1.0,
        "allocations grow with the blades: {counts:?} a tick"
    );
    // A few for each task a scope spawns (at most four a thread, for poses and for
    // attachments), nothing more.
    for c in &counts {
        assert!(
            c - baseline <= 16.0 * threads as f64,
            "{c} allocations a tick with {threads} threads"
        );
    }
}
