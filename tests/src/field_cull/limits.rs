//! Fields past the device's limits, in an app with the real renderer held to WebGPU's
//! default limits (128 MiB a storage binding): a field whose instances would pass the
//! binding limit, a heightmap of 16k × 16k samples and a density image past the limits.
//! Each is said once, naming its field, its value and the limit; the app runs 30 frames
//! and goes on, and what fits is drawn.

use bevy::asset::RenderAssetUsages;
use bevy::camera::RenderTarget;
use bevy::prelude::*;
use bevy::render::render_resource::{Extent3d, TextureDimension, TextureFormat};
use bevy::render::settings::{WgpuLimits, WgpuSettings};
use bevy_grass_wind::field::{
    DEFAULT_BINDING_BYTES, FieldHeightmap, FieldLayout, FieldPassSettings, FieldSlots, GrassField,
    MAX_IMAGE_SAMPLES, instance_bytes,
};
use bevy_grass_wind::grass_wind::scatter::FieldSpec;
use bevy_grass_wind::prelude::*;

use crate::bad_input::Warnings;
use crate::common::render_env::{NO_DRIVER, not_run, vulkan_driver};

/// A one-channel image of `w` × `h`, kept in the main world only (as a field's maps are
/// read there), every sample `value`.
fn big_image(w: u32, h: u32, value: u8) -> Image {
    Image::new(
        Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        vec![value; (w as usize) * (h as usize)],
        TextureFormat::R8Unorm,
        RenderAssetUsages::MAIN_WORLD,
    )
}

fn small(at: f32) -> FieldSpec {
    FieldSpec {
        half_size: Vec2::splat(3.0),
        density: 20.0,
        chunk_size: 2.0,
        seed: at as u64,
        ..FieldSpec::default()
    }
}

#[test]
fn fields_past_the_limits_are_said_once_and_the_app_runs_on() {
    let test = "field_cull::limits::fields_past_the_limits_are_said_once_and_the_app_runs_on";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    let settings = WgpuSettings {
        constrained_limits: Some(WgpuLimits::default()),
        ..default()
    };
    let mut app = super::render_app_with(2.0, settings);
    // A budget past the binding limit.
    app.insert_resource(FieldPassSettings {
        max_instance_bytes: 1 << 31,
        ..default()
    });
    let target = grass_wind_tests::render_target(app.world_mut(), 64, 48);
    app.world_mut().spawn((
        Camera3d::default(),
        RenderTarget::Image(target.into()),
        Transform::from_xyz(0.0, 3.0, 9.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    app.world_mut().spawn(Wind::default());
    // 1: 625 chunks of 6,400 blades, 409,600 bytes a chunk: 256 MB of instances were
    // every chunk to have a slot. Out of the camera's view, far behind it.
    let wide = app
        .world_mut()
        .spawn((
            GrassField {
                spec: FieldSpec {
                    half_size: Vec2::splat(100.0),
                    density: 100.0,
                    chunk_size: 8.0,
                    seed: 1,
                    ..FieldSpec::default()
                },
                ..GrassField::default()
            },
            Transform::from_xyz(0.0, 0.0, 400.0),
        ))
        .id();
    // 2: a heightmap of 16,384 × 16,384 samples (1 GiB as floats).
    let huge = app
        .world_mut()
        .resource_mut::<Assets<Image>>()
        .add(big_image(16_384, 16_384, 128));
    let hilly = app
        .world_mut()
        .spawn((
            GrassField {
                spec: small(2.0),
                heightmap: Some(FieldHeightmap {
                    image: huge,
                    height: 2.0,
                }),
                ..GrassField::default()
            },
            Transform::from_xyz(-4.0, 0.0, 0.0),
        ))
        .id();
    // 3: a density map of 8,192 × 4,096 samples, past MAX_IMAGE_SAMPLES.
    let dense = app
        .world_mut()
        .resource_mut::<Assets<Image>>()
        .add(big_image(8_192, 4_096, 255));
    let thinned = app
        .world_mut()
        .spawn((
            GrassField {
                spec: small(3.0),
                density_map: Some(dense),
                ..GrassField::default()
            },
            Transform::from_xyz(4.0, 0.0, 0.0),
        ))
        .id();
    app.finish();
    app.cleanup();
    let (warnings, _guard) = Warnings::capture(&mut app);
    for _ in 0..30 {
        app.update();
    }
    let logged = warnings.logged();
    let said = |field: Entity, what: &str| {
        logged
            .iter()
            .filter(|w| w.contains(&format!("GrassField on {field}")) && w.contains(what))
            .count()
    };
    // Each said once, with its value and its limit.
    let limit = DEFAULT_BINDING_BYTES.to_string();
    assert_eq!(said(wide, "2147483648"), 1, "{logged:#?}");
    assert_eq!(said(wide, &limit), 1, "{logged:#?}");
    assert_eq!(said(hilly, "16384 × 16384"), 1, "{logged:#?}");
    assert_eq!(
        said(hilly, &MAX_IMAGE_SAMPLES.to_string()),
        1,
        "{logged:#?}"
    );
    assert_eq!(said(thinned, "8192 × 4096"), 1, "{logged:#?}");
    // What fits is built: the instances within the limit, the fields without the maps.
    let world = app.world();
    let layout = world.get::<FieldLayout>(wide).expect("built");
    let slots = world.get::<FieldSlots>(wide).expect("its slots");
    let per_chunk = u64::from(layout.spec.blades_per_chunk());
    let bytes = u64::from(slots.capacity()) * per_chunk * instance_bytes(6, layout.previous);
    assert!(
        slots.capacity() > 0 && bytes <= DEFAULT_BINDING_BYTES,
        "{bytes} bytes"
    );
    assert!(
        world
            .get::<FieldLayout>(hilly)
            .expect("built")
            .heights
            .is_none(),
        "built without the heightmap"
    );
    let thin = world.get::<FieldLayout>(thinned).expect("built");
    assert!(
        thin.density.is_none() && thin.valid,
        "built without the density map"
    );
    eprintln!(
        "{test}: {} warnings in 30 frames, the app ran on; {} slots of {bytes} bytes for the \
         wide field",
        logged.len(),
        slots.capacity()
    );
}
