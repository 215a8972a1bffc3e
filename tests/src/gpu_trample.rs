//! Trampled and cut GPU field blades, read back through the plugin's own path: the
//! trample records `upload_trample` keeps for the GPU (each tick only those that
//! changed), the view, and the fields' own `field_vertex` in a compute pass. Walkers
//! and a cutter cross two fields, each under its own camera's window, on sloped ground
//! under waves and local winds; every drawn joint of every blade is held to the oracle
//! crate (MODEL.md's Interaction section from its formulas, in f64) within 1e-4 · H,
//! also after the records' times are rebased. `GrassFields::pose` gives the same.
//!
//! Without a Vulkan driver the readback says it did not run; with
//! `GRASS_WIND_REQUIRE_RENDER=1` (which `.ci/run` sets) that is a failure. The upload
//! sizes need no GPU.

use bevy::ecs::system::RunSystemOnce;
use bevy::prelude::*;
use bevy_grass_wind::field::{
    BladeId, FieldBladeAnchor, FieldCurve, FieldLayout, FieldTrample, FieldTrampleSettings,
    GrassField, GrassFields, HeightFn,
};
use bevy_grass_wind::grass_wind::scatter::{FieldSpec, Ground};
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::trample::{GrassCutter, GrassTrampler, TrampleSettings};

use crate::common::{influence_curve, oracle, oracle_point};
use crate::gpu::{Gpu, winds};

const STEP: f64 = 1.0 / 60.0;

/// A trampler or cutter walking a straight line, as the plugin and the oracle see it.
struct Walker {
    entity: Entity,
    at: Vec2,
    velocity: Vec2,
    radius: f32,
    amount: f32,
    cutter: bool,
    last: Option<Vec2>,
}

/// A small field about `centre` on sloped ground.
fn field(seed: u64, segments: u32, curve: FieldCurve) -> GrassField {
    GrassField {
        spec: FieldSpec {
            half_extents: Vec2::new(3.0, 2.5),
            density: 14.0,
            seed,
            segments,
            height: 0.3..1.2,
            width: 0.01..0.05,
            stiffness: 0.1..1.0,
            exponent: 0.5..3.0,
            chunk_size: 8.0,
            follow_normal: true,
            ..FieldSpec::default()
        },
        curve,
        heights: Some(HeightFn::new(|p: Vec2| 0.3 * p.x + 0.4 * (0.7 * p.y).sin())),
        ..GrassField::default()
    }
}

/// Two fields, 90 m apart, a camera above each; the test's winds; walkers and a cutter.
fn scene(t: f64) -> (App, Vec<Entity>, Vec<Walker>) {
    let mut app = crate::field::windless_app(t, ());
    // Cuts last the whole test, rebase included.
    app.insert_resource(TrampleSettings {
        regrow: 200.0,
        ..TrampleSettings::default()
    });
    for (wind, at, _) in winds() {
        app.world_mut()
            .spawn((wind, Transform::from_translation(at)));
    }
    let centres = [Vec3::new(4.0, 0.0, -3.0), Vec3::new(94.0, 1.0, -3.0)];
    let fields = [
        field(7, 6, FieldCurve::Linear),
        field(8, 5, FieldCurve::PowerPlusLinear),
    ]
    .into_iter()
    .zip(centres)
    .map(|(f, at)| {
        app.world_mut()
            .spawn((f, Transform::from_translation(at)))
            .id()
    })
    .collect();
    for (order, at) in centres.iter().enumerate() {
        app.world_mut().spawn((
            Camera3d::default(),
            Camera {
                order: order as isize,
                ..default()
            },
            Transform::from_translation(*at + Vec3::new(0.0, 4.0, 9.0)).looking_at(*at, Vec3::Y),
        ));
    }
    let plan = [
        (
            centres[0],
            Vec2::new(-2.5, -1.0),
            Vec2::new(1.6, 0.5),
            0.5,
            1.0,
            false,
        ),
        (
            centres[0],
            Vec2::new(2.0, 2.0),
            Vec2::new(-0.9, -1.4),
            0.35,
            0.7,
            false,
        ),
        (
            centres[0],
            Vec2::new(-1.0, 2.0),
            Vec2::new(0.8, -1.2),
            0.4,
            0.3,
            true,
        ),
        (
            centres[1],
            Vec2::new(-2.0, 1.5),
            Vec2::new(1.5, -0.9),
            0.6,
            0.9,
            false,
        ),
    ];
    let walkers = plan
        .into_iter()
        .map(|(centre, start, velocity, radius, amount, cutter)| {
            let at = centre.xz() + start;
            let place = Transform::from_xyz(at.x, centre.y, at.y);
            let entity = if cutter {
                app.world_mut().spawn((
                    GrassCutter {
                        radius,
                        keep: amount,
                    },
                    place,
                ))
            } else {
                app.world_mut().spawn((
                    GrassTrampler {
                        radius,
                        strength: amount,
                    },
                    place,
                ))
            }
            .id();
            Walker {
                entity,
                at,
                velocity,
                radius,
                amount,
                cutter,
                last: None,
            }
        })
        .collect();
    (app, fields, walkers)
}

/// Moves the walkers on (not on the first tick), stamps the oracle with the same f32
/// positions the plugin reads, and runs the tick at `t`.
fn tick(
    app: &mut App,
    walkers: &mut [Walker],
    model: &mut oracle::TrampleOracle,
    t: f64,
    first: bool,
) {
    for w in walkers.iter_mut() {
        if !first {
            w.at += w.velocity * STEP as f32;
        }
        app.world_mut()
            .entity_mut(w.entity)
            .insert(Transform::from_xyz(w.at.x, 0.0, w.at.y));
        let from = w.last.unwrap_or(w.at);
        let (c0, c1) = (
            [f64::from(from.x), f64::from(from.y)],
            [f64::from(w.at.x), f64::from(w.at.y)],
        );
        if w.cutter {
            model.cut(c0, c1, f64::from(w.radius), f64::from(w.amount), t);
        } else {
            model.stamp(c0, c1, f64::from(w.radius), f64::from(w.amount), t);
        }
        w.last = Some(w.at);
    }
    app.insert_resource(GrassClock::Manual(t));
    app.update();
}

/// The oracle's joints of field blade `blade` at `t`, trampled and cut.
fn oracle_joints(
    model: &oracle::TrampleOracle,
    winds: &[oracle::ModelWind],
    blade: &bevy_grass_wind::grass_wind::gpu::FieldBlade,
    segments: u32,
    curve: FieldCurve,
    t: f64,
) -> (Vec<Vec3>, bool) {
    let root = oracle_point(blade.root);
    let ground = [root[0], root[2]];
    let a = model.trample(ground, t);
    let share = model.height_share(ground, t);
    let influence = influence_curve(curve.with_exponent(blade.exponent));
    let joints = oracle::trampled_joints_3d(
        root,
        oracle_point(blade.up),
        f64::from(blade.height),
        segments,
        &*influence,
        f64::from(blade.stiffness),
        oracle::wind_sum(winds, root, t),
        [a[0], 0.0, a[1]],
        share,
        0.8,
    );
    let touched = a != [0.0, 0.0] || share != 1.0;
    (
        joints.into_iter().map(crate::common::from_oracle).collect(),
        touched,
    )
}

#[test]
fn every_drawn_joint_of_trampled_and_cut_field_blades_is_the_model() {
    let Some(gpu) = Gpu::for_test(
        "gpu_trample::every_drawn_joint_of_trampled_and_cut_field_blades_is_the_model",
    ) else {
        return;
    };
    let t0 = 86_400.0;
    let (mut app, fields, mut walkers) = scene(t0);
    let models: Vec<oracle::ModelWind> = winds().into_iter().map(|(_, _, w)| w).collect();
    let mut model = oracle::TrampleOracle::new(0.25, 3.0, 200.0);
    // CPU twins of a few blades of the first field.
    // (Which draws are blades depends on the rim and the density alone, not the ground,
    // so the field's ids are known before it is built.)
    let first: Vec<BladeId> = {
        let spec = &app
            .world()
            .get::<GrassField>(fields[0])
            .expect("a field")
            .spec;
        let chunks = spec.chunks(Vec3::ZERO, &Ground::Flat);
        chunks
            .iter()
            .flat_map(|c| (0..c.blades.len()).map(|k| c.id(k)))
            .collect()
    };
    let anchors: Vec<(Entity, BladeId)> = (0..40)
        .step_by(7)
        .map(|k| {
            let anchor = FieldBladeAnchor::new(fields[0], first[k]);
            (app.world_mut().spawn(anchor).id(), first[k])
        })
        .collect();
    let (mut worst, mut touched_seen, mut cut_seen) = (0.0f32, 0, 0);
    let mut t = t0;
    for step in 0..=200 {
        // The last tick comes 70 s later: the records' times are rebased.
        t = if step == 200 {
            t + 70.0
        } else {
            t0 + f64::from(step) * STEP
        };
        tick(&mut app, &mut walkers, &mut model, t, step == 0);
        if ![60, 140, 199, 200].contains(&step) {
            continue;
        }
        let world = app.world();
        assert_eq!(world.resource::<WindFrame>().time(), t);
        let trample = world.resource::<FieldTrample>();
        assert!(trample.window(0).is_some() && trample.window(1).is_some());
        for &field in &fields {
            let spec = world.get::<GrassField>(field).expect("a field");
            let (segments, curve) = (spec.spec.segments, spec.curve);
            let layout = world.get::<FieldLayout>(field).expect("built");
            let drawn = gpu.field_joints(&app, field);
            for (k, blade) in layout.blades() {
                let joints = drawn.joints(k).expect("drawn");
                let (want, touched) = oracle_joints(&model, &models, &blade, segments, curve, t);
                touched_seen += usize::from(touched);
                // Cut: the tip below 90 % of the blade's height.
                if (want[segments as usize] - want[0]).length() < 0.9 * blade.height {
                    cut_seen += 1;
                }
                for (i, want) in want.iter().enumerate() {
                    let got = joints[i];
                    let error = (got - *want).length() / blade.height;
                    worst = worst.max(error);
                    assert!(
                        error <= 1e-4,
                        "t = {t}, blade {k:?} at {} (touched: {touched}), joint {i}: drawn {got}, \
                         model {want}, {error:e} · H",
                        blade.root
                    );
                }
            }
            if field == fields[0] {
                // The anchors' poses are the drawn ones.
                for &(anchor, id) in &anchors {
                    let pose = world.get::<BladePose>(anchor).expect("the twin's pose");
                    let h = layout.blade(id).expect("a blade").height;
                    let joints = drawn.joints(id).expect("drawn");
                    for (i, twin) in pose.joints().iter().enumerate() {
                        let error = (joints[i] - *twin).length() / h;
                        assert!(
                            error <= 1e-4,
                            "t = {t}, anchor of blade {id:?}, joint {i}: {error:e} · H"
                        );
                    }
                }
            }
        }
    }
    assert!(
        touched_seen > 500,
        "{touched_seen} trampled or cut blades seen"
    );
    assert!(cut_seen > 50, "{cut_seen} cut blades seen");
    eprintln!(
        "trampled fields: worst drawn joint {worst:e} · H from the model over {touched_seen} \
         trampled or cut blades ({cut_seen} cut) on {}",
        gpu.adapter
    );
    // Gameplay's pose of a drawn blade is the drawn one.
    let field = fields[0];
    let drawn = gpu.field_joints(&app, field);
    let count = first.len();
    for k in (0..count).step_by(count / 9) {
        let id = first[k];
        let pose = app
            .world_mut()
            .run_system_once(move |fields: GrassFields| {
                let blade = fields.blade(field, id).expect("a blade");
                (fields.pose(&blade).joints().to_vec(), blade.data.height)
            })
            .expect("the system runs");
        let (joints, h) = pose;
        let drawn = drawn.joints(id).expect("drawn");
        for (i, j) in joints.iter().enumerate() {
            let error = (drawn[i] - *j).length() / h;
            assert!(
                error <= 1e-4,
                "GrassFields::pose, blade {id:?}, joint {i}: {error:e} · H"
            );
        }
    }
    let _ = t;
}

/// Mean and largest bytes a tick uploads for the trample map with `walkers` tramplers of
/// `radius` walking at `speed` m/s about one camera, over `ticks` ticks.
fn upload_per_tick(walkers: usize, radius: f32, speed: f32, ticks: u32) -> (f64, usize, usize) {
    let mut app = crate::field::windless_app(0.0, ());
    app.world_mut()
        .spawn((Camera3d::default(), Transform::from_xyz(0.0, 3.0, 0.0)));
    let side = (walkers as f32).sqrt().ceil() as usize;
    let entities: Vec<(Entity, Vec2, Vec2)> = (0..walkers)
        .map(|n| {
            // Spread over 50 m, each walking its own way.
            let at = Vec2::new((n % side) as f32, (n / side) as f32) / side as f32 * 50.0
                - Vec2::splat(25.0);
            let angle = n as f32 * 2.399;
            let velocity = Vec2::new(angle.cos(), angle.sin()) * speed;
            let e = app
                .world_mut()
                .spawn((
                    GrassTrampler {
                        radius,
                        strength: 1.0,
                    },
                    Transform::from_xyz(at.x, 0.0, at.y),
                ))
                .id();
            (e, at, velocity)
        })
        .collect();
    let (mut total, mut largest) = (0usize, 0usize);
    for tick in 0..ticks {
        let t = f64::from(tick) * STEP;
        for &(e, at, velocity) in &entities {
            // Back and forth, so trails stay in the window.
            let phase = (t as f32 * speed / 10.0).sin() * 10.0 / speed.max(1e-3);
            let here = at + velocity * phase;
            app.world_mut()
                .entity_mut(e)
                .insert(Transform::from_xyz(here.x, 0.0, here.y));
        }
        app.insert_resource(GrassClock::Manual(t));
        app.update();
        if tick >= 60 {
            let upload = app.world().resource::<FieldTrample>().last_upload;
            total += upload;
            largest = largest.max(upload);
        }
    }
    let buffer = app.world().resource::<FieldTrample>().gpu_bytes();
    (total as f64 / f64::from(ticks - 60), largest, buffer)
}

#[test]
fn a_tick_uploads_only_the_cells_that_changed() {
    // Nothing trampled: nothing uploaded.
    let (mean, largest, _) = upload_per_tick(0, 0.35, 6.6, 120);
    assert_eq!((mean, largest), (0.0, 0));
    // The sandbox's walker: radius 0.35 m at 6.6 m/s.
    let (walker, walker_max, buffer) = upload_per_tick(1, 0.35, 6.6, 360);
    // A thousand tramplers of radius 0.5 m at 1.5 m/s.
    let (crowd, crowd_max, _) = upload_per_tick(1000, 0.5, 1.5, 240);
    println!(
        "trample upload a tick: walker {walker:.0} B (at most {walker_max}), 1,000 tramplers \
         {crowd:.0} B (at most {crowd_max}); the GPU's copy is {buffer} B"
    );
    assert!(walker > 0.0 && crowd > walker);
    // Far less than the whole copy, every tick.
    assert!(walker_max * 100 < buffer, "{walker_max} of {buffer}");
    assert!(crowd_max * 4 < buffer, "{crowd_max} of {buffer}");
}

#[test]
fn window_settings_out_of_range_are_refused_and_the_copy_kept() {
    let mut app = crate::field::windless_app(0.0, ());
    app.world_mut()
        .spawn((Camera3d::default(), Transform::default()));
    app.world_mut().spawn((
        GrassTrampler {
            radius: 0.5,
            strength: 1.0,
        },
        Transform::default(),
    ));
    app.update();
    let size = app.world().resource::<FieldTrample>().gpu_bytes();
    for bad in [
        FieldTrampleSettings {
            window_cells: 0,
            cameras: 1,
        },
        FieldTrampleSettings {
            window_cells: u32::MAX,
            cameras: 1,
        },
        FieldTrampleSettings {
            window_cells: 64,
            cameras: 100,
        },
    ] {
        app.insert_resource(bad);
        app.update();
        let trample = app.world().resource::<FieldTrample>();
        assert_eq!(trample.gpu_bytes(), size, "{bad:?} kept the copy");
        assert!(
            trample.records().iter().any(|r| r[2] != 0),
            "the trail is kept"
        );
    }
    // A good one takes a new copy, the trail in it.
    app.insert_resource(FieldTrampleSettings {
        window_cells: 64,
        cameras: 1,
    });
    app.update();
    let trample = app.world().resource::<FieldTrample>();
    assert_eq!(trample.records().len(), 64 * 64);
    assert!(
        trample.records().iter().any(|r| r[2] != 0),
        "the trail is copied"
    );
}

/// The trample buffer the field pass reads, read back from the real render world, against
/// the copy the main world says the GPU holds: equal after a trail is stamped, after the
/// windows change size (2 × 256² cells to 3 × 128²), and after a change that keeps the
/// buffer's byte size (256² × 2 to 128² × 8 cells), where the old buffer is reused and
/// must not keep the old trail's records.
#[test]
fn the_gpu_trample_buffer_is_the_cpus_copy_after_every_settings_change() {
    use crate::common::render_env::{NO_DRIVER, not_run, vulkan_driver};
    use bevy_grass_wind::field::FieldPassSettings;
    if !vulkan_driver() {
        return not_run(
            "gpu_trample::the_gpu_trample_buffer_is_the_cpus_copy_after_every_settings_change",
            NO_DRIVER,
        );
    }
    let (mut app, _camera, _field) =
        crate::field_cull::app_with(FieldPassSettings::default(), None);
    let walker = app
        .world_mut()
        .spawn((
            GrassTrampler::default(),
            Transform::from_xyz(-1.0, 0.0, 0.5),
        ))
        .id();
    let mut t = 2.0;
    let mut step = |app: &mut App, n: u32| {
        for _ in 0..n {
            t += STEP;
            app.insert_resource(GrassClock::Manual(t));
            let x = (t - 2.0) as f32;
            app.world_mut()
                .entity_mut(walker)
                .insert(Transform::from_xyz(-1.0 + x, 0.0, 0.5));
            app.update();
        }
    };
    let check = |app: &mut App, what: &str| {
        let trample = app.world().resource::<FieldTrample>();
        let (handle, want) = (trample.buffer.clone(), trample.buffer_bytes());
        let want: Vec<u32> = want
            .chunks_exact(4)
            .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
            .collect();
        let got = crate::field_cull::read_words(app, &[handle]).remove(0);
        assert_eq!(got.len(), want.len(), "{what}: the buffer's size");
        let differ = got.iter().zip(&want).filter(|(a, b)| a != b).count();
        assert_eq!(
            differ, 0,
            "{what}: {differ} words differ from the CPU's copy"
        );
        let records = app.world().resource::<FieldTrample>().records();
        assert!(
            records.iter().any(|r| *r != [0u32; 8]),
            "{what}: the window holds the trail"
        );
    };
    step(&mut app, 30);
    check(&mut app, "stamped");
    for (settings, what) in [
        (
            FieldTrampleSettings {
                window_cells: 128,
                cameras: 3,
            },
            "a smaller buffer",
        ),
        (
            FieldTrampleSettings {
                window_cells: 256,
                cameras: 2,
            },
            "back to the defaults",
        ),
        (
            FieldTrampleSettings {
                window_cells: 128,
                cameras: 8,
            },
            "the same byte size",
        ),
    ] {
        let before = app.world().resource::<FieldTrample>().gpu_bytes();
        app.insert_resource(settings);
        step(&mut app, 3);
        let after = app.world().resource::<FieldTrample>().gpu_bytes();
        if what == "the same byte size" {
            assert_eq!(before, after, "{what}");
        }
        check(&mut app, what);
    }
}
