//! What a camera drew, read through `ReadDrawnBlades` in an app with the real renderer
//! (on the software driver in CI): the plugin's own passes (the field pass, the cull and
//! the readback, which lays each blade out by the field's vertex function) give the
//! camera a `DrawnBlades` that holds exactly the blades the CPU says the camera keeps,
//! each where `FieldBlades::blade` puts it, posed within 1e-4 · H of the oracle crate
//! (docs/model.md's formulas in f64) now and at the previous frame's time, under waves and
//! a local wind on sloped ground, trampled and cut, beside the world origin, 4 km and
//! 16 km out.

use bevy::ecs::system::RunSystemOnce;

use super::*;
use crate::common::oracle;
use bevy_grass_wind::field::{DrawnBlades, FieldBlades, HeightFn, ReadDrawnBlades};
use bevy_grass_wind::trample::TrampleSettings;

use crate::gpu_trample::{Walker, step_walkers};

/// The winds about `at`: the default noise along (1, 0, 0.35) with waves of 1 m/s, and a
/// steady radial wind in a sphere beside the field's center; as the plugin and the oracle
/// have them.
fn winds(at: Vec3) -> Vec<(Wind, Vec3, oracle::ModelWind)> {
    let direction = Vec3::new(1.0, 0.0, 0.35);
    let local = at + Vec3::new(2.0, 0.0, -1.0);
    let v = crate::common::oracle_point;
    vec![
        (
            Wind::default()
                .with_direction(direction)
                .with_wave_speed(1.0),
            Vec3::ZERO,
            oracle::ModelWind {
                direction: v(direction),
                wave_speed: 1.0,
                ..oracle::ModelWind::default()
            },
        ),
        (
            Wind::steady(0.9).with_region(WindRegion::sphere(4.0, 2.0).with_radial(true)),
            local,
            oracle::ModelWind {
                mean: 0.9,
                layers: vec![],
                origin: v(local),
                region: Some(oracle::ModelRegion {
                    shape: oracle::ModelShape::Sphere(4.0),
                    falloff: 2.0,
                    radial: true,
                }),
                ..oracle::ModelWind::default()
            },
        ),
    ]
}

/// A trampler and a cutter crossing the field about `at` in front of the camera.
fn walkers(app: &mut App, at: Vec3) -> Vec<Walker> {
    [
        (Vec2::new(-3.0, 1.5), Vec2::new(1.5, -0.4), 0.5, 1.0, false),
        (Vec2::new(-1.0, 3.0), Vec2::new(0.8, -1.2), 0.4, 0.4, true),
    ]
    .into_iter()
    .map(|(start, velocity, radius, amount, cutter)| {
        Walker::spawn(
            app,
            (at.xz() + start, at.y),
            velocity,
            radius,
            amount,
            cutter,
        )
    })
    .collect()
}

/// Moves the walkers on by a frame of 1/20 s, stamps the oracle as the plugin stamps
/// the map, and runs the frame at `t`.
fn walk(app: &mut App, walkers: &mut [Walker], model: &mut oracle::TrampleOracle, t: f64, y: f32) {
    step_walkers(app, walkers, model, (t, 0.05), y);
    app.insert_resource(GrassClock::Manual(t));
    app.update();
}

/// A sloped 12 × 12 field at `at` of `density` blades a m² with a level of detail and a fade, a camera with
/// `ReadDrawnBlades` looking across it from one side, and the winds.
fn app_at(at: Vec3, t: f64, density: f32) -> (App, Entity, Entity) {
    app_turned(at, t, density, (Quat::IDENTITY, Vec3::ONE))
}

/// [`app_at`] with the field's entity turned by `turn` and scaled by `scale`.
fn app_turned(
    at: Vec3,
    t: f64,
    density: f32,
    (turn, scale): (Quat, Vec3),
) -> (App, Entity, Entity) {
    app_turned_in(render_app(t), at, density, (turn, scale))
}

/// [`app_turned`] in `app` (an app with the real renderer).
fn app_turned_in(
    mut app: App,
    at: Vec3,
    density: f32,
    (turn, scale): (Quat, Vec3),
) -> (App, Entity, Entity) {
    // Cuts last the whole test.
    app.insert_resource(TrampleSettings {
        regrow: 200.0,
        ..TrampleSettings::default()
    });
    let target = grass_wind_tests::render_target(app.world_mut(), 96, 64);
    let camera = app
        .world_mut()
        .spawn((
            Camera3d::default(),
            RenderTarget::Image(target.into()),
            Transform::from_translation(at + Vec3::new(-5.0, 1.5, 6.0))
                .looking_at(at + Vec3::new(2.0, 0.0, -2.0), Vec3::Y),
            ReadDrawnBlades,
        ))
        .id();
    for (wind, place, _) in winds(at) {
        app.world_mut()
            .spawn((wind, Transform::from_translation(place)));
    }
    let field = app
        .world_mut()
        .spawn((
            GrassField {
                spec: FieldSpec {
                    half_size: Vec2::splat(6.0),
                    density,
                    chunk_size: 2.0,
                    seed: 808,
                    segments: 5,
                    ..FieldSpec::default()
                },
                heights: Some(HeightFn::new(|p: Vec2| 0.2 * p.x - 0.1 * p.y)),
                lod: Some(FieldLod {
                    distance: 4.0,
                    margin: 2.0,
                    blades: 0.5,
                    segments: 2,
                }),
                fade_start: Some(8.0),
                fade_distance: 2.0,
                ..GrassField::default()
            },
            Transform::from_translation(at)
                .with_rotation(turn)
                .with_scale(scale),
        ))
        .id();
    app.finish();
    app.cleanup();
    (app, camera, field)
}

/// Steps the clock by 1/20 s a frame until the camera holds a readback with blades
/// (the pipelines are built by then) posed at least `frames` frames after the first
/// such, with a previous pose of its own after `not_before`; that readback.
pub(super) fn read_after(
    app: &mut App,
    camera: Entity,
    t: &mut f64,
    frames: u32,
    not_before: f64,
) -> DrawnBlades {
    let mut first = None;
    for _ in 0..2000 {
        *t += 0.05;
        app.insert_resource(GrassClock::Manual(*t));
        app.update();
        let Some(drawn) = app.world().get::<DrawnBlades>(camera) else {
            continue;
        };
        if drawn.blades.is_empty() {
            continue;
        }
        let start = *first.get_or_insert(drawn.time);
        if drawn.time >= start + 0.05 * f64::from(frames) - 1e-9
            && drawn.previous_time < drawn.time
            && drawn.previous_time > not_before
        {
            return drawn.clone();
        }
    }
    panic!("no readback of drawn blades in 2000 frames");
}

/// Blade `blade`'s joints relative to its root at `t`, trampled and cut as `model` has
/// it, from the oracle in f64 (so that nothing is rounded to the f32 world position);
/// and whether it is trampled or cut.
fn oracle_offsets(
    winds: &[oracle::ModelWind],
    model: &oracle::TrampleOracle,
    blade: &bevy_grass_wind::grass_wind::gpu::FieldBlade,
    segments: u32,
    t: f64,
) -> (Vec<Vec3>, bool) {
    let root = crate::common::oracle_point(blade.root);
    let curve = GrassField::default().curve;
    let (joints, touched) =
        crate::gpu_trample::oracle_joints_f64(model, winds, blade, segments, curve, t);
    let offsets = joints
        .into_iter()
        .map(|j| crate::common::from_oracle([j[0] - root[0], j[1] - root[1], j[2] - root[2]]))
        .collect();
    (offsets, touched)
}

/// What the CPU says `camera` keeps of `field` (its chunks with slots), and the ids of
/// the blades `drawn` holds.
pub(super) fn cpu_and_drawn(
    app: &mut App,
    camera: Entity,
    field: Entity,
    drawn: &DrawnBlades,
) -> (Oracle, BTreeSet<Key>) {
    cpu_and_drawn_thrown(app, (camera, field), drawn, None)
}

/// [`cpu_and_drawn`] with the casters' bounds swept along `sun` (its direction, and how
/// far along it in a blade's heights), as the cull sweeps them.
fn cpu_and_drawn_thrown(
    app: &mut App,
    (camera, field): (Entity, Entity),
    drawn: &DrawnBlades,
    sun: Option<(Vec3, f32)>,
) -> (Oracle, BTreeSet<Key>) {
    let world = app.world_mut();
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    let spec = world.get::<GrassField>(field).expect("a field").clone();
    let slots = world.get::<FieldSlots>(field).expect("slots").clone();
    let (eye, planes) = camera_planes(world, camera);
    let cells: Vec<(u32, u32)> = slots_in_use(&layout, &slots).values().copied().collect();
    let cpu = oracle_thrown(&layout, &spec, &cells, (eye, &planes), (0.0, sun));
    let gpu = drawn
        .blades
        .iter()
        .map(|b| (b.id.cell.0, b.id.cell.1, b.id.index))
        .collect();
    (cpu, gpu)
}

/// What `FieldBlades` answers for each of `ids` of `field`: the blade the CPU makes.
pub(super) fn answers_of(
    world: &mut World,
    field: Entity,
    ids: Vec<BladeId>,
) -> Vec<Option<bevy_grass_wind::grass_wind::gpu::FieldBlade>> {
    world
        .run_system_once(move |fields: FieldBlades| {
            ids.iter()
                .map(|&id| fields.blade(field, id).map(|b| b.data))
                .collect::<Vec<_>>()
        })
        .expect("FieldBlades runs")
}

#[test]
fn a_camera_reads_back_the_blades_it_drew_as_the_cpu_keeps_and_poses_them() {
    let test =
        "field_cull::drawn::a_camera_reads_back_the_blades_it_drew_as_the_cpu_keeps_and_poses_them";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    // Beside the origin, far from it, and beside it turned by 30° about +Y, then also
    // tilted by 8° and scaled unevenly (so that the normals' transform is not the
    // points'): the drawn set and poses the CPU's, its blades turned with it.
    let plain = (Quat::IDENTITY, Vec3::ONE);
    let yaw = Quat::from_rotation_y(30f32.to_radians());
    let tilted = (
        Quat::from_euler(EulerRot::YXZ, 30f32.to_radians(), 8f32.to_radians(), 0.0),
        Vec3::new(1.3, 1.0, 0.85),
    );
    for (at, turn) in [
        (Vec3::new(1.0, 0.0, -1.0), plain),
        (Vec3::new(3_800.0, 12.0, 1_300.0), plain),
        (Vec3::new(-15_500.0, -4.0, 4_000.0), plain),
        (Vec3::new(1.0, 0.0, -1.0), (yaw, Vec3::ONE)),
        (Vec3::new(1.0, 0.0, -1.0), tilted),
    ] {
        let models: Vec<oracle::ModelWind> = winds(at).into_iter().map(|w| w.2).collect();
        let mut trample = oracle::TrampleOracle::new(0.25, 3.0, 200.0);
        let mut t = 3.0;
        let (mut app, camera, field) = app_turned(at, t, 24.0, turn);
        // The walkers cross the field for 1.5 s, then leave it; the readback comes after.
        let mut walkers = walkers(&mut app, at);
        for _ in 0..30 {
            t += 0.05;
            walk(&mut app, &mut walkers, &mut trample, t, at.y);
        }
        for w in &walkers {
            app.world_mut().despawn(w.entity);
        }
        let left = t;
        let drawn = read_after(&mut app, camera, &mut t, 12, left);
        let (cpu, gpu) = cpu_and_drawn(&mut app, camera, field, &drawn);
        let world = app.world_mut();
        let layout = world.get::<FieldLayout>(field).expect("built").clone();
        let spec = world.get::<GrassField>(field).expect("a field").clone();
        assert_eq!(layout.is_turned(), turn != plain);
        // Same blades: the CPU's, but for those within a hair of the frustum's edge.
        assert!(drawn.blades.iter().all(|b| b.field == field));
        assert_eq!(gpu.len(), drawn.blades.len(), "each blade read once");
        let (missing, extra, edges) = differences(&cpu, &gpu);
        assert!(
            missing.is_empty() && extra.is_empty(),
            "field at {at}: {} blades the CPU keeps were not drawn ({:?}), {} drawn that it \
             does not keep ({:?})",
            missing.len(),
            missing.iter().take(4).collect::<Vec<_>>(),
            extra.len(),
            extra.iter().take(4).collect::<Vec<_>>()
        );
        assert!(cpu.kept.len() > 500, "{} kept", cpu.kept.len());
        // Same place and pose: each blade where FieldBlades puts it, its joints (of its
        // level) the oracle's now and at the previous frame's time.
        let ids: Vec<BladeId> = drawn.blades.iter().map(|b| b.id).collect();
        let answers = answers_of(world, field, ids);
        let segments = layout.spec.segments;
        let far: Vec<u32> = spec.lod.expect("a LOD").far_joints(segments);
        let (mut worst, mut far_drawn, mut bent, mut moved, mut touched) = (0.0f32, 0, 0, 0, 0);
        for (b, answer) in drawn.blades.iter().zip(answers) {
            let blade = answer.unwrap_or_else(|| panic!("FieldBlades knows {:?}", b.id));
            assert!(
                (b.root - blade.root).length() <= 1e-6 * blade.root.length() + 1e-5,
                "blade {:?}: drawn root {}, the CPU's {}",
                b.id,
                b.root,
                blade.root
            );
            let joints: Vec<u32> = if b.joints.len() == segments as usize + 1 {
                (0..=segments).collect()
            } else {
                far_drawn += 1;
                far.clone()
            };
            assert_eq!(b.joints.len(), joints.len(), "blade {:?}", b.id);
            assert_eq!(b.previous.len(), joints.len(), "blade {:?}", b.id);
            assert_eq!(b.joints[0], Vec3::ZERO, "joint 0 is the root");
            assert!(
                b.scale > 0.0 && b.scale.is_finite(),
                "blade {:?}: scale {}",
                b.id,
                b.scale
            );
            let (now, pressed) = oracle_offsets(&models, &trample, &blade, segments, drawn.time);
            let (then, _) =
                oracle_offsets(&models, &trample, &blade, segments, drawn.previous_time);
            touched += usize::from(pressed);
            for (m, &j) in joints.iter().enumerate() {
                for (got, want, when) in [
                    (b.joints[m], now[j as usize], drawn.time),
                    (b.previous[m], then[j as usize], drawn.previous_time),
                ] {
                    let error = (got - want).length() / blade.height;
                    worst = worst.max(error);
                    assert!(
                        error <= 1e-4,
                        "field at {at}, blade {:?}, joint {j} at t = {when}: drawn {got}, \
                         model {want}, {error:e} · H",
                        b.id
                    );
                }
            }
            let tip = *b.joints.last().expect("a tip");
            if tip.normalize().dot(blade.up) < 0.999 {
                bent += 1;
            }
            if (tip - *b.previous.last().expect("a tip")).length() > 1e-6 * blade.height {
                moved += 1;
            }
        }
        let n = drawn.blades.len();
        assert!(far_drawn > 0 && far_drawn < n, "{far_drawn} of {n} far");
        assert!(bent > n / 2, "{bent} of {n} bent");
        assert!(
            moved > n / 2,
            "{moved} of {n} moved since the previous frame"
        );
        assert!(touched > 20, "{touched} of {n} trampled or cut");
        eprintln!(
            "{test}: field at {at} turned {:?} scaled {}: {n} blades drawn ({far_drawn} far, {touched} trampled or \
             cut), the CPU's own ({edges} at an edge on one side only); worst joint \
             {worst:e} · H at t = {} and {}",
            turn.0.to_euler(EulerRot::YXZ),
            turn.1,
            drawn.time,
            drawn.previous_time
        );
    }
}

#[test]
fn without_read_drawn_blades_there_is_no_readback() {
    let test = "field_cull::drawn::without_read_drawn_blades_there_is_no_readback";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    let mut t = 3.0;
    let (mut app, camera, _) = app_at(Vec3::ZERO, t, 24.0);
    read_after(&mut app, camera, &mut t, 2, 0.0);
    let buffers = |app: &App| app.world().resource::<Assets<ShaderBuffer>>().len();
    let with = buffers(&app);
    app.world_mut()
        .entity_mut(camera)
        .remove::<ReadDrawnBlades>();
    for _ in 0..5 {
        app.update();
    }
    // The camera's readback buffer is gone, and no new readback arrives.
    assert_eq!(buffers(&app), with - 1, "the readback's buffer is dropped");
    app.world_mut().entity_mut(camera).remove::<DrawnBlades>();
    for _ in 0..10 {
        app.update();
    }
    assert!(app.world().get::<DrawnBlades>(camera).is_none());
    assert_eq!(buffers(&app), with - 1);
}

#[test]
fn a_camera_that_draws_more_than_its_first_room_holds_reads_them_all_once_it_has_grown() {
    let test = "field_cull::drawn::a_camera_that_draws_more_than_its_first_room_holds_reads_them_all_once_it_has_grown";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    let mut t = 3.0;
    let (mut app, camera, field) = app_at(Vec3::ZERO, t, 400.0);
    let drawn = read_after(&mut app, camera, &mut t, 4, 0.0);
    let (cpu, gpu) = cpu_and_drawn(&mut app, camera, field, &drawn);
    // A readback starts with room for 2^18 words; each blade takes 11 and 6 a joint.
    let words: usize = drawn.blades.iter().map(|b| 11 + 6 * b.joints.len()).sum();
    assert!(words > 1 << 18, "{words} words: the first room was enough");
    let (missing, extra, edges) = differences(&cpu, &gpu);
    assert!(
        missing.is_empty() && extra.is_empty(),
        "{} missing, {} extra of {}",
        missing.len(),
        extra.len(),
        cpu.kept.len()
    );
    eprintln!(
        "{test}: {} blades read back in {words} words, the CPU's own ({edges} at an edge)",
        drawn.blades.len()
    );
}

#[test]
fn with_webgpus_default_limits_a_camera_reads_back_the_blades_the_cpu_keeps_and_poses() {
    let test = "field_cull::drawn::with_webgpus_default_limits_a_camera_reads_back_the_blades_\
                the_cpu_keeps_and_poses";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    use bevy::render::renderer::RenderDevice;
    use bevy::render::settings::{WgpuLimits, WgpuSettings};
    use bevy_grass_wind::field::FieldsUnsupported;
    // A device held to WebGPU's default limits: 8 storage buffers a shader stage, 128 MiB
    // a storage binding.
    let settings = WgpuSettings {
        constrained_limits: Some(WgpuLimits::default()),
        ..default()
    };
    let at = Vec3::new(1.0, 0.0, -1.0);
    let mut t = 3.0;
    let (mut app, camera, field) = app_turned_in(
        render_app_with(t, settings),
        at,
        24.0,
        (Quat::IDENTITY, Vec3::ONE),
    );
    // A sun, so that the shadow maps' pipelines are made under the same limits.
    app.world_mut().spawn((
        DirectionalLight {
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(3.0, 10.0, 2.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    let limits = app.world().resource::<RenderDevice>().limits();
    assert_eq!(limits.max_storage_buffers_per_shader_stage, 8);
    assert_eq!(limits.max_storage_buffer_binding_size, 128 << 20);
    assert!(
        app.world().get_resource::<FieldsUnsupported>().is_none(),
        "the fields draw within WebGPU's defaults"
    );
    let models: Vec<oracle::ModelWind> = winds(at).into_iter().map(|w| w.2).collect();
    let trample = oracle::TrampleOracle::new(0.25, 3.0, 200.0);
    let drawn = read_after(&mut app, camera, &mut t, 2, 0.0);
    // What the CPU keeps: the blades in view, and those whose shadows the sun throws
    // into it (each blade's bound swept along the sun, as far as its shadow falls).
    let sun = (Vec3::ZERO - Vec3::new(3.0, 10.0, 2.0)).normalize();
    let (cpu, gpu) = cpu_and_drawn_thrown(
        &mut app,
        (camera, field),
        &drawn,
        Some((sun, 1.25 / sun.y.abs())),
    );
    let (missing, extra, _) = differences(&cpu, &gpu);
    assert!(
        missing.is_empty() && extra.is_empty(),
        "{} blades the CPU keeps were not drawn, {} drawn that it does not keep",
        missing.len(),
        extra.len()
    );
    assert!(cpu.kept.len() > 500, "{} kept", cpu.kept.len());
    let world = app.world_mut();
    let segments = world
        .get::<FieldLayout>(field)
        .expect("built")
        .spec
        .segments;
    let ids: Vec<BladeId> = drawn.blades.iter().map(|b| b.id).collect();
    let answers = answers_of(world, field, ids);
    let mut worst = 0.0f32;
    for (b, answer) in drawn.blades.iter().zip(answers) {
        let blade = answer.unwrap_or_else(|| panic!("FieldBlades knows {:?}", b.id));
        assert!((b.root - blade.root).length() <= 1e-6 * blade.root.length() + 1e-5);
        if b.joints.len() != segments as usize + 1 {
            continue;
        }
        let (now, _) = oracle_offsets(&models, &trample, &blade, segments, drawn.time);
        for (got, want) in b.joints.iter().zip(&now) {
            let error = (*got - *want).length() / blade.height;
            worst = worst.max(error);
            assert!(error <= 1e-4, "blade {:?}: {error:e} · H", b.id);
        }
    }
    eprintln!(
        "{test}: {} blades drawn and read back within WebGPU's default limits, the CPU's set, \
         worst joint {worst:e} · H",
        drawn.blades.len()
    );
}
