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
use bevy::camera::{Projection, RenderTarget, ScalingMode};
use bevy::prelude::*;
use bevy::render::render_resource::TextureFormat;
use bevy::time::TimeUpdateStrategy;
use bevy_grass_wind::field::{
    BladeId, FieldCurve, FieldLayout, GrassField, GrassFieldPlugin, GrassFields,
};
use bevy_grass_wind::grass_wind::scatter::FieldSpec;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::trample::{GrassCutter, GrassTrampler};

const SIZE: u32 = 512;

/// A field of one blade about the origin, as wide as a couple of pixels, white.
fn one_blade(seed: u64, curve: FieldCurve) -> GrassField {
    GrassField {
        spec: FieldSpec {
            half_extents: Vec2::splat(0.05),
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
            patches: None,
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
    let image = Image::new_target_texture(
        SIZE,
        SIZE,
        TextureFormat::Rgba8Unorm,
        Some(TextureFormat::Rgba8UnormSrgb),
    );
    let handle = app.world_mut().resource_mut::<Assets<Image>>().add(image);
    app.world_mut().spawn((
        Camera3d::default(),
        RenderTarget::Image(handle.clone().into()),
        Projection::Orthographic(OrthographicProjection {
            scaling_mode: ScalingMode::Fixed {
                width: 2.6,
                height: 2.6,
            },
            ..OrthographicProjection::default_3d()
        }),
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
            |In((field, index)): In<(Entity, BladeId)>, fields: GrassFields| {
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
    ] {
        // A seed whose blade faces the camera enough to be drawn wide.
        let mut seed = 1;
        let (mut app, target, root, tip) = loop {
            let (mut app, target) = render_app(one_blade(seed, curve), time);
            match touch {
                1 => drop(app.world_mut().spawn(trampler())),
                2 => drop(app.world_mut().spawn(cutter())),
                _ => {}
            }
            app.update();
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
        let what = ["", ", trampled", ", cut"][touch];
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
