//! The plugin in headless apps, held to an independent implementation of docs/model.md.

use crate::common::*;
use bevy::ecs::schedule::ScheduleLabel;
use bevy::prelude::*;
use bevy_grass_wind::prelude::*;

pub(crate) const STEP: f64 = 1.0 / 60.0;

pub(crate) fn linear(s: f64) -> f64 {
    s
}

pub(crate) fn app() -> App {
    headless_app(STEP, GrassWindPlugin::default())
}

pub(crate) fn pose(app: &App, e: Entity) -> &BladePose {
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
    // A fan at (10, 0, 0): full strength within 2 of its center, fading to 0 at 6.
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
        Wind::steady(1.0).with_region(WindRegion::sphere(5.0, 0.0).with_radial(true)),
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
        .spawn(BladeAttachment::segment(blade, 3).with_along(0.5))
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
fn attachments_are_a_relationship_despawned_with_their_blade() {
    let mut app = app();
    app.world_mut().spawn(Wind::default());
    let blade = app.world_mut().spawn(Blade::new(1.0, 4)).id();
    let other = app.world_mut().spawn(Blade::new(1.0, 4)).id();
    let flowers: Vec<Entity> = (0..3)
        .map(|k| {
            app.world_mut()
                .spawn(BladeAttachment::segment(blade, k))
                .id()
        })
        .collect();
    let elsewhere = app.world_mut().spawn(BladeAttachment::tip(other)).id();
    app.update();
    let listed = app
        .world()
        .get::<bevy_grass_wind::BladeAttachments>(blade)
        .map(|a| a.entities().to_vec());
    assert_eq!(
        listed,
        Some(flowers.clone()),
        "the blade lists its attachments"
    );
    app.world_mut().despawn(blade);
    app.update();
    for flower in flowers {
        assert!(
            app.world().get_entity(flower).is_err(),
            "despawned with the blade"
        );
    }
    assert!(
        app.world().get_entity(elsewhere).is_ok(),
        "another blade's stays"
    );
    let t = app.world().get::<Transform>(elsewhere).expect("moved");
    assert_eq!(Some(t.translation), pose(&app, other).tip());
}

#[test]
fn the_plugin_runs_in_the_schedule_it_is_given() {
    let mut app = headless_app(STEP, GrassWindPlugin::new(Update));
    assert_eq!(
        app.world()
            .resource::<bevy_grass_wind::GrassWindSchedule>()
            .0,
        Update.intern()
    );
    app.world_mut().spawn(Wind::default());
    let blade = app.world_mut().spawn(Blade::new(1.0, 8)).id();
    app.update();
    app.update();
    let want = joints_world(
        Vec3::ZERO,
        Vec3::X,
        Vec3::Y,
        &joints_2d(1.0, 8, &linear, 1.0, omega(elapsed(&app))),
    );
    assert_joints(pose(&app, blade).joints(), &want, 1e-5, "posed in Update");
}

#[test]
fn the_plugin_added_before_the_renderer_says_once_what_to_do() {
    let test = "plugin::the_plugin_added_before_the_renderer_says_once_what_to_do";
    if !crate::common::render_env::vulkan_driver() {
        return crate::common::render_env::not_run(test, crate::common::render_env::NO_DRIVER);
    }
    let said = |before: bool, plugin: GrassWindPlugin| -> Vec<String> {
        let mut app = App::new();
        if before {
            app.add_plugins(plugin.clone());
        }
        app.add_plugins(grass_wind_tests::windowless_plugins());
        if !before {
            app.add_plugins(plugin);
        }
        let (warnings, _guard) = crate::bad_input::Warnings::capture(&mut app);
        app.finish();
        app.cleanup();
        app.update();
        let logged = warnings.logged();
        logged
            .into_iter()
            .filter(|w| w.contains("GrassWindPlugin was added before"))
            .collect()
    };
    let wrong = said(true, GrassWindPlugin::default());
    assert_eq!(wrong.len(), 1, "{wrong:?}");
    assert!(
        wrong[0].contains("add DefaultPlugins before GrassWindPlugin")
            && wrong[0].contains("GrassFieldPlugin"),
        "{}",
        wrong[0]
    );
    assert_eq!(
        wrong[0].trim_matches('"'),
        bevy_grass_wind::FIELDS_AFTER_RENDERER
    );
    assert!(said(false, GrassWindPlugin::default()).is_empty());
    assert!(said(true, GrassWindPlugin::default().without_fields()).is_empty());
}

#[test]
fn the_readback_and_edit_types_are_reflected_and_registered() {
    use bevy_grass_wind::field::{
        DrawnBlade, DrawnBlades, EditAction, GrassBrush, GrassEdit, GrassFieldEdits,
        ReadDrawnBlades,
    };
    use std::any::TypeId;
    let app = crate::field::windless_app(0.0, ());
    let registry = app.world().resource::<AppTypeRegistry>().read();
    let types = [
        ("ReadDrawnBlades", TypeId::of::<ReadDrawnBlades>()),
        ("DrawnBlades", TypeId::of::<DrawnBlades>()),
        ("DrawnBlade", TypeId::of::<DrawnBlade>()),
        ("GrassFieldEdits", TypeId::of::<GrassFieldEdits>()),
        ("GrassEdit", TypeId::of::<GrassEdit>()),
        ("GrassBrush", TypeId::of::<GrassBrush>()),
        ("EditAction", TypeId::of::<EditAction>()),
    ];
    for (name, id) in types {
        assert!(registry.get(id).is_some(), "{name} is not registered");
    }
    // The components reflect as components, as an inspector reads them.
    for (name, id) in &types[..2] {
        assert!(
            registry
                .get_type_data::<bevy::ecs::reflect::ReflectComponent>(*id)
                .is_some(),
            "{name} reflects no component"
        );
    }
}
