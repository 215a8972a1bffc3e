//! The field cull, read back from a real render on whatever Vulkan driver the machine has
//! (in CI the software one, lavapipe): the blades the GPU kept for a camera are the ones
//! the CPU says that camera draws. The CPU's answer comes from its own rules, not from
//! the shader: the blade exists (`FieldLayout::blade`), the camera's fade and level of
//! detail keep it at some level (`GrassField::blade_scale`, the rules the thinning test
//! checks against the shader), and a sphere about its root, its height plus its widened
//! width across, meets the camera's frustum (Bevy's `Frustum::intersects_sphere`, far
//! plane left out, as Bevy culls meshes). Blades within a hair of the frustum's edge may
//! fall either way in f32; they are counted and reported, and no other may differ.
//!
//! Without a driver the test says it did not run; with `GRASS_WIND_REQUIRE_RENDER=1`
//! (which `.ci/run` sets) that is a failure.

use std::collections::BTreeSet;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use crate::common::render_env::{NO_DRIVER, not_run, vulkan_driver};
use bevy::camera::RenderTarget;
use bevy::camera::primitives::{Frustum, Sphere};
use bevy::prelude::*;
use bevy::render::gpu_readback::{Readback, ReadbackComplete};
use bevy::render::storage::ShaderBuffer;
use bevy::time::TimeUpdateStrategy;
use bevy_grass_wind::field::{
    BladeId, COUNTS_EVERY, FieldDrawn, FieldLayout, FieldLod, FieldPassSettings, FieldSlots,
    FieldStats, GrassField, GrassFieldPlugin, MAX_FIELD_VIEWS,
};
use bevy_grass_wind::grass_wind::scatter::FieldSpec;
use bevy_grass_wind::prelude::*;

/// A 16 × 16 field with a level of detail and a fade, seen by a perspective camera from
/// one side, looking across it: part of it is out of the view, part thinned, part far.
fn app(settings: FieldPassSettings) -> (App, Entity, Entity) {
    let mut app = App::new();
    app.insert_resource(settings);
    app.add_plugins(grass_wind_tests::windowless_plugins())
        .add_plugins((GrassWindPlugin::default(), GrassFieldPlugin))
        .insert_resource(GrassClock::Manual(2.0))
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(
            16,
        )));
    let target = grass_wind_tests::render_target(app.world_mut(), 96, 64);
    let camera = app
        .world_mut()
        .spawn((
            Camera3d::default(),
            RenderTarget::Image(target.into()),
            Transform::from_xyz(-6.0, 1.2, 7.0).looking_at(Vec3::new(3.0, 0.0, -2.0), Vec3::Y),
        ))
        .id();
    app.world_mut().spawn(Wind::default());
    let field = app
        .world_mut()
        .spawn(GrassField {
            spec: FieldSpec {
                half_extents: Vec2::splat(8.0),
                density: 40.0,
                chunk_size: 2.0,
                seed: 515,
                ..FieldSpec::default()
            },
            lod: Some(FieldLod {
                distance: 5.0,
                margin: 2.0,
                blades: 0.4,
                segments: 2,
            }),
            fade_start: Some(9.0),
            fade_distance: 3.0,
            ..GrassField::default()
        })
        .id();
    app.finish();
    app.cleanup();
    (app, camera, field)
}

/// The words of a buffer, read back once.
fn read_words(app: &mut App, buffers: &[Handle<ShaderBuffer>]) -> Vec<Vec<u32>> {
    let slots: Vec<Arc<Mutex<Option<Vec<u32>>>>> = buffers.iter().map(|_| Arc::default()).collect();
    for (buffer, slot) in buffers.iter().zip(&slots) {
        let slot = slot.clone();
        app.world_mut()
            .spawn(Readback::buffer(buffer.clone()))
            .observe(move |event: On<ReadbackComplete>, mut commands: Commands| {
                let words = event
                    .data
                    .chunks_exact(4)
                    .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
                    .collect();
                // The first frame's copy only: both buffers from the same frame.
                let mut slot = slot.lock().expect("slot");
                if slot.is_none() {
                    *slot = Some(words);
                }
                commands.entity(event.entity).despawn();
            });
    }
    for _ in 0..100 {
        app.update();
        if slots.iter().all(|s| s.lock().expect("slot").is_some()) {
            return slots
                .iter()
                .map(|s| s.lock().expect("slot").take().expect("read"))
                .collect();
        }
    }
    panic!("no readback in 100 frames");
}

#[test]
fn the_blades_kept_for_a_camera_are_those_the_cpu_says_it_sees() {
    let test = "field_cull::the_blades_kept_for_a_camera_are_those_the_cpu_says_it_sees";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    let (mut app, camera, field) = app(FieldPassSettings::default());
    // Until the field is built, its chunks in view have slots, and the cull's pipeline
    // is ready and has run.
    let (kept, counts) = kept_and_counts(&mut app);
    let (kept, counts) = (&kept, &counts);
    let drawn = app.world().resource::<FieldDrawn>().clone();
    assert_eq!(counts.len(), MAX_FIELD_VIEWS as usize + 1);
    assert_eq!(
        counts[MAX_FIELD_VIEWS as usize], 0,
        "every kept blade found room"
    );
    // No light casts shadows here: the camera is the only view.
    assert!(counts[1..MAX_FIELD_VIEWS as usize].iter().all(|&n| n == 0));
    // The GPU's: the camera's share, each its place in the instances.
    let world = app.world_mut();
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    let spec = world.get::<GrassField>(field).expect("a field").clone();
    let slots = world.get::<FieldSlots>(field).expect("slots").clone();
    let per_chunk = layout.spec.blades_per_chunk();
    let (cx, cz) = layout.spec.grid();
    let mut of_slot = std::collections::HashMap::new();
    for cell in (0..cz).flat_map(|z| (0..cx).map(move |x| (x, z))) {
        if let Some(slot) = slots.slot(cell) {
            of_slot.insert(slot, cell);
        }
    }
    assert!(of_slot.len() > 4, "chunks in view: {}", of_slot.len());
    let gpu: Vec<BladeId> = kept[..counts[0] as usize]
        .iter()
        .map(|&k| BladeId {
            cell: *of_slot.get(&(k / per_chunk)).expect("a slot in use"),
            index: k % per_chunk,
        })
        .collect();
    let gpu_set: BTreeSet<(u32, u32, u32)> = gpu
        .iter()
        .map(|id| (id.cell.0, id.cell.1, id.index))
        .collect();
    assert_eq!(gpu_set.len(), gpu.len(), "each blade kept once");
    // The CPU's, over the same chunks.
    let (frustum, eye) = {
        let mut q = world.query::<(&Frustum, &GlobalTransform)>();
        let (f, t) = q.get(world, camera).expect("the camera");
        (*f, t.translation())
    };
    let (mut cpu, mut edge) = (BTreeSet::new(), BTreeSet::new());
    let (mut out_of_view, mut thinned) = (0, 0);
    for (&_, &cell) in &of_slot {
        for index in 0..per_chunk {
            let id = BladeId { cell, index };
            let Some(blade) = layout.blade(id) else {
                continue;
            };
            let d = blade.root.distance(eye);
            let Some(scale) = (0..2)
                .map(|level| spec.blade_scale(id, level, d))
                .find(|&s| s > 0.0)
            else {
                thinned += 1;
                continue;
            };
            let radius = blade.height + blade.width * scale.max(1.0);
            let sphere = |r: f32| Sphere {
                center: blade.root.into(),
                radius: r,
            };
            let inside = frustum.intersects_sphere(&sphere(radius), false);
            // Within a thousandth of the radius of an edge: either way in f32.
            if inside != frustum.intersects_sphere(&sphere(radius * 0.999), false)
                || inside != frustum.intersects_sphere(&sphere(radius * 1.001), false)
            {
                edge.insert((cell.0, cell.1, index));
            }
            if inside {
                cpu.insert((cell.0, cell.1, index));
            } else {
                out_of_view += 1;
            }
        }
    }
    let missing: Vec<_> = cpu
        .difference(&gpu_set)
        .filter(|b| !edge.contains(*b))
        .collect();
    let extra: Vec<_> = gpu_set
        .difference(&cpu)
        .filter(|b| !edge.contains(*b))
        .collect();
    let edge_differ = cpu
        .symmetric_difference(&gpu_set)
        .filter(|b| edge.contains(*b))
        .count();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "the CPU keeps {} blades and the GPU {}: {} kept by the CPU only ({:?}…), {} by the GPU only ({:?}…)",
        cpu.len(),
        gpu_set.len(),
        missing.len(),
        &missing[..missing.len().min(4)],
        extra.len(),
        &extra[..extra.len().min(4)]
    );
    // The view, the fade and the LOD each took blades out, so each rule was tested.
    assert!(
        out_of_view > 100 && thinned > 100,
        "out of view {out_of_view}, thinned {thinned}"
    );
    assert!(cpu.len() > 500, "kept {}", cpu.len());
    // The counters reach FieldStats every COUNTS_EVERY frames: the same scene, the same
    // count.
    for _ in 0..=COUNTS_EVERY + 5 {
        app.update();
    }
    let stats = app.world().resource::<FieldStats>().clone();
    assert_eq!(stats.drawn_blades, u64::from(counts[0]));
    assert_eq!(stats.undrawn_blades, 0);
    assert_eq!(stats.drawn_bytes, drawn.gpu_bytes());
    eprintln!(
        "{test}: {} blades kept for the camera, the CPU's own; {out_of_view} out of its view, \
         {thinned} thinned or faded out; {} within a hair of the frustum's edge, {edge_differ} \
         of them kept by one side only",
        gpu_set.len(),
        edge.len()
    );
}

/// The counters after the cull has kept blades: read back until it has.
fn kept_and_counts(app: &mut App) -> (Vec<u32>, Vec<u32>) {
    for _ in 0..40 {
        for _ in 0..10 {
            app.update();
        }
        let drawn = app.world().resource::<FieldDrawn>().clone();
        let mut words = read_words(app, &[drawn.buffer.clone(), drawn.counts.clone()]);
        if words[1][0] > 0 {
            let counts = words.pop().expect("counts");
            return (words.pop().expect("kept"), counts);
        }
    }
    panic!("the cull kept no blade for the camera");
}

#[test]
fn blades_past_a_views_room_are_left_out_counted_and_the_rest_drawn() {
    let test = "field_cull::blades_past_a_views_room_are_left_out_counted_and_the_rest_drawn";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    // The camera keeps some 1,850 blades (the test above): room for 600.
    let (mut app, _, field) = app(FieldPassSettings {
        instances_per_view: 600,
        ..default()
    });
    let (kept, counts) = kept_and_counts(&mut app);
    let unplaced = counts[MAX_FIELD_VIEWS as usize];
    assert!(counts[0] > 600, "asked for {}", counts[0]);
    assert!(
        unplaced > 0 && unplaced <= counts[0],
        "{unplaced} unplaced of {}",
        counts[0]
    );
    // The chunks that fitted took the room from its start, in turn; the first that did
    // not fit, and each after it, drew nothing (and wrote nothing).
    let placed = counts[0] - unplaced;
    assert!(placed <= 600);
    let world = app.world();
    let layout = world.get::<FieldLayout>(field).expect("built");
    let slots = world.get::<FieldSlots>(field).expect("slots");
    let per_chunk = layout.spec.blades_per_chunk();
    let (cx, cz) = layout.spec.grid();
    let in_use: Vec<u32> = (0..cz)
        .flat_map(|z| (0..cx).map(move |x| (x, z)))
        .filter_map(|cell| slots.slot(cell))
        .collect();
    let mut seen = BTreeSet::new();
    for &k in &kept[..placed as usize] {
        assert!(
            in_use.contains(&(k / per_chunk)),
            "a kept blade of a slot in use: {k}"
        );
        assert!(seen.insert(k), "each placed blade once");
    }
    for _ in 0..=COUNTS_EVERY + 5 {
        app.update();
    }
    // Which chunks fit depends on the order the GPU reaches them in, which may differ
    // from frame to frame; how many blades were asked for does not.
    let stats = app.world().resource::<FieldStats>().clone();
    assert_eq!(
        stats.drawn_blades + stats.undrawn_blades,
        u64::from(counts[0])
    );
    assert!(
        stats.drawn_blades <= 600 && stats.undrawn_blades > 0,
        "{stats:?}"
    );
    eprintln!(
        "{test}: {} asked for, room for 600: {placed} drawn, {unplaced} not",
        counts[0]
    );
}
