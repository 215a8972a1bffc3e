//! GPU fields read back through the plugin's own path: the wind buffers `upload_winds`
//! wrote, each field's settings and ground from its material, the trample map, the field
//! pass's compute shader (`field_pass.wgsl`, which poses each blade once a frame) and the
//! shader function the field draws with (`field_vertex` of `bevy_grass_wind::field`),
//! run in compute passes ([`readback`]). No CPU blade stands anywhere: every joint of
//! every field blade (1 to 32 segments, all three curves, on slopes, under a wind with
//! spatial waves, a radial local wind and a box wind) is held to the oracle crate
//! (MODEL.md's formulas in f64, the hash computed, no table) within 1e-4 · H, at t = 0,
//! 1.25, 86,400 and 10⁷ s, and so is every joint of the previous frame's pose (the motion
//! vectors'). The anchors' CPU twins are held to the same readback, before and after
//! their field moves.
//!
//! It runs on whatever Vulkan driver the machine has (in CI the software one,
//! lavapipe). Without one the test says it did not run; with
//! `GRASS_WIND_REQUIRE_RENDER=1` (which `.ci/run` sets) that is a failure.

mod colors;
mod far;
mod look;
mod readback;
mod thinning;

use crate::common::oracle;
use bevy::prelude::*;
use bevy_grass_wind::field::{
    BladeId, FieldBladeAnchor, FieldCurve, FieldLayout, GrassField, HeightFn,
};
use bevy_grass_wind::grass_wind::gpu::FieldBlade;
use bevy_grass_wind::grass_wind::scatter::{FieldClumps, FieldPatches, FieldSpec};
use bevy_grass_wind::prelude::*;

pub(crate) use readback::{FrameBytes, Gpu, same_blade};

/// The winds of the test: a global wind with spatial waves, a walker's radial sphere
/// and a fan's box; as the plugin's components, and as the oracle's.
pub(crate) fn winds() -> Vec<(Wind, Vec3, oracle::ModelWind)> {
    let direction = Vec3::new(1.0, 0.0, 0.35);
    let walker = Vec3::new(4.0, 0.0, -3.0);
    let fan = Vec3::new(-12.0, 0.0, 10.0);
    let v = crate::common::oracle_point;
    vec![
        (
            Wind::default()
                .with_direction(direction)
                .with_wave_speed(6.0),
            Vec3::ZERO,
            oracle::ModelWind {
                direction: v(direction),
                wave_speed: 6.0,
                ..oracle::ModelWind::default()
            },
        ),
        (
            Wind::steady(0.9).with_region(WindRegion::sphere(6.0, 2.5).radial()),
            walker,
            oracle::ModelWind {
                mean: 0.9,
                layers: vec![],
                origin: v(walker),
                region: Some(oracle::ModelRegion {
                    shape: oracle::ModelShape::Sphere(6.0),
                    falloff: 2.5,
                    radial: true,
                }),
                ..oracle::ModelWind::default()
            },
        ),
        (
            Wind::steady(0.7)
                .with_direction(Vec3::Z)
                .with_strength(0.8)
                .with_region(WindRegion::cuboid(Vec3::new(8.0, 3.0, 5.0), 1.5)),
            fan,
            oracle::ModelWind {
                direction: [0.0, 0.0, 1.0],
                strength: 0.8,
                mean: 0.7,
                layers: vec![],
                origin: v(fan),
                region: Some(oracle::ModelRegion {
                    shape: oracle::ModelShape::Box([8.0, 3.0, 5.0]),
                    falloff: 1.5,
                    radial: false,
                }),
                ..oracle::ModelWind::default()
            },
        ),
    ]
}

/// Small fields far apart (80 m, where the waves' felt times span 13 s), with 1 to 32
/// segments and every curve, on sloped ground, two of them under the local winds.
fn fields() -> Vec<(GrassField, Vec3)> {
    let places = [
        Vec3::new(4.0, 0.0, -3.0),
        Vec3::new(-12.0, 1.0, 10.0),
        Vec3::new(40.0, -2.0, 30.0),
        Vec3::new(-40.0, 0.5, -30.0),
        Vec3::new(25.0, 0.0, -35.0),
        Vec3::new(-30.0, 3.0, 38.0),
    ];
    let segments = [1, 32, 7, 2, 13, 4];
    let curves = [
        FieldCurve::Linear,
        FieldCurve::Power,
        FieldCurve::PowerPlusLinear,
    ];
    places
        .iter()
        .zip(segments)
        .enumerate()
        .map(|(i, (&place, segments))| {
            let field = GrassField {
                spec: FieldSpec {
                    half_extents: Vec2::new(5.0, 4.0),
                    density: 6.0,
                    seed: 100 + i as u64,
                    segments,
                    height: 0.2..1.8,
                    width: 0.01..0.08,
                    stiffness: 0.05..1.0,
                    exponent: 0.5..4.0,
                    chunk_size: 10.0,
                    follow_normal: true,
                    // Taller, wider, darker and bare patches on every other field.
                    patches: (i % 2 == 0).then_some(FieldPatches {
                        size: 3.0,
                        height: 0.3,
                        shade: 0.25,
                        width: 0.4,
                        bare: 0.2,
                    }),
                    // Clumps on every third (with patches on one of them).
                    clumps: (i % 3 == 1).then_some(FieldClumps {
                        size: 1.5,
                        pull: 0.6,
                    }),
                    ..FieldSpec::default()
                },
                curve: curves[i % 3],
                // Slopes of up to about 0.5 rad.
                heights: Some(HeightFn::new(|p: Vec2| 0.4 * p.x + 0.6 * (0.5 * p.y).sin())),
                ..GrassField::default()
            };
            (field, place)
        })
        .collect()
}

/// A small flat field (12 × 8 units, 30 blades a unit², chunks of 4) of `segments` and
/// seed `seed`, for the tests of what the shader draws of each blade.
pub(crate) fn small_field(seed: u64, segments: u32) -> GrassField {
    GrassField {
        spec: FieldSpec {
            half_extents: Vec2::new(6.0, 4.0),
            density: 30.0,
            seed,
            segments,
            chunk_size: 4.0,
            ..FieldSpec::default()
        },
        ..GrassField::default()
    }
}

/// `fields` under the default wind, 30 units apart along X, built at t = 1.
pub(crate) fn row_app(fields: Vec<GrassField>) -> (App, Vec<Entity>) {
    let mut app = crate::field::windless_app(1.0, ());
    app.world_mut().spawn(Wind::default());
    let fields = fields
        .into_iter()
        .enumerate()
        .map(|(i, field)| {
            app.world_mut()
                .spawn((field, Transform::from_xyz(30.0 * i as f32, 0.0, 0.0)))
                .id()
        })
        .collect();
    app.update();
    app.update();
    (app, fields)
}

/// The test's fields under its winds, built at `t`, with no CPU blade but the anchors.
fn field_app(t: f64) -> (App, Vec<Entity>) {
    let mut app = crate::field::windless_app(t, ());
    for (wind, at, _) in winds() {
        app.world_mut()
            .spawn((wind, Transform::from_translation(at)));
    }
    let fields = fields()
        .into_iter()
        .map(|(field, at)| {
            app.world_mut()
                .spawn((field, Transform::from_translation(at)))
                .id()
        })
        .collect();
    app.update();
    (app, fields)
}

/// Every joint the oracle gives blade `blade` of a field of `segments` and `curve` at `t`,
/// in f64.
fn oracle_joints_f64(
    winds: &[oracle::ModelWind],
    blade: &FieldBlade,
    segments: u32,
    curve: FieldCurve,
    t: f64,
) -> Vec<oracle::V3> {
    let v = crate::common::oracle_point;
    let root = v(blade.root);
    let w = oracle::wind_sum(winds, root, t);
    let influence = crate::common::influence_curve(curve.with_exponent(blade.exponent));
    oracle::joints_3d(
        root,
        v(blade.up),
        f64::from(blade.height),
        segments,
        &*influence,
        f64::from(blade.stiffness),
        w,
    )
}

/// [`oracle_joints_f64`] in f32.
fn oracle_joints(
    winds: &[oracle::ModelWind],
    blade: &FieldBlade,
    segments: u32,
    curve: FieldCurve,
    t: f64,
) -> Vec<Vec3> {
    oracle_joints_f64(winds, blade, segments, curve, t)
        .into_iter()
        .map(crate::common::from_oracle)
        .collect()
}

#[test]
fn every_drawn_joint_is_the_model_with_no_cpu_blade_anywhere() {
    let Some(gpu) = Gpu::for_test("gpu::every_drawn_joint_is_the_model_with_no_cpu_blade_anywhere")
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
fn an_anchor_is_where_its_blade_is_drawn_before_and_after_its_field_moves() {
    let Some(gpu) = Gpu::for_test(
        "gpu::an_anchor_is_where_its_blade_is_drawn_before_and_after_its_field_moves",
    ) else {
        return;
    };
    let (mut app, fields) = field_app(1.25);
    let field = fields[2];
    let ids: Vec<BladeId> = {
        let layout = app.world().get::<FieldLayout>(field).expect("built");
        let all = layout.blades();
        [0, 17, 101].map(|k| all[k].0).to_vec()
    };
    let anchors: Vec<(Entity, BladeId)> = ids
        .into_iter()
        .map(|id| {
            let anchor = app.world_mut().spawn(FieldBladeAnchor::new(field, id)).id();
            (anchor, id)
        })
        .collect();
    let check = |app: &App, what: &str| {
        let world = app.world();
        let drawn = gpu.field_joints(app, field);
        let layout = world.get::<FieldLayout>(field).expect("built");
        for &(anchor, id) in &anchors {
            let pose = world.get::<BladePose>(anchor).expect("the twin's pose");
            let h = layout.blade(id).expect("a blade").height;
            assert_eq!(pose.joints().len(), layout.spec.segments as usize + 1);
            let joints = drawn.joints(id).expect("drawn");
            for (i, twin) in pose.joints().iter().enumerate() {
                let got = joints[i];
                let error = (got - *twin).length() / h;
                assert!(
                    error <= 1e-4,
                    "{what}: blade {id:?}, joint {i}: drawn {got}, anchor {twin}, {error:e} · H"
                );
            }
        }
        layout.blade(anchors[0].1).expect("a blade").root
    };
    // The twins take their blades this tick and are posed the next.
    app.update();
    let before = check(&app, "in place");
    app.world_mut()
        .get_mut::<Transform>(field)
        .expect("placed")
        .translation += Vec3::new(-6.0, 0.5, 9.0);
    app.update();
    app.update();
    let after = check(&app, "moved");
    assert!(
        (after - before - Vec3::new(-6.0, 0.5, 9.0)).xz().length() < 1e-3,
        "the field moved its blade from {before} to {after}"
    );
}

#[test]
fn a_felt_time_beyond_the_table_is_held_alike_on_the_cpu_and_the_gpu() {
    let Some(gpu) =
        Gpu::for_test("gpu::a_felt_time_beyond_the_table_is_held_alike_on_the_cpu_and_the_gpu")
    else {
        return;
    };
    // A wave of 1 mm/s over a field 80 m long: 80,000 s of felt time, 100,000 steps of
    // 0.8 s and 533,334 of 0.15 s, more than a table holds. The short layer weighs
    // most, so a wrong lookup past its table's edge shows.
    let mut app = crate::field::windless_app(500.0, ());
    app.world_mut().spawn(
        Wind::default()
            .with_wave_speed(0.001)
            .with_noise(WindNoise {
                layers: vec![
                    NoiseLayer::new(0.2, 0.8).expect("a layer"),
                    NoiseLayer::new(0.8, 0.15).expect("a layer"),
                ],
            }),
    );
    let field = app
        .world_mut()
        .spawn(GrassField {
            spec: FieldSpec {
                half_extents: Vec2::new(40.0, 1.0),
                density: 2.0,
                segments: 5,
                chunk_size: 80.0,
                ..FieldSpec::default()
            },
            ..GrassField::default()
        })
        .id();
    app.update();
    let blades = app
        .world()
        .get::<FieldLayout>(field)
        .expect("built")
        .blades();
    let count = blades.len();
    let anchors: Vec<Entity> = blades
        .iter()
        .map(|(id, _)| {
            app.world_mut()
                .spawn(FieldBladeAnchor::new(field, *id))
                .id()
        })
        .collect();
    app.update();
    app.update();
    let world = app.world();
    let held: Vec<_> = world
        .resource::<WindFrame>()
        .winds()
        .iter()
        .flat_map(|(_, table)| table.held().collect::<Vec<_>>())
        .collect();
    assert_eq!(held.len(), 2, "both layers are held: {held:?}");
    let drawn = gpu.field_joints(&app, field);
    let (mut far, mut worst) = (0, 0.0f32);
    for (index, &anchor) in anchors.iter().enumerate() {
        let (id, blade) = &blades[index];
        let joints = drawn.joints(*id).expect("drawn");
        // Beyond ±26 m the 0.8 s layer's felt time is held at the table's edge.
        if blade.root.x.abs() > 30.0 {
            far += 1;
        }
        let pose = world.get::<BladePose>(anchor).expect("the twin's pose");
        for (i, twin) in pose.joints().iter().enumerate() {
            let got = joints[i];
            let error = (got - *twin).length() / blade.height;
            worst = worst.max(error);
            // Felt times here lie up to 54,000 steps from the table's start. The shader
            // forms them in f32 (its wave speed 0.001 is off by 5e-8 of itself, and an
            // f32 holds a step there to 1/256), so ω is good to a few thousandths here
            // (4e-3 · H seen): a looser bound than a field's 1e-4 · H, and still far
            // below what a lookup that kept its fraction past the edge (the old
            // defect) is off by, 2.6e-2 · H and more.
            assert!(
                error <= 1e-2,
                "blade {index} at {}, joint {i}: drawn {got}, CPU {twin}, {error:e} · H",
                blade.root
            );
        }
    }
    assert!(far > 10, "only {far} blades stand where the table is held");
    eprintln!("held tables: worst drawn joint {worst:e} · H from the CPU over {count} blades");
}

#[test]
fn the_gpu_makes_the_cpus_blades_bit_for_bit_on_flat_ground() {
    let Some(gpu) = Gpu::for_test("gpu::the_gpu_makes_the_cpus_blades_bit_for_bit_on_flat_ground")
    else {
        return;
    };
    let mut app = crate::field::windless_app(2.0, ());
    app.world_mut().spawn(Wind::default());
    // A stripe pattern of density, which thins the field by each blade's own draw.
    let stripes = app
        .world_mut()
        .resource_mut::<Assets<Image>>()
        .add(crate::field::image(16, 4, |x, _| (x * 17) as u8));
    let fields: Vec<Entity> = [
        (Vec3::new(1500.0, 3.0, -2500.0), None),
        (Vec3::new(-30.0, 0.0, 12.0), Some(stripes)),
    ]
    .into_iter()
    .enumerate()
    .map(|(i, (at, density_map))| {
        let field = GrassField {
            spec: FieldSpec {
                half_extents: Vec2::new(7.0, 5.0),
                density: 40.0,
                seed: 0xDEAD_BEEF_0000_0000 + i as u64,
                chunk_size: 4.0,
                ..FieldSpec::default()
            },
            density_map,
            ..GrassField::default()
        };
        app.world_mut()
            .spawn((field, Transform::from_translation(at)))
            .id()
    })
    .collect();
    app.update();
    app.update();
    for field in fields {
        let world = app.world();
        let layout = world.get::<FieldLayout>(field).expect("built");
        let blades = layout.blades();
        let drawn = gpu.field_joints(&app, field);
        let ids: Vec<BladeId> = blades.iter().map(|(id, _)| *id).collect();
        assert_eq!(drawn.ids(), ids, "the GPU's blades are the CPU's");
        let mut exact = (0, 0);
        for (id, blade) in &blades {
            same_blade(&drawn.blade(*id).expect("made"), blade, &mut exact);
        }
        eprintln!(
            "flat field at {}: {} blades, {} of {} values bit for bit the CPU's on {}",
            layout.centre,
            blades.len(),
            exact.0,
            exact.1,
            gpu.adapter
        );
        assert_eq!(exact.0, exact.1, "on flat ground every value is the CPU's");
        assert!(blades.len() > 1000, "{} blades", blades.len());
    }
}

#[test]
fn the_previous_pose_is_the_previous_frames_and_each_blade_is_posed_once() {
    let Some(gpu) =
        Gpu::for_test("gpu::the_previous_pose_is_the_previous_frames_and_each_blade_is_posed_once")
    else {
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
