//! The plugin's systems in headless apps: faults, schedule ambiguities, parallel chunks
//! and lanes, the two solvers, and no work when nothing changed.

use crate::common::*;
use bevy::app::{TaskPoolOptions, TaskPoolPlugin};
use bevy::ecs::schedule::{LogLevel, ScheduleBuildSettings};
use bevy::prelude::*;
use bevy_grass_wind::BladeFault;
use bevy_grass_wind::prelude::*;

use crate::plugin::{STEP, app, linear, pose};

#[test]
fn invalid_blades_and_winds_are_reported_and_stay_finite() {
    let mut app = app();
    app.world_mut().spawn(Wind::default());
    app.world_mut()
        .spawn(Wind::default().with_direction(Vec3::ZERO));
    app.world_mut()
        .spawn(Wind::default().with_strength(f64::NAN));
    let bad = [
        Blade::new(f32::NAN, 8),
        Blade::new(1.0, 0),
        Blade::new(-1.0, 4),
        Blade::new(1.0, 4).with_influence(Influence::Power(f32::NAN)),
        Blade::new(1.0, 4).with_stiffness(0.0),
        Blade::new(1.0, u32::MAX),
    ];
    let bad: Vec<Entity> = bad
        .into_iter()
        .map(|b| app.world_mut().spawn(b).id())
        .collect();
    let nan_root = app
        .world_mut()
        .spawn((Blade::new(1.0, 4), Transform::from_xyz(f32::NAN, 0.0, 0.0)))
        .id();
    let good = app.world_mut().spawn(Blade::new(1.0, 8)).id();
    for _ in 0..5 {
        app.update();
    }
    for &e in &bad {
        let p = pose(&app, e);
        assert!(p.fault().is_some(), "{e} should be reported");
        assert!(p.joints().iter().all(|j| j.is_finite()));
        assert!(
            p.segments()
                .iter()
                .all(|s| s.translation.is_finite() && s.rotation.is_finite())
        );
        for j in p.joints() {
            assert_eq!((j.x, j.z), (0.0, 0.0), "left straight");
        }
    }
    // The fault says which value and whether the blade could still stand.
    let field = |e: Entity| pose(&app, e).fault().map(|f| f.error().field.clone());
    assert_eq!(field(bad[0]).as_deref(), Some("height"));
    assert_eq!(field(bad[1]).as_deref(), Some("segments"));
    assert_eq!(field(bad[3]).as_deref(), Some("influence.p"));
    assert_eq!(field(bad[4]).as_deref(), Some("stiffness"));
    assert!(matches!(
        pose(&app, bad[0]).fault(),
        Some(BladeFault::RootOnly(_))
    ));
    assert!(matches!(
        pose(&app, bad[4]).fault(),
        Some(BladeFault::Straight(_))
    ));
    // The blades with usable height and segments stand straight at full height.
    assert_eq!(pose(&app, bad[3]).tip(), Some(Vec3::Y));
    assert_eq!(pose(&app, bad[4]).tip(), Some(Vec3::Y));
    assert!(pose(&app, nan_root).joints().is_empty());
    // The valid wind still blows on the valid blade; the invalid winds are left out.
    let want = joints_world(
        Vec3::ZERO,
        Vec3::X,
        Vec3::Y,
        &joints_2d(1.0, 8, &linear, 1.0, omega(elapsed(&app))),
    );
    assert_joints(pose(&app, good).joints(), &want, 1e-5, "good blade");
    assert_eq!(app.world().resource::<WindFrame>().winds().len(), 1);
}

#[test]
fn the_plugin_adds_no_ambiguities() {
    init_pools();
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, TransformPlugin, GrassWindPlugin::default()));
    app.edit_schedule(PostUpdate, |s| {
        s.set_build_settings(ScheduleBuildSettings {
            ambiguity_detection: LogLevel::Error,
            ..default()
        });
    });
    app.world_mut().spawn(Wind::default());
    let b = app.world_mut().spawn(Blade::new(1.0, 8)).id();
    app.world_mut().spawn(BladeAttachment::tip(b));
    app.finish();
    app.cleanup();
    // A schedule with an ambiguity fails to build with LogLevel::Error, which panics.
    app.update();
    app.update();
}

#[test]
fn poses_in_parallel_chunks_and_lanes_are_the_bits_of_one_blade_at_a_time() {
    // The compute pool is one per process (four threads in these tests, see
    // `init_pools`), so the plugin's parallel, lane-at-a-time poses are held to the
    // single-blade path `WindFrame::pose_at` runs, bit for bit, over several chunks,
    // curves and segment counts, with spatial waves.
    let mut app = app();
    app.world_mut().spawn(Wind::default().with_wave_speed(3.0));
    let mut rng = Rng(99);
    let blades: Vec<Entity> = (0..3000u32)
        .map(|i| {
            let root = Vec3::new(
                rng.range(-30.0, 30.0) as f32,
                0.0,
                rng.range(-30.0, 30.0) as f32,
            );
            let blade = Blade::new(rng.range(0.3, 1.5) as f32, 3 + i % 7)
                .with_stiffness(rng.range(0.3, 1.0) as f32);
            let blade = if i % 3 == 0 {
                blade.with_influence(Influence::PowerPlusLinear(1.7))
            } else {
                blade
            };
            app.world_mut()
                .spawn((
                    blade,
                    Transform::from_translation(root)
                        .with_rotation(Quat::from_rotation_y(rng.range(0.0, 6.0) as f32)),
                ))
                .id()
        })
        .collect();
    for _ in 0..10 {
        app.update();
        let frame = app.world().resource::<WindFrame>();
        for &e in &blades {
            let blade = app.world().get::<Blade>(e).expect("blade");
            let transform = app.world().get::<GlobalTransform>(e).expect("transform");
            let alone = frame.pose_at(blade, transform, frame.time());
            assert_eq!(pose(&app, e).joints(), alone.joints(), "{e}");
        }
    }
}

#[test]
fn wind_at_and_pose_at_give_the_systems_numbers() {
    let mut app = app();
    app.world_mut().spawn(Wind::default().with_wave_speed(5.0));
    app.world_mut()
        .spawn(Wind::steady(0.3).with_direction(Vec3::Z));
    let blade = Blade::new(1.2, 7).with_influence(Influence::Power(1.5));
    let e = app
        .world_mut()
        .spawn((blade.clone(), Transform::from_xyz(4.0, 0.0, -6.0)))
        .id();
    for _ in 0..20 {
        app.update();
        let frame = app.world().resource::<WindFrame>();
        let gt = app.world().get::<GlobalTransform>(e).expect("transform");
        let asked = frame.pose_at(&blade, gt, frame.time());
        assert_eq!(asked.joints(), pose(&app, e).joints());
        assert_eq!(asked.segments(), pose(&app, e).segments());
        assert_eq!(
            frame.wind_at(gt.translation(), frame.time()),
            pose(&app, e).bend()
        );
    }
}

#[test]
fn fast_and_reference_solvers_agree_within_the_bound() {
    let run = |solver: Solver| {
        let mut app = app();
        app.insert_resource(GrassWindSettings { solver });
        app.world_mut().spawn(Wind::default().with_wave_speed(4.0));
        app.world_mut()
            .spawn(Wind::steady(0.3).with_direction(Vec3::Z));
        let mut rng = Rng(5);
        let blades: Vec<(Entity, f32)> = (0..300)
            .map(|_| {
                let h = rng.range(0.1, 4.0) as f32;
                let n = rng.range(1.0, 40.0) as u32;
                let inf = match (rng.unit() * 3.0) as u32 {
                    0 => Influence::Linear,
                    1 => Influence::Power(rng.range(0.5, 3.0) as f32),
                    _ => Influence::PowerPlusLinear(rng.range(0.5, 3.0) as f32),
                };
                let root = Vec3::new(
                    rng.range(-20.0, 20.0) as f32,
                    0.0,
                    rng.range(-20.0, 20.0) as f32,
                );
                let tilt = Quat::from_rotation_x(rng.range(-0.5, 0.5) as f32);
                let blade = Blade::new(h, n)
                    .with_influence(inf)
                    .with_stiffness(rng.range(0.2, 1.0) as f32);
                let e = app
                    .world_mut()
                    .spawn((blade, Transform::from_translation(root).with_rotation(tilt)))
                    .id();
                (e, h)
            })
            .collect();
        let mut out = Vec::new();
        for _ in 0..30 {
            app.update();
            out.push(
                blades
                    .iter()
                    .map(|&(e, h)| (pose(&app, e).joints().to_vec(), h))
                    .collect::<Vec<_>>(),
            );
        }
        out
    };
    let (fast, reference) = (run(Solver::Fast), run(Solver::Reference));
    for (f_tick, r_tick) in fast.iter().zip(&reference) {
        for ((f, h), (r, _)) in f_tick.iter().zip(r_tick) {
            // The bound per unit length, summed over the blade, plus f32 rounding of
            // positions some tens of units from the origin.
            assert_joints(
                f,
                r,
                grass_wind::batch::SEGMENT_ERROR_BOUND * h + 2e-5,
                "fast vs reference",
            );
        }
    }
}

/// Counts the poses rewritten (marked changed) in the last update.
#[derive(Resource, Default)]
struct Rewritten(usize);

fn count_rewritten(q: Query<(), Changed<BladePose>>, mut n: ResMut<Rewritten>) {
    n.0 = q.iter().count();
}

#[test]
fn no_work_while_paused_or_calm() {
    let mut app = app();
    app.init_resource::<Rewritten>();
    app.add_systems(Last, count_rewritten);
    app.world_mut().spawn(Wind::default());
    for i in 0..50 {
        app.world_mut()
            .spawn((Blade::new(1.0, 8), Transform::from_xyz(i as f32, 0.0, 0.0)));
    }
    app.update();
    app.update();
    assert_eq!(
        app.world().resource::<Rewritten>().0,
        50,
        "the wind moves every blade"
    );
    app.world_mut().resource_mut::<Time<Virtual>>().pause();
    app.update();
    app.update();
    assert_eq!(
        app.world().resource::<Rewritten>().0,
        0,
        "paused: no pose rewritten"
    );
    // One blade moved while paused: only it is posed again.
    let mut q = app
        .world_mut()
        .query_filtered::<&mut Transform, With<Blade>>();
    if let Some(mut t) = q.iter_mut(app.world_mut()).next() {
        t.translation.z = 5.0;
    }
    app.update();
    assert_eq!(
        app.world().resource::<Rewritten>().0,
        1,
        "only the moved blade"
    );
    app.world_mut().resource_mut::<Time<Virtual>>().unpause();

    // A steady wind (no layers) needs no work while time runs, once it is applied.
    let mut winds = app.world_mut().query_filtered::<Entity, With<Wind>>();
    let wind = winds.iter(app.world()).next().expect("a wind");
    app.world_mut().entity_mut(wind).insert(Wind::steady(0.5));
    app.update();
    assert_eq!(
        app.world().resource::<Rewritten>().0,
        50,
        "the new wind applies"
    );
    app.update();
    app.update();
    assert_eq!(
        app.world().resource::<Rewritten>().0,
        0,
        "a steady wind: nothing to do"
    );
}

#[test]
fn thousands_of_mixed_blades_in_parallel_chunks_match_the_model() {
    // More blades than one task takes, in runs and interleavings of two curves and N,
    // with faulty blades among them: every lane group and chunk boundary is crossed.
    init_pools();
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins.set(TaskPoolPlugin {
            task_pool_options: TaskPoolOptions::with_num_threads(4),
        }),
        TransformPlugin,
        GrassWindPlugin::default(),
    ))
    .insert_resource(bevy::time::TimeUpdateStrategy::ManualDuration(
        std::time::Duration::from_secs_f64(STEP),
    ));
    app.world_mut().spawn(Wind::default());
    let mut rng = Rng(2024);
    let mut blades = Vec::new();
    for i in 0..5000u32 {
        // Runs of 13 of one kind, then single blades of alternating kinds.
        let kind = if i < 2600 { (i / 13) % 2 } else { i % 2 };
        let faulty = i % 97 == 0;
        let h = rng.range(0.2, 2.0) as f32;
        let k = rng.range(0.3, 1.0) as f32;
        let blade = match kind {
            0 => Blade::new(h, 8),
            _ => Blade::new(h, 5).with_influence(Influence::Power(2.0)),
        }
        .with_stiffness(if faulty { -1.0 } else { k });
        let root = Vec3::new(
            rng.range(-80.0, 80.0) as f32,
            0.0,
            rng.range(-80.0, 80.0) as f32,
        );
        let e = app
            .world_mut()
            .spawn((blade, Transform::from_translation(root)))
            .id();
        blades.push((e, h, kind, if faulty { 0.0 } else { k }, root));
    }
    for tick in 0..6 {
        app.update();
        let w = omega(elapsed(&app));
        for &(e, h, kind, k, root) in &blades {
            let (n, inf): (u32, &dyn Fn(f64) -> f64) = match kind {
                0 => (8, &linear),
                _ => (5, &|s: f64| s.powf(2.0)),
            };
            let want = joints_world(
                root,
                Vec3::X,
                Vec3::Y,
                &joints_2d(f64::from(h), n, inf, f64::from(k), w),
            );
            let got = pose(&app, e);
            assert_joints(
                got.joints(),
                &want,
                1e-5 * h.max(1.0),
                &format!("tick {tick}, {e}"),
            );
            assert_eq!(got.fault().is_some(), k == 0.0);
            assert_eq!(got.segments().len(), n as usize);
        }
    }
}
