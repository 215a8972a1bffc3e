//! Lasting edits through the real renderer: after clears (a disc with a fading rim, a
//! turned rectangle, one over a mow), a restore and a mow, the blades the cull keeps for
//! the camera are those the CPU's edited field says it sees, blade for blade.

use super::*;
use bevy_grass_wind::field::{EditAction, GrassBrush, GrassEdit};

#[test]
fn the_blades_kept_under_edits_are_those_the_cpu_keeps() {
    let test = "field_cull::edits::the_blades_kept_under_edits_are_those_the_cpu_keeps";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    let (mut app, camera, field) = app(FieldPassSettings::default());
    // The field drawn once before its edits.
    let _ = kept_and_counts(&mut app);
    let circle = |x: f32, z: f32, radius: f32, falloff: f32| GrassBrush::Circle {
        center: Vec3::new(x, 0.0, z),
        radius,
        falloff,
    };
    for (brush, action) in [
        (circle(0.0, 0.0, 3.0, 1.5), EditAction::Clear),
        (
            GrassBrush::Rect {
                center: Vec3::new(4.0, 0.0, -3.0),
                half_size: Vec2::new(2.0, 1.0),
                yaw: 0.6,
            },
            EditAction::Clear,
        ),
        (circle(1.0, 0.5, 1.0, 0.0), EditAction::Restore),
        (circle(-3.0, 3.0, 2.5, 1.0), EditAction::Mow { keep: 0.3 }),
        (circle(-2.0, 2.0, 1.5, 0.5), EditAction::Clear),
    ] {
        app.world_mut().write_message(GrassEdit {
            field,
            brush,
            action,
        });
    }
    // Small clears over the whole field, one in every tile of 4 m: the mask's table then
    // holds tiles that share a slot, so the shader's lookup must probe past the first.
    for x in -2..2 {
        for z in -2..2 {
            app.world_mut().write_message(GrassEdit {
                field,
                brush: circle(x as f32 * 4.0 + 2.5, z as f32 * 4.0 + 1.5, 0.6, 0.2),
                action: EditAction::Clear,
            });
        }
    }
    let (kept, counts) = kept_and_counts(&mut app);
    let world = app.world_mut();
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    let mask = layout.edits.as_ref().expect("the layout has the edits");
    let (_, slots, probes) = mask.gpu_floats();
    assert!(
        probes >= 2,
        "{} tiles in {slots} slots, at most {probes} probes: no lookup probes past the first",
        mask.tiles()
    );
    let spec = world.get::<GrassField>(field).expect("a field").clone();
    let slots = world.get::<FieldSlots>(field).expect("slots").clone();
    let of_slot = slots_in_use(&layout, &slots);
    let gpu_set = by_id(
        &kept[..counts[0] as usize],
        &of_slot,
        layout.spec.blades_per_chunk(),
    );
    let (eye, planes) = camera_planes(world, camera);
    let cells: Vec<(u32, u32)> = of_slot.values().copied().collect();
    let cpu = oracle(&layout, &spec, &cells, eye, &planes, 0.0);
    let (missing, extra, edge_differ) = differences(&cpu, &gpu_set);
    assert!(
        missing.is_empty() && extra.is_empty(),
        "the CPU keeps {} edited blades and the GPU {}: {} kept by the CPU only ({:?}…), {} by \
         the GPU only ({:?}…)",
        cpu.kept.len(),
        gpu_set.len(),
        missing.len(),
        &missing[..missing.len().min(4)],
        extra.len(),
        &extra[..extra.len().min(4)]
    );
    // The edits took blades out of the view: the same field unedited keeps more.
    let plain = FieldLayout {
        edits: None,
        ..layout.clone()
    };
    let unedited = oracle(&plain, &spec, &cells, eye, &planes, 0.0);
    let cleared = unedited.kept.len() - cpu.kept.len();
    assert!(cleared > 200, "the edits cleared {cleared} blades in view");
    eprintln!(
        "{test}: {} blades kept under the edits, the CPU's own ({cleared} cleared in view, \
         {edge_differ} at the frustum's edge on one side only)",
        gpu_set.len()
    );
}
