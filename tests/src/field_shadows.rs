//! A field's shadows (`FieldShadows`): `Off` draws its chunks in no shadow view, `Near`
//! thins the shadows out between 3/4 of its distance and all of it (the field's settings
//! say where, for the shader), `Full` keeps them all, and a bad distance is reported and
//! every blade casts. Rendered (on whatever Vulkan driver the machine has; lavapipe in
//! CI): the ground beside a `Near` strip is shadowed near the camera as beside a `Full`
//! one, lit as if no grass stood there past the distance, and in between the shadows thin
//! out gradually, with no step.

use bevy::light::NotShadowCaster;
use bevy::prelude::*;
use bevy_grass_wind::field::{
    FieldChunkOf, FieldLayout, FieldShadows, GrassField, GrassFieldMaterial,
};
use bevy_grass_wind::grass_wind::scatter::FieldSpec;

use crate::common::render_env::{NO_DRIVER, not_run, vulkan_driver};
use crate::field::app;

fn field(shadows: FieldShadows, x: f32) -> (GrassField, Transform) {
    (
        GrassField {
            spec: FieldSpec {
                half_size: Vec2::splat(3.0),
                density: 10.0,
                chunk_size: 2.0,
                ..FieldSpec::default()
            },
            shadows,
            ..GrassField::default()
        },
        Transform::from_xyz(x, 0.0, 0.0),
    )
}

#[test]
fn shadows_off_near_and_full_reach_the_chunks_and_the_shader() {
    let cases = [
        (FieldShadows::Off, None, true),
        (FieldShadows::Near(40.0), Some((30.0, 40.0)), false),
        (FieldShadows::Full, None, false),
        // Refused: every blade casts.
        (FieldShadows::Near(f32::NAN), None, false),
        (FieldShadows::Near(-5.0), None, false),
        (FieldShadows::Near(f32::INFINITY), None, false),
    ];
    let mut app = app(1.0);
    let fields: Vec<Entity> = cases
        .iter()
        .enumerate()
        .map(|(i, (shadows, _, _))| app.world_mut().spawn(field(*shadows, 10.0 * i as f32)).id())
        .collect();
    app.update();
    let world = app.world_mut();
    let mut chunks = world.query::<(&FieldChunkOf, Has<NotShadowCaster>)>();
    let chunks: Vec<(Entity, bool)> = chunks.iter(world).map(|(of, no)| (of.0, no)).collect();
    for (&entity, (shadows, range, off)) in fields.iter().zip(cases) {
        let mine: Vec<bool> = chunks
            .iter()
            .filter(|(of, _)| *of == entity)
            .map(|(_, no)| *no)
            .collect();
        assert_eq!(mine.len(), 9, "{shadows:?}: 3 × 3 chunks");
        assert!(
            mine.iter().all(|&no| no == off),
            "{shadows:?}: every chunk casts {}",
            !off
        );
        let layout = world.get::<FieldLayout>(entity).expect("built");
        assert!(
            layout.valid,
            "{shadows:?}: the field is drawn whatever its shadows"
        );
        let material = world
            .resource::<Assets<GrassFieldMaterial>>()
            .get(&layout.material)
            .expect("its material");
        let params = material.extension.params;
        let want = range.unwrap_or((f32::MAX, f32::MAX));
        assert_eq!(
            (params.shadow_start, params.shadow_end),
            want,
            "{shadows:?}: the shader's shadow range"
        );
    }
    for bad in [f32::NAN, -5.0, 0.0, f32::INFINITY] {
        let e = FieldShadows::Near(bad).range().expect_err("refused");
        let text = e.to_string();
        assert!(
            text.contains("shadows") && text.contains("> 0"),
            "{bad}: {text}"
        );
    }
    assert_eq!(FieldShadows::default(), FieldShadows::Full);
}

/// A strip of tall, wide, windless blades along X, 60 × 1 units about `z`.
fn strip(shadows: FieldShadows, z: f32) -> (GrassField, Transform) {
    (
        GrassField {
            spec: FieldSpec {
                half_size: Vec2::new(30.0, 0.5),
                density: 200.0,
                chunk_size: 2.0,
                segments: 3,
                height: 1.0..1.0,
                width: 0.1..0.1,
                ..FieldSpec::default()
            },
            shadows,
            lod: None,
            fade_start: None,
            ..GrassField::default()
        },
        Transform::from_xyz(0.0, 0.0, z),
    )
}

#[test]
fn near_shadows_thin_out_blade_by_blade_with_the_distance_from_the_camera() {
    use bevy::core_pipeline::tonemapping::Tonemapping;
    use bevy::light::{CascadeShadowConfigBuilder, DirectionalLightShadowMap};
    use bevy_grass_wind::field::GrassFieldPlugin;
    use bevy_grass_wind::prelude::*;
    let test =
        "field_shadows::near_shadows_thin_out_blade_by_blade_with_the_distance_from_the_camera";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    const W: u32 = 1024;
    const H: u32 = 256;
    // A `Near(24)` strip at z = 3 and a `Full` one at z = −3, no wind; the sun from +Z at
    // 45°, so each strip's shadows fall on the ground 0.5 to 1.5 units towards −Z of it;
    // an orthographic camera 12 units above the origin, looking down. A blade's root is
    // √(x² + 153) from the camera: `Near(24)` casts every shadow to 18 (|x| < 13.2) and
    // none past 24 (|x| > 20.6).
    let mut app = App::new();
    app.add_plugins(grass_wind_tests::windowless_plugins())
        .add_plugins((GrassWindPlugin::default(), GrassFieldPlugin))
        .insert_resource(ClearColor(Color::BLACK))
        .insert_resource(DirectionalLightShadowMap { size: 4096 });
    let target = grass_wind_tests::render_target(app.world_mut(), W, H);
    let eye = Vec3::new(0.0, 12.0, 0.0);
    let camera = app
        .world_mut()
        .spawn((
            grass_wind_tests::ortho_camera(&target, 64.0, 16.0),
            Tonemapping::None,
            Transform::from_translation(eye).looking_at(Vec3::ZERO, Vec3::NEG_Z),
        ))
        .id();
    app.world_mut().spawn((
        DirectionalLight {
            shadow_maps_enabled: true,
            illuminance: 2_000.0,
            ..default()
        },
        CascadeShadowConfigBuilder {
            num_cascades: 1,
            maximum_distance: 40.0,
            ..default()
        }
        .build(),
        Transform::default().looking_to(Vec3::new(0.0, -1.0, -1.0), Vec3::Y),
    ));
    let ground = app
        .world_mut()
        .resource_mut::<Assets<StandardMaterial>>()
        .add(StandardMaterial {
            base_color: Color::WHITE,
            perceptual_roughness: 1.0,
            reflectance: 0.0,
            ..default()
        });
    let plane = app
        .world_mut()
        .resource_mut::<Assets<Mesh>>()
        .add(Plane3d::default().mesh().size(80.0, 30.0));
    app.world_mut()
        .spawn((Mesh3d(plane), MeshMaterial3d(ground)));
    app.world_mut().spawn(strip(FieldShadows::Near(24.0), 3.0));
    app.world_mut().spawn(strip(FieldShadows::Full, -3.0));
    app.finish();
    app.cleanup();
    // Once, so that the camera knows its target's size.
    app.update();
    let world = app.world_mut();
    let (cam, at) = {
        let mut q = world.query::<(&Camera, &GlobalTransform)>();
        let (c, t) = q.get(world, camera).expect("the camera");
        (c.clone(), *t)
    };
    // Each pixel's ground point.
    let ground_at = |x: u32, y: u32| {
        let ray = cam
            .viewport_to_world(&at, Vec2::new(x as f32 + 0.5, y as f32 + 0.5))
            .ok()?;
        let t = ray.intersect_plane(Vec3::ZERO, InfinitePlane3d::new(Vec3::Y))?;
        Some(ray.get_point(t))
    };
    // The mean red level of the pixels whose ground is within `band` of Z, per unit of X
    // from −30 to 30 (index 0 is [−30, −29)).
    let bands = |data: &[u8], band: (f32, f32)| {
        let mut sums = [(0.0f32, 0u32); 60];
        for y in 0..H {
            for x in 0..W {
                let Some(p) = ground_at(x, y) else { continue };
                if p.z < band.0 || p.z > band.1 || p.x.abs() >= 30.0 {
                    continue;
                }
                let i = (p.x + 30.0).floor() as usize;
                sums[i].0 += f32::from(data[((y * W + x) * 4) as usize]);
                sums[i].1 += 1;
            }
        }
        sums.map(|(sum, n)| sum / n.max(1) as f32)
    };
    let (near_band, full_band, lit_band) = ((1.8, 2.2), (-4.2, -3.8), (-0.5, 0.5));
    let data = grass_wind_tests::first_screenshot(&mut app, &target, 300, 10, |data| {
        // Until the ground is lit and the field's shadows fall on it.
        let lit = bands(data, lit_band);
        let full = bands(data, full_band);
        (lit[30] > 100.0 && full[30] < 0.7 * lit[30]).then(|| data.to_vec())
    })
    .expect("the ground is lit and the full strip casts its shadows");
    let (near, full, lit) = (
        bands(&data, near_band),
        bands(&data, full_band),
        bands(&data, lit_band),
    );
    let root_distance = |i: usize| ((i as f32 - 29.5).powi(2) + 153.0).sqrt();
    let mean = |v: &[f32; 60], keep: &dyn Fn(f32) -> bool| {
        let picked: Vec<f32> = (0..60)
            .filter(|&i| keep(root_distance(i)))
            .map(|i| v[i])
            .collect();
        picked.iter().sum::<f32>() / picked.len() as f32
    };
    let inside = |d: f32| d < 17.0;
    let outside = |d: f32| d > 25.0;
    let light = mean(&lit, &|_| true);
    let shade = mean(&full, &|_| true);
    eprintln!(
        "lit ground {light:.1}; the Full strip's shadow {shade:.1} (near {:.1}, far {:.1}); \
         the Near strip's: near {:.1}, far {:.1}; per unit of x: {:?}",
        mean(&full, &inside),
        mean(&full, &outside),
        mean(&near, &inside),
        mean(&near, &outside),
        near.map(|v| v.round() as i32)
    );
    let contrast = light - shade;
    assert!(
        contrast > 40.0,
        "the shadows show: lit {light}, shadowed {shade}"
    );
    // Full casts everywhere along its strip.
    assert!(
        light - mean(&full, &outside) > 0.8 * contrast,
        "a Full strip's far blades cast"
    );
    // Near casts as Full does near the camera, and nothing past its distance.
    assert!(
        (mean(&near, &inside) - mean(&full, &inside)).abs() < 0.1 * contrast,
        "a Near strip's blades within 3/4 of its distance cast as a Full strip's do"
    );
    assert!(
        (mean(&near, &outside) - light).abs() < 0.05 * contrast,
        "past its distance a Near strip casts nothing: {} against {light}",
        mean(&near, &outside)
    );
    // In between, the shadow thins out unit by unit, blade by blade: a few steps of
    // neither shadow nor light, none a step of more than half the contrast.
    let mut between = 0;
    for side in [(0..30).collect::<Vec<usize>>(), (30..60).rev().collect()] {
        for pair in side.windows(2) {
            let (a, b) = (near[pair[0]], near[pair[1]]);
            assert!(
                (a - b).abs() < 0.5 * contrast,
                "the Near shadow steps from {b} to {a} between x = {} and {}",
                pair[1] as f32 - 30.0,
                pair[0] as f32 - 30.0
            );
        }
        between += side
            .iter()
            .filter(|&&i| {
                let v = near[i];
                v > shade + 0.2 * contrast && v < light - 0.2 * contrast
            })
            .count();
    }
    assert!(between >= 4, "{between} units of x partly shadowed");
}
