//! Steady frames make nothing: once the field draws, a still camera's frames make no
//! buffer and no bind group in the fields' render world (`FieldGpuObjects`, counted where
//! the plugin makes them), with the field pass, the cull, a sun's shadow maps and the
//! readback running each frame.

use bevy::prelude::*;
use bevy::render::RenderApp;
use bevy_grass_wind::field::{DrawnBlades, FieldPassSettings, FieldShadows, ReadDrawnBlades};

use crate::common::render_env::{NO_DRIVER, not_run, vulkan_driver};
use bevy_grass_wind::field::render_world::FieldGpuObjects;

fn made(app: &App) -> FieldGpuObjects {
    *app.sub_app(RenderApp).world().resource::<FieldGpuObjects>()
}

fn drawn(app: &App, camera: Entity) -> usize {
    app.world()
        .get::<DrawnBlades>(camera)
        .map_or(0, |d| d.blades.len())
}

#[test]
fn a_still_cameras_frames_make_no_buffer_and_no_bind_group() {
    let test = "field_cull::steady::a_still_cameras_frames_make_no_buffer_and_no_bind_group";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    let (mut app, camera, _field) =
        super::app_with(FieldPassSettings::default(), Some(FieldShadows::Full));
    app.world_mut().entity_mut(camera).insert(ReadDrawnBlades);
    let mut frames = 0;
    while drawn(&app, camera) == 0 {
        app.update();
        frames += 1;
        assert!(
            frames < 300,
            "the field is drawn and read back within 300 frames"
        );
    }
    // A few frames more: the readback's own buffers settle.
    for _ in 0..5 {
        app.update();
    }
    let before = made(&app);
    assert!(
        before.buffers > 0 && before.bind_groups > 0,
        "the plugin counts what it makes: {before:?}"
    );
    for _ in 0..30 {
        app.update();
    }
    let after = made(&app);
    assert_eq!(
        after, before,
        "30 frames of a still camera made GPU objects ({before:?} before them)"
    );
    let blades = drawn(&app, camera);
    assert!(
        blades > 100,
        "the field still draws: {blades} blades read back"
    );
    eprintln!(
        "{test}: {} buffers and {} bind groups made in warming up, none in 30 still frames \
         ({blades} blades drawn a frame)",
        before.buffers, before.bind_groups
    );
}
