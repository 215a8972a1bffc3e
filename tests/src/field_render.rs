//! A GPU field drawn for real, on whatever Vulkan driver the machine has (in CI the
//! software one, lavapipe), headless into an image: one blade, an orthographic side
//! camera, a flat unlit colour. The drawn tip lies within 2 pixels of the CPU's tip
//! projected, at two times and for two influence curves, and with the blade trampled
//! or cut (the trample map's records reach the GPU through the render world's writes).
//!
//! Without a driver the test says it did not run; with `GRASS_WIND_REQUIRE_RENDER=1`
//! (which `.ci/run` sets) that is a failure.

use std::time::Duration;

use crate::common::render_env::{NO_DRIVER, not_run, vulkan_driver};
use bevy::camera::RenderTarget;
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_grass_wind::field::{
    BladeId, EditAction, FieldBlades, FieldCurve, FieldLayout, GrassBrush, GrassEdit, GrassField,
    GrassFieldPlugin,
};
use bevy_grass_wind::grass_wind::scatter::FieldSpec;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::trample::{GrassCutter, GrassTrampler};

const SIZE: u32 = 512;

/// A field of one blade about the origin, as wide as a couple of pixels, white.
fn one_blade(seed: u64, curve: FieldCurve) -> GrassField {
    GrassField {
        spec: FieldSpec {
            half_size: Vec2::splat(0.05),
            density: 100.0,
            chunk_size: 0.1,
            seed,
            segments: 8,
            height: 1.2..1.2,
            width: 0.012..0.012,
            stiffness: 1.0..1.0,
            exponent: 2.0..2.0,
            shade: 1.0..1.0,
            follow_normal: false,
            variation: None,
            clumps: None,
        },
        curve,
        root_color: Color::WHITE,
        tip_color: Color::WHITE,
        tip_width: 1.0,
        lit: false,
        ..GrassField::default()
    }
}

/// The app: Bevy's renderer without a window, the grass and field plugins, a camera on
/// the side to an image, the seed's wind, time set by hand.
fn render_app(field: GrassField, time: f64) -> (App, Handle<Image>) {
    let mut app = App::new();
    app.add_plugins(grass_wind_tests::windowless_plugins())
        .add_plugins((GrassWindPlugin::default(), GrassFieldPlugin))
        .insert_resource(GrassClock::Manual(time))
        .insert_resource(ClearColor(Color::BLACK))
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(
            16,
        )));
    let handle = grass_wind_tests::render_target(app.world_mut(), SIZE, SIZE);
    app.world_mut().spawn((
        grass_wind_tests::ortho_camera(&handle, 2.6, 2.6),
        Transform::from_xyz(0.0, 0.6, 5.0).looking_at(Vec3::new(0.0, 0.6, 0.0), Vec3::Y),
    ));
    app.world_mut().spawn(Wind::default());
    app.world_mut().spawn(field);
    app.finish();
    app.cleanup();
    (app, handle)
}

/// Frames until a screenshot of the image shows the blade; the picture's lit pixels.
fn lit_pixels(app: &mut App, target: &Handle<Image>) -> Vec<Vec2> {
    grass_wind_tests::first_screenshot(app, target, 400, 20, |data| {
        let lit: Vec<Vec2> = data
            .chunks_exact(4)
            .enumerate()
            .filter(|(_, px)| px[0] > 128 && px[1] > 128 && px[2] > 128)
            .map(|(i, _)| {
                Vec2::new(
                    (i as u32 % SIZE) as f32 + 0.5,
                    (i as u32 / SIZE) as f32 + 0.5,
                )
            })
            .collect();
        (!lit.is_empty()).then_some(lit)
    })
    .unwrap_or_default()
}

/// The CPU's pose of the field's one blade, projected: root and tip in the image.
fn cpu_root_and_tip(app: &mut App) -> (Vec2, Vec2, f32) {
    let world = app.world_mut();
    let (field, index) = {
        let mut q = world.query::<(Entity, &FieldLayout)>();
        let (field, layout) = q.single(world).expect("one field");
        let blades = layout.blades();
        assert_eq!(blades.len(), 1, "the field holds one blade");
        (field, blades[0].0)
    };
    let pose = world
        .run_system_cached_with(
            |In((field, index)): In<(Entity, BladeId)>, fields: FieldBlades| {
                let blade = fields.blade(field, index).expect("the blade");
                let yaw_across = (blade.transform.rotation() * Vec3::X).x.abs();
                (fields.pose(&blade), yaw_across)
            },
            (field, index),
        )
        .expect("the query runs");
    let (pose, across) = pose;
    let mut q = world.query::<(&Camera, &GlobalTransform)>();
    let (camera, at) = q.single(world).expect("one camera");
    let project = |p: Vec3| camera.world_to_viewport(at, p).expect("in view");
    let root = project(pose.joints()[0]);
    let tip = project(pose.tip().expect("posed"));
    (root, tip, across)
}

#[test]
fn the_drawn_tip_is_where_the_cpu_puts_it() {
    let test = "field_render::the_drawn_tip_is_where_the_cpu_puts_it";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    // A trampler standing 0.35 m to the blade's left (it leans right), or a cutter on it.
    let trampler = || {
        (
            GrassTrampler {
                radius: 0.6,
                strength: 1.0,
            },
            Transform::from_xyz(-0.35, 0.0, 0.0),
        )
    };
    let cutter = || {
        (
            GrassCutter {
                radius: 0.3,
                keep: 0.55,
            },
            Transform::default(),
        )
    };
    for (time, curve, touch) in [
        (1.25, FieldCurve::Linear, 0),
        (3.7, FieldCurve::PowerPlusLinear, 0),
        (1.25, FieldCurve::Linear, 1),
        (3.7, FieldCurve::Power, 2),
        (1.25, FieldCurve::Linear, 3),
    ] {
        // A seed whose blade faces the camera enough to be drawn wide.
        let mut seed = 1;
        let (mut app, target, root, tip) = loop {
            let (mut app, target) = render_app(one_blade(seed, curve), time);
            match touch {
                1 => drop(app.world_mut().spawn(trampler())),
                2 => drop(app.world_mut().spawn(cutter())),
                3 => {
                    // Mowed to 0.45 of its height by a lasting edit.
                    app.update();
                    let world = app.world_mut();
                    let field = world
                        .query_filtered::<Entity, With<GrassField>>()
                        .single(world)
                        .expect("one field");
                    world.write_message(GrassEdit {
                        field,
                        brush: GrassBrush::Circle {
                            center: Vec3::ZERO,
                            radius: 1.0,
                            falloff: 0.0,
                        },
                        action: EditAction::Mow { keep: 0.45 },
                    });
                }
                _ => {}
            }
            app.update();
            if touch == 3 {
                // The CPU's blade is mowed: 0.45 of 1.2, in whole 256ths (115).
                let world = app.world_mut();
                let mut q = world.query::<&FieldLayout>();
                let blades = q.single(world).expect("one field").blades();
                assert_eq!(blades[0].1.height, 1.2 * (115.0 / 256.0));
            }
            let (root, tip, across) = cpu_root_and_tip(&mut app);
            if across > 0.7 {
                break (app, target, root, tip);
            }
            seed += 1;
        };
        assert!(
            (tip - root).length() > 50.0,
            "t = {time}: the blade is {} px tall",
            (tip - root).length()
        );
        let lit = lit_pixels(&mut app, &target);
        assert!(!lit.is_empty(), "t = {time}: nothing was drawn");
        // The drawn tip: the lit pixel farthest from the root along the blade.
        let drawn = lit
            .iter()
            .copied()
            .max_by(|a, b| {
                a.distance_squared(root)
                    .total_cmp(&b.distance_squared(root))
            })
            .expect("lit pixels");
        let miss = drawn.distance(tip);
        let what = ["", ", trampled", ", cut", ", mowed"][touch];
        eprintln!(
            "t = {time}, {curve:?}{what}: CPU tip at {tip}, drawn tip at {drawn} ({miss:.2} px), {} px lit",
            lit.len()
        );
        assert!(
            miss <= 2.0,
            "t = {time}, {curve:?}{what}: the drawn tip {drawn} is {miss:.2} px from the CPU's {tip}"
        );
    }
}

#[test]
fn the_ground_takes_the_fields_colour_far_off() {
    use bevy::core_pipeline::tonemapping::Tonemapping;
    use bevy_grass_wind::field::{FieldGroundExtension, FieldGroundMaterial};
    let test = "field_render::the_ground_takes_the_fields_colour_far_off";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    // A red soil; a green field 60 units on each side of the origin, turning from 5 to 30
    // units off; the camera 2 units up, looking down the field.
    let field = GrassField {
        spec: FieldSpec {
            half_size: Vec2::splat(60.0),
            shade: 1.0..1.0,
            ..FieldSpec::default()
        },
        root_color: Color::srgb(0.0, 1.0, 0.0),
        tip_color: Color::srgb(0.0, 1.0, 0.0),
        fade_start: Some(20.0),
        fade_distance: 10.0,
        lod: None,
        ..GrassField::default()
    };
    let ground = FieldGroundExtension {
        settings: bevy_grass_wind::field::FieldGroundUniform {
            near: 5.0,
            ..FieldGroundExtension::for_field(&field, Vec3::ZERO).settings
        },
    };
    assert_eq!(ground.settings.far, 30.0, "to the fade's end");
    assert_eq!(ground.settings.far_color, Vec4::new(0.0, 1.0, 0.0, 1.0));
    let mut app = App::new();
    app.add_plugins(grass_wind_tests::windowless_plugins())
        .add_plugins((GrassWindPlugin::default(), GrassFieldPlugin))
        .insert_resource(ClearColor(Color::BLACK));
    let target = grass_wind_tests::render_target(app.world_mut(), SIZE, SIZE);
    let camera = app
        .world_mut()
        .spawn((
            Camera3d::default(),
            Tonemapping::None,
            RenderTarget::Image(target.clone().into()),
            Transform::from_xyz(0.0, 2.0, 0.0).looking_to(Vec3::new(0.0, -0.12, -1.0), Vec3::Y),
        ))
        .id();
    let soil = LinearRgba::rgb(0.8, 0.0, 0.0);
    let material = app
        .world_mut()
        .resource_mut::<Assets<FieldGroundMaterial>>()
        .add(FieldGroundMaterial {
            base: StandardMaterial {
                base_color: soil.into(),
                unlit: true,
                ..default()
            },
            extension: ground,
        });
    let mesh = app
        .world_mut()
        .resource_mut::<Assets<Mesh>>()
        .add(Plane3d::default().mesh().size(400.0, 400.0));
    app.world_mut()
        .spawn((Mesh3d(mesh), MeshMaterial3d(material)));
    app.finish();
    app.cleanup();
    app.update();
    let data = grass_wind_tests::first_screenshot(&mut app, &target, 300, 20, |data| {
        data.chunks_exact(4)
            .any(|px| px[1] > 128)
            .then(|| data.to_vec())
    })
    .expect("the ground is drawn");
    let world = app.world_mut();
    let (cam, at) = world
        .query::<(&Camera, &GlobalTransform)>()
        .get(world, camera)
        .expect("the camera");
    let encode = |v: f32| (Srgba::from(LinearRgba::rgb(v, 0.0, 0.0)).red * 255.0).round();
    let (mut near, mut turning, mut far, mut outside, mut worst) = (0, 0, 0, 0, 0.0f32);
    // Down the middle column, each row's pixel center against the ground's colour there.
    let x = SIZE / 2;
    for y in (0..SIZE).step_by(3) {
        let Ok(ray) = cam.viewport_to_world(at, Vec2::new(x as f32 + 0.5, y as f32 + 0.5)) else {
            continue;
        };
        let Some(t) = ray.intersect_plane(Vec3::ZERO, InfinitePlane3d::new(Vec3::Y)) else {
            continue;
        };
        let point = ray.get_point(t);
        if point.length() > 150.0 {
            continue;
        }
        let want = ground.color_at(soil.to_vec4(), point, at.translation());
        let px = &data[((y * SIZE + x) * 4) as usize..][..2];
        let (r, g) = (f32::from(px[0]), f32::from(px[1]));
        let error = (r - encode(want.x)).abs().max((g - encode(want.y)).abs());
        worst = worst.max(error);
        // Within a few levels, and one pixel's step of distance.
        assert!(
            error <= 6.0,
            "row {y}, ground at {point}: drawn ({r}, {g}), CPU {want} ({}, {})",
            encode(want.x),
            encode(want.y)
        );
        let d = point.distance(at.translation());
        match (point.z.abs() > 60.0, d) {
            (true, _) => outside += 1,
            (_, d) if d < 5.0 => near += 1,
            (_, d) if d < 30.0 => turning += 1,
            _ => far += 1,
        }
    }
    eprintln!(
        "ground rows: {near} soil, {turning} turning, {far} the field's colour, {outside} \
         past the field; worst {worst} levels"
    );
    assert!(near > 5 && turning > 5 && far > 3 && outside > 1);
}

#[test]
fn a_camera_of_lower_detail_fades_the_field_out_nearer() {
    use bevy_grass_wind::field::FieldCamera;
    let test = "field_render::a_camera_of_lower_detail_fades_the_field_out_nearer";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    // The blade's root is 5.04 units from the camera, and the field fades out from 6 to
    // 7: at a detail of 0.9 the camera sees it 5.6 away and draws it; at 0.5, 10.1 away,
    // past the fade.
    let field = GrassField {
        fade_start: Some(6.0),
        fade_distance: 1.0,
        ..one_blade(7, FieldCurve::Power)
    };
    let (mut app, target) = render_app(field, 1.0);
    let world = app.world_mut();
    let camera = world
        .query_filtered::<Entity, With<Camera3d>>()
        .single(world)
        .expect("one camera");
    world.entity_mut(camera).insert(FieldCamera { detail: 0.9 });
    // A second camera by the blade, in full detail, looking away into an image of its
    // own: it keeps the chunk spawned (the first camera's own range, 3.5 at 0.5, would
    // not), so the first camera's view gets the chunk and its shader must fade it.
    let other = grass_wind_tests::render_target(world, 64, 64);
    world.spawn((
        Camera3d::default(),
        Camera {
            order: 1,
            ..default()
        },
        RenderTarget::Image(other.into()),
        Transform::from_xyz(0.0, 0.6, -2.0).looking_to(Vec3::NEG_Z, Vec3::Y),
    ));
    let lit = |data: &[u8]| {
        data.chunks_exact(4)
            .filter(|px| px[0] > 128 && px[1] > 128 && px[2] > 128)
            .count()
    };
    assert!(
        !lit_pixels(&mut app, &target).is_empty(),
        "at a detail of 0.9 the blade is drawn"
    );
    let set = |app: &mut App, detail: f32| {
        app.world_mut()
            .entity_mut(camera)
            .insert(FieldCamera { detail });
    };
    set(&mut app, 0.5);
    let faded = grass_wind_tests::first_screenshot(&mut app, &target, 60, 10, |d| Some(lit(d)))
        .expect("a screenshot");
    assert_eq!(faded, 0, "at a detail of 0.5 the blade is past the fade");
    let table = app
        .world()
        .resource::<bevy_grass_wind::field::FieldCameras>();
    assert_eq!(
        table.cameras.len(),
        1,
        "the camera of lower detail is listed"
    );
    assert_eq!(table.floor(), 0.5);
    set(&mut app, 0.9);
    let back = grass_wind_tests::first_screenshot(&mut app, &target, 60, 10, |d| Some(lit(d)))
        .expect("a screenshot");
    assert!(back > 0, "at 0.9 again the blade is drawn again");
    eprintln!("{test}: lit pixels at detail 0.5: {faded}, at 0.9: {back}");
}
