//! Every drawn joint of every field blade, now and the frame before, is the oracle's,
//! with no CPU blade anywhere, and the blades the GPU makes are the CPU's.

use bevy::prelude::*;
use bevy_grass_wind::field::{BladeId, FieldLayout, GrassField};
use bevy_grass_wind::prelude::*;

use super::{FrameBytes, Gpu, field_app, field_app_in, oracle_joints, same_blade, winds};
use crate::common::oracle;
use bevy::core_pipeline::prepass::MotionVectorPrepass;
use bevy_grass_wind::field::{FieldSlots, instance_bytes};

#[test]
fn every_drawn_joint_is_the_model_with_no_cpu_blade_anywhere() {
    let Some(gpu) =
        Gpu::for_test("gpu::joints::every_drawn_joint_is_the_model_with_no_cpu_blade_anywhere")
    else {
        return;
    };
    let models: Vec<oracle::ModelWind> = winds().into_iter().map(|(_, _, w)| w).collect();
    for t in [0.0, 1.25, 86_400.0, 1e7] {
        let (mut app, fields) = field_app(t);
        let world = app.world_mut();
        let cpu_blades = world
            .query_filtered::<(), With<Blade>>()
            .iter(world)
            .count();
        assert_eq!(cpu_blades, 0, "no CPU blade stretches the tables");
        let world = app.world();
        assert_eq!(world.resource::<WindFrame>().time(), t);
        let (mut worst, mut blades, mut bent) = (0.0f32, 0, 0);
        let mut exact = (0usize, 0usize);
        for &field in &fields {
            let spec = world.get::<GrassField>(field).expect("a field");
            let (segments, curve) = (spec.spec.segments, spec.curve);
            let layout = world.get::<FieldLayout>(field).expect("built");
            let data = layout.blades();
            assert!(data.len() > 100, "{} blades", data.len());
            let drawn = gpu.field_joints(&app, field);
            // The GPU makes the blades the CPU makes, and no other.
            let ids: Vec<BladeId> = data.iter().map(|(id, _)| *id).collect();
            assert_eq!(drawn.ids(), ids, "the GPU's blades are the CPU's");
            for (id, blade) in &data {
                let made = drawn.blade(*id).expect("made");
                same_blade(&made, blade, &mut exact);
            }
            for (id, blade) in &data {
                let k = id;
                let drawn = drawn.joints(*id).expect("drawn");
                let want = oracle_joints(&models, blade, segments, curve, t);
                let h = blade.height;
                // Bent: the tip more than 2.5° off the blade's axis.
                if (want[segments as usize] - want[0])
                    .normalize()
                    .dot(blade.up)
                    < 0.999
                {
                    bent += 1;
                }
                for (i, want) in want.iter().enumerate() {
                    let got = drawn[i];
                    let error = (got - *want).length() / h;
                    worst = worst.max(error);
                    assert!(
                        error <= 1e-4,
                        "t = {t}, field of {segments} segments at {}, blade {k:?} at {}, joint {i}: \
                         drawn {got}, model {want}, {error:e} · H",
                        world
                            .get::<GlobalTransform>(field)
                            .expect("placed")
                            .translation(),
                        blade.root,
                    );
                }
            }
            blades += data.len();
        }
        // The test means something only if the blades really bend.
        assert!(bent > blades / 2, "t = {t}: {bent} of {blades} blades bent");
        eprintln!(
            "t = {t}: worst drawn joint {worst:e} · H from the model over {blades} blades on {}; \
             made blades: {} of {} values bit for bit the CPU's, the rest within 1e-6",
            gpu.adapter, exact.0, exact.1
        );
    }
}

#[test]
fn the_previous_pose_is_the_previous_frames_and_each_blade_is_posed_once() {
    let Some(gpu) = Gpu::for_test(
        "gpu::joints::the_previous_pose_is_the_previous_frames_and_each_blade_is_posed_once",
    ) else {
        return;
    };
    let models: Vec<oracle::ModelWind> = winds().into_iter().map(|(_, _, w)| w).collect();
    // A frame of a quarter second, so the winds move the blades between the two.
    for (then, now) in [(1.0, 1.25), (86_399.75, 86_400.0)] {
        let (mut app, fields) = field_app(then);
        let before = FrameBytes::of(&app);
        *app.world_mut().resource_mut::<GrassClock>() = GrassClock::Manual(now);
        app.update();
        assert_eq!(app.world().resource::<WindFrame>().time(), now);
        let after = FrameBytes::of(&app);
        let (mut worst, mut moved, mut blades) = (0.0f32, 0, 0);
        for &field in &fields {
            let world = app.world();
            let spec = world.get::<GrassField>(field).expect("a field");
            let (segments, curve) = (spec.spec.segments, spec.curve);
            let data = world.get::<FieldLayout>(field).expect("built").blades();
            let two = gpu.field_frames(&app, field, &[before.clone(), after.clone()]);
            // Posed for the first time: the previous pose is this frame's.
            let one = gpu.field_frames(&app, field, std::slice::from_ref(&after));
            for (id, blade) in &data {
                let h = blade.height;
                let want_now = oracle_joints(&models, blade, segments, curve, now);
                let want_then = oracle_joints(&models, blade, segments, curve, then);
                let (got_now, got_then) = (
                    two.joints(*id).expect("drawn"),
                    two.previous(*id).expect("drawn before"),
                );
                for i in 0..=segments as usize {
                    for (what, got, want) in [
                        ("now", got_now[i], want_now[i]),
                        ("then", got_then[i], want_then[i]),
                    ] {
                        let error = (got - want).length() / h;
                        worst = worst.max(error);
                        assert!(
                            error <= 1e-4,
                            "{what} (t = {then} then {now}), blade {id:?} at {}, joint {i}: \
                             drawn {got}, model {want}, {error:e} · H",
                            blade.root
                        );
                    }
                }
                let tip = segments as usize;
                if (want_now[tip] - want_then[tip]).length() > 1e-2 * h {
                    moved += 1;
                }
                assert_eq!(
                    one.previous(*id),
                    one.joints(*id),
                    "blade {id:?}: posed once, its previous pose is its pose"
                );
            }
            blades += data.len();
        }
        assert!(
            moved > blades / 4,
            "{moved} of {blades} tips moved by 1e-2 · H"
        );
        eprintln!(
            "t = {then} then {now}: worst joint now and then {worst:e} · H over {blades} blades \
             ({moved} tips moved over 1e-2 · H) on {}",
            gpu.adapter
        );
    }
}

/// The bytes of a blade's instance in `field`'s slots, from the GPU memory they take.
fn instance_size(app: &App, field: Entity) -> u64 {
    let world = app.world();
    let layout = world.get::<FieldLayout>(field).expect("built");
    let slots = world.get::<FieldSlots>(field).expect("the field's slots");
    let per_chunk = layout.spec.blades_per_chunk();
    let capacity = u64::from(slots.capacity());
    (slots.gpu_bytes(per_chunk) - 4 * capacity) / (capacity * u64::from(per_chunk))
}

#[test]
fn without_motion_vectors_an_instance_keeps_one_pose_and_it_is_the_models() {
    let Some(gpu) = Gpu::for_test(
        "gpu::joints::without_motion_vectors_an_instance_keeps_one_pose_and_it_is_the_models",
    ) else {
        return;
    };
    let models: Vec<oracle::ModelWind> = winds().into_iter().map(|(_, _, w)| w).collect();
    let (then, now) = (1.0, 1.25);
    // No camera asks for motion vectors or reads its blades back.
    let (mut app, fields) = field_app_in(crate::field::windless_app(then, ()));
    let before = FrameBytes::of(&app);
    *app.world_mut().resource_mut::<GrassClock>() = GrassClock::Manual(now);
    app.update();
    let after = FrameBytes::of(&app);
    let (mut worst, mut blades) = (0.0f32, 0);
    for &field in &fields {
        let world = app.world();
        let spec = world.get::<GrassField>(field).expect("a field");
        let (segments, curve) = (spec.spec.segments, spec.curve);
        let layout = world.get::<FieldLayout>(field).expect("built");
        assert!(!layout.previous, "no view needs the previous pose");
        // The buffer holds one pose a blade: the head and N joints of three halves.
        let words = (3 * u64::from(segments)).div_ceil(2);
        assert_eq!(instance_size(&app, field), 28 + 4 * words);
        assert_eq!(instance_size(&app, field), instance_bytes(segments, false));
        let data = layout.blades();
        let two = gpu.field_frames(&app, field, &[before.clone(), after.clone()]);
        assert_eq!(
            two.ids(),
            data.iter().map(|(id, _)| *id).collect::<Vec<BladeId>>(),
            "the GPU's blades are the CPU's"
        );
        for (id, blade) in &data {
            let want = oracle_joints(&models, blade, segments, curve, now);
            let got = two.joints(*id).expect("drawn");
            for i in 0..=segments as usize {
                let error = (got[i] - want[i]).length() / blade.height;
                worst = worst.max(error);
                assert!(
                    error <= 1e-4,
                    "blade {id:?} joint {i}: drawn {}, model {}, {error:e} · H",
                    got[i],
                    want[i]
                );
            }
            // No previous pose is kept: a motion vector is 0, the pose is drawn as now.
            assert_eq!(two.previous(*id), two.joints(*id), "blade {id:?}");
        }
        blades += data.len();
    }
    assert!(blades > 500, "{blades} blades");
    // A camera with a motion-vector prepass: every field is built again with room for
    // the previous pose.
    app.world_mut()
        .spawn((Camera3d::default(), MotionVectorPrepass));
    app.update();
    for &field in &fields {
        let world = app.world();
        let layout = world.get::<FieldLayout>(field).expect("built");
        assert!(layout.previous, "a view needs the previous pose");
        assert_eq!(
            instance_size(&app, field),
            instance_bytes(layout.spec.segments, true)
        );
    }
    eprintln!(
        "one pose a blade: worst joint {worst:e} · H over {blades} blades on {}; 6 segments \
         take {} bytes an instance, {} with the previous pose",
        gpu.adapter,
        instance_bytes(6, false),
        instance_bytes(6, true)
    );
}
