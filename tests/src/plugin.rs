//! The plugin in headless apps, held to an independent implementation of MODEL.md.

use bevy::app::{TaskPoolOptions, TaskPoolPlugin};
use bevy::ecs::schedule::{LogLevel, ScheduleBuildSettings};
use bevy::prelude::*;
use bevy_grass_wind::prelude::*;
use grass_wind_tests::*;

const STEP: f64 = 1.0 / 60.0;

fn linear(s: f64) -> f64 {
    s
}

fn app() -> App {
    headless_app(STEP, GrassWindPlugin::default())
}

fn pose(app: &App, e: Entity) -> &BladePose {
    app.world().get::<BladePose>(e).expect("a blade has a pose")
}

#[test]
fn seed_model_through_the_ecs_at_many_ticks() {
    let mut app = app();
    app.world_mut().spawn(Wind::default());
    let mut rng = Rng(7);
    let mut blades = Vec::new();
    for _ in 0..40 {
        let h = rng.range(0.1, 3.0);
        let n = rng.range(1.0, 33.0) as u32;
        let p = rng.range(0.5, 4.0);
        let kind = (rng.unit() * 3.0) as u32;
        let root = Vec3::new(
            rng.range(-50.0, 50.0) as f32,
            rng.range(-2.0, 2.0) as f32,
            rng.range(-50.0, 50.0) as f32,
        );
        let influence = match kind {
            0 => Influence::Linear,
            1 => Influence::Power(p as f32),
            _ => Influence::PowerPlusLinear(p as f32),
        };
        let e = app
            .world_mut()
            .spawn((
                Blade::new(h as f32, n).with_influence(influence),
                Transform::from_translation(root),
            ))
            .id();
        blades.push((e, h as f32, n, kind, p as f32, root));
    }
    for tick in 0..200 {
        app.update();
        let t = elapsed(&app);
        // The first update has no delta yet; after it, time steps by STEP.
        assert!((t - STEP * f64::from(tick)).abs() < 1e-6, "time {t}");
        let w = omega(t);
        for &(e, h, n, kind, p, root) in &blades {
            let p = f64::from(p);
            let inf: Box<dyn Fn(f64) -> f64> = match kind {
                0 => Box::new(linear),
                1 => Box::new(move |s: f64| s.powf(p)),
                _ => Box::new(move |s: f64| s.powf(p) + s),
            };
            let want = joints_world(
                root,
                Vec3::X,
                Vec3::Y,
                &joints_2d(f64::from(h), n, &*inf, 1.0, w),
            );
            assert_joints(
                pose(&app, e).joints(),
                &want,
                1e-5 * h.max(1.0),
                &format!("tick {tick}"),
            );
            assert_eq!(pose(&app, e).segments().len(), n as usize);
        }
    }
}

#[test]
fn segment_transforms_start_at_their_joint_and_point_along_the_segment() {
    let mut app = app();
    app.world_mut()
        .spawn(Wind::default().with_direction(Vec3::new(1.0, 0.0, 2.0)));
    let e = app
        .world_mut()
        .spawn((Blade::new(1.5, 6), Transform::from_xyz(1.0, 0.0, -2.0)))
        .id();
    for _ in 0..30 {
        app.update();
        let pose = pose(&app, e);
        for (i, seg) in pose.segments().iter().enumerate() {
            let (a, b) = (pose.joints()[i], pose.joints()[i + 1]);
            assert!((seg.translation - a).length() < 1e-6);
            assert!((seg.rotation * Vec3::Y - (b - a).normalize()).length() < 1e-5);
        }
    }
}

#[test]
fn no_wind_means_straight_blades() {
    let mut app = app();
    let e = app
        .world_mut()
        .spawn((Blade::new(2.0, 4), Transform::from_xyz(3.0, 1.0, 0.0)))
        .id();
    app.update();
    let want: Vec<Vec3> = (0..=4)
        .map(|i| Vec3::new(3.0, 1.0 + i as f32 * 0.5, 0.0))
        .collect();
    assert_joints(pose(&app, e).joints(), &want, 1e-6, "calm");
}

#[test]
fn pause_and_time_scale_follow_virtual_time() {
    let mut app = app();
    app.world_mut().spawn(Wind::default());
    let e = app.world_mut().spawn(Blade::new(1.0, 8)).id();
    for _ in 0..10 {
        app.update();
    }
    let before = pose(&app, e).joints().to_vec();
    let t0 = elapsed(&app);
    app.world_mut().resource_mut::<Time<Virtual>>().pause();
    for _ in 0..10 {
        app.update();
    }
    assert_eq!(elapsed(&app), t0);
    assert_eq!(pose(&app, e).joints(), &before[..]);
    let mut time = app.world_mut().resource_mut::<Time<Virtual>>();
    time.unpause();
    time.set_relative_speed_f64(2.0);
    app.update();
    let t1 = elapsed(&app);
    assert!((t1 - (t0 + 2.0 * STEP)).abs() < 1e-9, "{t1}");
    let want = joints_world(
        Vec3::ZERO,
        Vec3::X,
        Vec3::Y,
        &joints_2d(1.0, 8, &linear, 1.0, omega(t1)),
    );
    assert_joints(pose(&app, e).joints(), &want, 1e-5, "after speed-up");
}

#[test]
fn manual_clock_drives_the_wind() {
    let mut app = app();
    app.world_mut().spawn(Wind::default());
    let e = app.world_mut().spawn(Blade::new(1.0, 8)).id();
    for t in [86400.5, -2.3, 1.25, 3600.0 * 5.0 + 0.1] {
        app.insert_resource(GrassClock::Manual(t));
        app.update();
        let want = joints_world(
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            &joints_2d(1.0, 8, &linear, 1.0, omega(t)),
        );
        assert_joints(pose(&app, e).joints(), &want, 1e-5, &format!("t = {t}"));
        assert_eq!(app.world().resource::<WindFrame>().time(), t);
    }
}

#[test]
fn spatial_waves_delay_the_pose_by_distance_over_speed() {
    let mut app = app();
    let d = Vec3::new(3.0, 0.0, 4.0) / 5.0;
    let c = 7.0;
    app.world_mut()
        .spawn(Wind::default().with_direction(d).with_wave_speed(c));
    let roots = [
        Vec3::ZERO,
        Vec3::new(10.0, 0.0, 0.0),
        Vec3::new(-3.0, 0.0, 25.0),
        Vec3::new(200.0, 0.0, 80.0),
    ];
    let blades: Vec<Entity> = roots
        .iter()
        .map(|&r| {
            app.world_mut()
                .spawn((Blade::new(1.0, 8), Transform::from_translation(r)))
                .id()
        })
        .collect();
    for _ in 0..60 {
        app.update();
        let t = elapsed(&app);
        for (&e, &r) in blades.iter().zip(&roots) {
            let felt = t - f64::from(r.dot(d)) / c;
            let want = joints_world(r, d, Vec3::Y, &joints_2d(1.0, 8, &linear, 1.0, omega(felt)));
            assert_joints(pose(&app, e).joints(), &want, 2e-5, &format!("root {r}"));
        }
    }
}

#[test]
fn two_winds_add_as_vectors() {
    let mut app = app();
    app.world_mut().spawn(Wind::steady(0.6));
    app.world_mut()
        .spawn(Wind::steady(0.8).with_direction(Vec3::Z));
    app.world_mut().spawn(
        Wind::steady(0.2)
            .with_direction(Vec3::NEG_X)
            .with_strength(0.5),
    );
    let e = app.world_mut().spawn(Blade::new(1.0, 5)).id();
    app.update();
    // 0.6 X + 0.8 Z − 0.1 X = (0.5, 0, 0.8), length < 1: no clamp.
    let v = Vec3::new(0.5, 0.0, 0.8);
    let want = joints_world(
        Vec3::ZERO,
        v.normalize(),
        Vec3::Y,
        &joints_2d(1.0, 5, &linear, 1.0, f64::from(v.length())),
    );
    assert_joints(pose(&app, e).joints(), &want, 1e-5, "sum");
    assert!((pose(&app, e).bend() - v).length() < 1e-6);

    // A stronger sum is clamped to length 1.
    app.world_mut()
        .spawn(Wind::steady(1.0).with_direction(Vec3::Z));
    app.update();
    let v = Vec3::new(0.5, 0.0, 1.8).normalize();
    let want = joints_world(
        Vec3::ZERO,
        v,
        Vec3::Y,
        &joints_2d(1.0, 5, &linear, 1.0, 1.0),
    );
    assert_joints(pose(&app, e).joints(), &want, 1e-5, "clamped sum");
}

#[test]
fn local_wind_falls_off_toward_its_edge() {
    let mut app = app();
    // A fan at (10, 0, 0): full strength within 2 of its centre, fading to 0 at 6.
    app.world_mut().spawn((
        Wind::steady(1.0).with_region(WindRegion::sphere(6.0, 4.0)),
        Transform::from_xyz(10.0, 0.0, 0.0),
    ));
    let cases = [
        (10.0, 1.0),
        (11.5, 1.0),
        (14.0, 0.5),
        (16.5, 0.0),
        (0.0, 0.0),
    ];
    let blades: Vec<Entity> = cases
        .iter()
        .map(|&(x, _)| {
            app.world_mut()
                .spawn((Blade::new(1.0, 4), Transform::from_xyz(x, 0.0, 0.0)))
                .id()
        })
        .collect();
    app.update();
    for (&e, &(x, w)) in blades.iter().zip(&cases) {
        let want = joints_world(
            Vec3::new(x, 0.0, 0.0),
            Vec3::X,
            Vec3::Y,
            &joints_2d(1.0, 4, &linear, 1.0, w),
        );
        assert_joints(pose(&app, e).joints(), &want, 1e-5, &format!("x = {x}"));
    }
}

#[test]
fn radial_wind_parts_the_grass() {
    let mut app = app();
    app.world_mut().spawn((
        Wind::steady(1.0).with_region(WindRegion::sphere(5.0, 0.0).radial()),
        Transform::from_xyz(0.0, 0.0, 0.0),
    ));
    let dirs = [Vec3::X, Vec3::NEG_X, Vec3::Z, Vec3::new(-0.6, 0.0, -0.8)];
    let blades: Vec<Entity> = dirs
        .iter()
        .map(|&d| {
            app.world_mut()
                .spawn((Blade::new(1.0, 4), Transform::from_translation(d * 2.0)))
                .id()
        })
        .collect();
    app.update();
    for (&e, &d) in blades.iter().zip(&dirs) {
        let tip = pose(&app, e).tip().expect("posed");
        let lean = (tip - d * 2.0).with_y(0.0);
        assert!(lean.normalize().dot(d) > 0.999, "blade at {d} leans {lean}");
    }
}

#[test]
fn attachments_follow_the_tip_and_segments() {
    let mut app = app();
    app.world_mut().spawn(Wind::default());
    let blade = app
        .world_mut()
        .spawn((Blade::new(1.0, 8), Transform::from_xyz(1.0, 0.0, 1.0)))
        .id();
    let flower = app.world_mut().spawn(BladeAttachment::tip(blade)).id();
    let mid = app
        .world_mut()
        .spawn(BladeAttachment::segment(blade, 3).along(0.5))
        .id();
    for _ in 0..30 {
        app.update();
        let pose = pose(&app, blade);
        let tip = pose.tip().expect("posed");
        let t = app.world().get::<Transform>(flower).expect("flower");
        assert!((t.translation - tip).length() < 1e-6);
        assert_eq!(t.rotation, pose.segments()[7].rotation);
        let g = app.world().get::<GlobalTransform>(flower).expect("flower");
        assert!(
            (g.translation() - tip).length() < 1e-6,
            "global follows the same frame"
        );
        let m = app.world().get::<Transform>(mid).expect("mid");
        let want = (pose.joints()[3] + pose.joints()[4]) / 2.0;
        assert!((m.translation - want).length() < 1e-6);
    }
}

#[test]
fn a_blade_on_a_tilted_parent_bends_in_its_own_frame() {
    let mut app = app();
    app.world_mut()
        .spawn(Wind::steady(0.7).with_direction(Vec3::Z));
    let tilt = Quat::from_rotation_z(0.5);
    let parent = app
        .world_mut()
        .spawn(Transform::from_xyz(0.0, 2.0, 0.0).with_rotation(tilt))
        .id();
    let blade = app
        .world_mut()
        .spawn((
            Blade::new(1.0, 6),
            Transform::from_xyz(0.0, 1.0, 0.0),
            ChildOf(parent),
        ))
        .id();
    app.update();
    let up = tilt * Vec3::Y;
    let root = Vec3::new(0.0, 2.0, 0.0) + up;
    // Z is across the tilted up axis (the tilt is about Z), so the blade bends along Z.
    let want = joints_world(root, Vec3::Z, up, &joints_2d(1.0, 6, &linear, 1.0, 0.7));
    assert_joints(pose(&app, blade).joints(), &want, 1e-5, "tilted");
}

#[test]
fn a_moved_blade_is_posed_where_it_is_this_frame() {
    let mut app = app();
    app.world_mut().spawn(Wind::default());
    let e = app.world_mut().spawn(Blade::new(1.0, 8)).id();
    app.add_systems(
        Update,
        move |mut q: Query<&mut Transform, With<Blade>>, mut n: Local<f32>| {
            *n += 1.0;
            for mut t in &mut q {
                t.translation = Vec3::new(*n, 0.0, -*n);
            }
        },
    );
    for k in 1..=5 {
        app.update();
        assert_eq!(
            pose(&app, e).joints()[0],
            Vec3::new(k as f32, 0.0, -(k as f32))
        );
    }
}

#[test]
fn stiffness_scales_the_angles() {
    let mut app = app();
    app.world_mut().spawn(Wind::default());
    let e = app
        .world_mut()
        .spawn(Blade::new(1.0, 8).with_stiffness(0.4))
        .id();
    for _ in 0..20 {
        app.update();
        let want = joints_world(
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            &joints_2d(1.0, 8, &linear, 0.4, omega(elapsed(&app))),
        );
        assert_joints(pose(&app, e).joints(), &want, 1e-5, "stiff");
    }
}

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
