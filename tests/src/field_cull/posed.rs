//! Keep, then pose: the field pass lays out every blade's head (what the cull reads) and
//! poses by the model only the blades the cull kept for some camera, each once. Read back
//! from the plugin's own buffers in a real render: a blade the camera does not keep (out
//! of its view, thinned, faded) has no joints in its instance (the buffer starts zeroed
//! and nothing posed it), every kept one has, and the pass's count of the blades it posed
//! is the cull's count of those it kept. With `FieldPassSettings::pose_unkept`, every
//! blade is posed.

use std::collections::BTreeSet;

use bevy::prelude::*;
use bevy_grass_wind::field::{
    FieldDrawn, FieldFrameStats, FieldLayout, FieldPassSettings, FieldSlots, instance_bytes,
};

use crate::common::render_env::{NO_DRIVER, not_run, vulkan_driver};

/// The counters' word of the instances view 0 placed (after the 16 views' asked-for
/// counts and the word of those that found no room).
const PLACED_0: usize = 17;

/// Each blade of the chunks holding a slot that has a head (it exists): its place in the
/// instances, and whether its instance holds joints; and the places the camera kept.
fn posed_and_kept(app: &mut App, field: Entity) -> (Vec<(u32, bool)>, BTreeSet<u32>) {
    let drawn = app.world().resource::<FieldDrawn>().clone();
    let slots = app
        .world()
        .get::<FieldSlots>(field)
        .expect("the field's slots")
        .clone();
    let layout = app
        .world()
        .get::<FieldLayout>(field)
        .expect("a built field")
        .clone();
    let words = super::read_words(
        app,
        &[
            drawn.buffer.clone(),
            drawn.counts.clone(),
            slots.instances.clone(),
        ],
    );
    let placed = words[1][PLACED_0] as usize;
    // Two words a kept blade: its place, then the scale it is drawn at.
    let kept: BTreeSet<u32> = words[0].iter().step_by(2).take(placed).copied().collect();
    assert_eq!(kept.len(), placed, "each kept blade is kept once");
    let segments = layout.spec.segments;
    let stride = (instance_bytes(segments, layout.previous) / 4) as usize;
    let joints = (3 * segments as usize).div_ceil(2);
    let per_chunk = layout.spec.blades_per_chunk();
    let instances = &words[2];
    let mut blades = Vec::new();
    for slot in super::slots_in_use(&layout, &slots).into_keys() {
        for index in 0..per_chunk {
            let place = slot * per_chunk + index;
            let at = place as usize * stride;
            // The head: the root (3 words), the height, the up, the patches, the hue.
            if f32::from_bits(instances[at + 3]) <= 0.0 {
                continue;
            }
            let posed = instances[at + 7..at + 7 + joints].iter().any(|w| *w != 0);
            blades.push((place, posed));
        }
    }
    (blades, kept)
}

#[test]
fn a_blade_no_camera_keeps_is_not_posed_and_each_kept_one_is_once() {
    let test = "field_cull::posed::a_blade_no_camera_keeps_is_not_posed_and_each_kept_one_is_once";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    let (mut app, _camera, field) = super::app(FieldPassSettings::default());
    app.insert_resource(FieldFrameStats::default());
    super::kept_and_counts(&mut app);
    let (blades, kept) = posed_and_kept(&mut app, field);
    let unkept: Vec<u32> = blades
        .iter()
        .filter(|(place, _)| !kept.contains(place))
        .map(|(place, _)| *place)
        .collect();
    assert!(
        kept.len() > 100 && unkept.len() > 100,
        "the scene has kept blades and blades of chunks in view the camera does not keep: \
         {} and {}",
        kept.len(),
        unkept.len()
    );
    for (place, posed) in &blades {
        assert_eq!(
            *posed,
            kept.contains(place),
            "blade {place}: posed {posed}, kept {}",
            kept.contains(place)
        );
    }
    // The pass posed what the cull kept, frame after frame (one camera: each kept once).
    let start = *app.world().resource::<FieldFrameStats>();
    for _ in 0..10 {
        app.update();
    }
    let now = *app.world().resource::<FieldFrameStats>();
    let frames = now.frames - start.frames;
    assert!(frames > 0, "frames were counted");
    let posed = (now.posed - start.posed) / frames;
    assert_eq!(posed, (now.kept - start.kept) / frames);
    assert_eq!(
        posed as usize,
        kept.len(),
        "the blades posed a frame are the kept ones"
    );
    eprintln!(
        "{test}: {} blades with a head in the slots, {} kept and posed, {} not posed",
        blades.len(),
        kept.len(),
        unkept.len()
    );
}

#[test]
fn pose_unkept_poses_every_blade_of_the_chunks_in_view() {
    let test = "field_cull::posed::pose_unkept_poses_every_blade_of_the_chunks_in_view";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    let (mut app, _camera, field) = super::app(FieldPassSettings {
        pose_unkept: true,
        ..default()
    });
    super::kept_and_counts(&mut app);
    let (blades, kept) = posed_and_kept(&mut app, field);
    assert!(
        blades.len() > kept.len() + 100,
        "{} blades, {} kept",
        blades.len(),
        kept.len()
    );
    let unposed = blades.iter().filter(|(_, posed)| !posed).count();
    assert_eq!(unposed, 0, "every blade with a head is posed");
}
