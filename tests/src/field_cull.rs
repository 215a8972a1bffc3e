//! The field cull, read back from a real render on whatever Vulkan driver the machine has
//! (in CI the software one, lavapipe): the blades the GPU kept for a camera are the ones
//! the CPU says that camera draws. The CPU's answer comes from its own rules, not from
//! the shader: the blade exists (`FieldLayout::blade`), the camera's fade and level of
//! detail keep it at some level (`GrassField::blade_scale`, the rules the thinning test
//! checks against the shader), and a sphere about its root, its height plus its widened
//! width across, meets the camera's frustum (each half-space of Bevy's `Frustum`, as its
//! `intersects_sphere` tests them, the far plane left out as Bevy culls meshes). A
//! shadow map keeps the blades whose shadows the field's shadow range keeps, measured
//! from the camera, in its cascade's frustum (its near plane left out: Bevy pushes it to
//! infinity for a directional light). Blades within a hair of the frustum's edge may
//! fall either way in f32; they are counted and reported, and no other may differ.
//!
//! Without a driver the test says it did not run; with `GRASS_WIND_REQUIRE_RENDER=1`
//! (which `.ci/run` sets) that is a failure.

use std::collections::BTreeSet;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use crate::common::render_env::{NO_DRIVER, not_run, vulkan_driver};
use bevy::camera::RenderTarget;
use bevy::camera::primitives::{CascadesFrusta, Frustum};
use bevy::light::CascadeShadowConfigBuilder;
use bevy::prelude::*;
use bevy::render::gpu_readback::{Readback, ReadbackComplete};
use bevy::render::storage::ShaderBuffer;
use bevy::time::TimeUpdateStrategy;
use bevy_grass_wind::field::{
    BladeId, COUNTS_EVERY, FieldDrawn, FieldLayout, FieldLod, FieldPassSettings, FieldShadows,
    FieldSlots, FieldStats, GrassField, GrassFieldPlugin, MAX_FIELD_VIEWS,
};
use bevy_grass_wind::grass_wind::scatter::FieldSpec;
use bevy_grass_wind::prelude::*;

/// A 16 × 16 field with a level of detail and a fade, seen by a perspective camera from
/// one side, looking across it: part of it is out of the view, part thinned, part far.
fn app(settings: FieldPassSettings) -> (App, Entity, Entity) {
    app_with(settings, None)
}

/// The same, with a sun casting shadows in two cascades and the field's shadows these.
pub(crate) fn app_with(
    settings: FieldPassSettings,
    shadows: Option<FieldShadows>,
) -> (App, Entity, Entity) {
    let mut app = App::new();
    app.insert_resource(settings);
    app.add_plugins(grass_wind_tests::windowless_plugins())
        .add_plugins((GrassWindPlugin::default(), GrassFieldPlugin))
        .insert_resource(GrassClock::Manual(2.0))
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(
            16,
        )));
    if shadows.is_some() {
        app.world_mut().spawn((
            DirectionalLight {
                shadow_maps_enabled: true,
                ..default()
            },
            Transform::from_xyz(3.0, 10.0, 2.0).looking_at(Vec3::ZERO, Vec3::Y),
            CascadeShadowConfigBuilder {
                num_cascades: 2,
                first_cascade_far_bound: 5.0,
                maximum_distance: 14.0,
                ..default()
            }
            .build(),
        ));
    }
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
            shadows: shadows.unwrap_or_default(),
            ..GrassField::default()
        })
        .id();
    app.finish();
    app.cleanup();
    (app, camera, field)
}

/// The words of a buffer, read back once.
pub(crate) fn read_words(app: &mut App, buffers: &[Handle<ShaderBuffer>]) -> Vec<Vec<u32>> {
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

/// What the CPU says a view keeps of the chunks in `cells`: the blades that exist, that
/// the camera at `eye` keeps at some level (and, for a shadow map, whose shadow its
/// range keeps), and whose sphere is inside each of `planes` (a frustum's half-spaces);
/// with the blades within a thousandth of their radius of an edge, and how many were out
/// of view and how many thinned.
struct Oracle {
    kept: BTreeSet<(u32, u32, u32)>,
    edge: BTreeSet<(u32, u32, u32)>,
    out_of_view: usize,
    thinned: usize,
}

fn oracle(
    layout: &FieldLayout,
    spec: &GrassField,
    cells: &[(u32, u32)],
    eye: Vec3,
    planes: &[Vec4],
    shadow: bool,
) -> Oracle {
    use bevy_grass_wind::grass_wind::scatter::{channel, seed};
    let range = spec.shadows.range().expect("a valid shadow range");
    let mut o = Oracle {
        kept: BTreeSet::new(),
        edge: BTreeSet::new(),
        out_of_view: 0,
        thinned: 0,
    };
    let inside = |c: Vec3, r: f32| planes.iter().all(|p| p.dot(c.extend(1.0)) + r > 0.0);
    for &cell in cells {
        for index in 0..layout.spec.blades_per_chunk() {
            let id = BladeId { cell, index };
            let Some(blade) = layout.blade(id) else {
                continue;
            };
            let d = blade.root.distance(eye);
            let casts = !shadow
                || range.is_none_or(|(start, end)| {
                    let u = seed::unit(seed::draw(spec.spec.blade_key(id), channel::SHADOW));
                    d < start + (end - start) * u
                });
            let scale = (0..2)
                .map(|level| spec.blade_scale(id, level, d))
                .find(|&s| s > 0.0);
            let (Some(scale), true) = (scale, casts) else {
                o.thinned += 1;
                continue;
            };
            let radius = blade.height + blade.width * scale.max(1.0);
            let key = (cell.0, cell.1, index);
            let is_in = inside(blade.root, radius);
            if is_in != inside(blade.root, radius * 0.999)
                || is_in != inside(blade.root, radius * 1.001)
            {
                o.edge.insert(key);
            }
            if is_in {
                o.kept.insert(key);
            } else {
                o.out_of_view += 1;
            }
        }
    }
    o
}

/// The blades the GPU kept in `share` (places in the field's instances), by id.
fn by_id(
    share: &[u32],
    of_slot: &std::collections::HashMap<u32, (u32, u32)>,
    per_chunk: u32,
) -> BTreeSet<(u32, u32, u32)> {
    let ids: Vec<(u32, u32, u32)> = share
        .iter()
        .map(|&k| {
            let cell = *of_slot.get(&(k / per_chunk)).expect("a slot in use");
            (cell.0, cell.1, k % per_chunk)
        })
        .collect();
    let set: BTreeSet<_> = ids.iter().copied().collect();
    assert_eq!(set.len(), ids.len(), "each blade kept once");
    set
}

/// A blade by its id: its cell's X and Z and its index.
type Key = (u32, u32, u32);

/// The blades on one side only, less those at an edge: (the CPU's only, the GPU's only,
/// at an edge and on one side only).
fn differences(cpu: &Oracle, gpu: &BTreeSet<Key>) -> (Vec<Key>, Vec<Key>, usize) {
    let missing = cpu
        .kept
        .difference(gpu)
        .filter(|b| !cpu.edge.contains(*b))
        .copied()
        .collect();
    let extra = gpu
        .difference(&cpu.kept)
        .filter(|b| !cpu.edge.contains(*b))
        .copied()
        .collect();
    let edge = cpu
        .kept
        .symmetric_difference(gpu)
        .filter(|b| cpu.edge.contains(*b))
        .count();
    (missing, extra, edge)
}

/// The slots in use, by slot: their cells.
fn slots_in_use(
    layout: &FieldLayout,
    slots: &FieldSlots,
) -> std::collections::HashMap<u32, (u32, u32)> {
    let (cx, cz) = layout.spec.grid();
    (0..cz)
        .flat_map(|z| (0..cx).map(move |x| (x, z)))
        .filter_map(|cell| slots.slot(cell).map(|slot| (slot, cell)))
        .collect()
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
    let of_slot = slots_in_use(&layout, &slots);
    assert!(of_slot.len() > 4, "chunks in view: {}", of_slot.len());
    let gpu_set = by_id(&kept[..counts[0] as usize], &of_slot, per_chunk);
    // The CPU's, over the same chunks: the camera's frustum, the far plane left out.
    let (frustum, eye) = {
        let mut q = world.query::<(&Frustum, &GlobalTransform)>();
        let (f, t) = q.get(world, camera).expect("the camera");
        (*f, t.translation())
    };
    let planes: Vec<Vec4> = frustum.half_spaces[..5]
        .iter()
        .map(|h| h.normal_d())
        .collect();
    let cells: Vec<(u32, u32)> = of_slot.values().copied().collect();
    let cpu = oracle(&layout, &spec, &cells, eye, &planes, false);
    let (missing, extra, edge_differ) = differences(&cpu, &gpu_set);
    assert!(
        missing.is_empty() && extra.is_empty(),
        "the CPU keeps {} blades and the GPU {}: {} kept by the CPU only ({:?}…), {} by the GPU only ({:?}…)",
        cpu.kept.len(),
        gpu_set.len(),
        missing.len(),
        &missing[..missing.len().min(4)],
        extra.len(),
        &extra[..extra.len().min(4)]
    );
    let (out_of_view, thinned) = (cpu.out_of_view, cpu.thinned);
    // The view, the fade and the LOD each took blades out, so each rule was tested.
    assert!(
        out_of_view > 100 && thinned > 100,
        "out of view {out_of_view}, thinned {thinned}"
    );
    assert!(cpu.kept.len() > 500, "kept {}", cpu.kept.len());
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
        cpu.edge.len()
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

#[test]
fn each_shadow_map_keeps_the_blades_whose_shadows_the_cpu_says_it_casts() {
    let test = "field_cull::each_shadow_map_keeps_the_blades_whose_shadows_the_cpu_says_it_casts";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    let (mut app, camera, field) =
        app_with(FieldPassSettings::default(), Some(FieldShadows::Near(8.0)));
    let (kept, counts) = kept_and_counts(&mut app);
    // The camera, then its two cascades: three views.
    assert!(counts[1] > 0 && counts[2] > 0, "{counts:?}");
    assert!(counts[3..].iter().all(|&n| n == 0), "{counts:?}");
    let world = app.world_mut();
    let per_view = world.resource::<FieldDrawn>().instances_per_view as usize;
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    let spec = world.get::<GrassField>(field).expect("a field").clone();
    let slots = world.get::<FieldSlots>(field).expect("slots").clone();
    let per_chunk = layout.spec.blades_per_chunk();
    let of_slot = slots_in_use(&layout, &slots);
    let cells: Vec<(u32, u32)> = of_slot.values().copied().collect();
    let eye = world
        .get::<GlobalTransform>(camera)
        .expect("placed")
        .translation();
    let cascades: Vec<Frustum> = {
        let mut q = world.query::<&CascadesFrusta>();
        let frusta = q.single(world).expect("one sun");
        frusta
            .frusta
            .get(&camera)
            .expect("the camera's cascades")
            .clone()
    };
    assert_eq!(cascades.len(), 2);
    let cpu: Vec<Oracle> = cascades
        .iter()
        .map(|f| {
            let planes: Vec<Vec4> = f.half_spaces[..4].iter().map(|h| h.normal_d()).collect();
            oracle(&layout, &spec, &cells, eye, &planes, true)
        })
        .collect();
    // Each shadow map is one of the cascades, blade for blade; which one is Bevy's order.
    let mut matched = Vec::new();
    let mut edges = 0;
    for v in 1..=2 {
        let start = v * per_view;
        let gpu = by_id(
            &kept[start..start + counts[v] as usize],
            &of_slot,
            per_chunk,
        );
        let found = cpu.iter().position(|c| {
            let (missing, extra, _) = differences(c, &gpu);
            missing.is_empty() && extra.is_empty()
        });
        let Some(c) = found else {
            let (missing, extra, _) = differences(&cpu[0], &gpu);
            let (missing2, extra2, _) = differences(&cpu[1], &gpu);
            panic!(
                "shadow map {v} ({} blades) is neither cascade: {}/{} and {}/{} blades differ",
                gpu.len(),
                missing.len(),
                extra.len(),
                missing2.len(),
                extra2.len()
            );
        };
        edges += differences(&cpu[c], &gpu).2;
        matched.push(c);
    }
    matched.sort_unstable();
    assert_eq!(matched, [0, 1], "each cascade once");
    // The shadow range took blades out that the camera draws: Near(8) casts no shadow
    // past 8 from the camera, and the field is drawn to 12.
    let unranged: Vec<usize> = cascades
        .iter()
        .map(|f| {
            let planes: Vec<Vec4> = f.half_spaces[..4].iter().map(|h| h.normal_d()).collect();
            oracle(&layout, &spec, &cells, eye, &planes, false)
                .kept
                .len()
        })
        .collect();
    assert!(
        unranged[0] + unranged[1] > cpu[0].kept.len() + cpu[1].kept.len() + 100,
        "the shadow range kept {} and {} of {unranged:?}",
        cpu[0].kept.len(),
        cpu[1].kept.len()
    );
    eprintln!(
        "{test}: the cascades keep {} and {} blades, the CPU's own ({unranged:?} without the \
         shadow range); {edges} at an edge kept by one side only",
        cpu[0].kept.len(),
        cpu[1].kept.len()
    );
}

#[test]
fn two_cameras_each_keep_the_blades_the_cpu_says_they_see() {
    let test = "field_cull::two_cameras_each_keep_the_blades_the_cpu_says_they_see";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    let (mut app, first, field) = app(FieldPassSettings::default());
    // A second camera across the field, looking the other way, into an image of its own.
    let target = grass_wind_tests::render_target(app.world_mut(), 64, 64);
    let second = app
        .world_mut()
        .spawn((
            Camera3d::default(),
            Camera {
                order: 1,
                ..default()
            },
            RenderTarget::Image(target.into()),
            Transform::from_xyz(5.0, 2.0, -6.0).looking_at(Vec3::new(-2.0, 0.0, 3.0), Vec3::Y),
        ))
        .id();
    let (kept, counts) = kept_and_counts(&mut app);
    assert!(
        counts[1] > 0 && counts[2..].iter().all(|&n| n == 0),
        "{counts:?}"
    );
    let world = app.world_mut();
    let per_view = world.resource::<FieldDrawn>().instances_per_view as usize;
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    let spec = world.get::<GrassField>(field).expect("a field").clone();
    let slots = world.get::<FieldSlots>(field).expect("slots").clone();
    let of_slot = slots_in_use(&layout, &slots);
    let cells: Vec<(u32, u32)> = of_slot.values().copied().collect();
    let cpu: Vec<Oracle> = [first, second]
        .iter()
        .map(|&camera| {
            let mut q = world.query::<(&Frustum, &GlobalTransform)>();
            let (f, t) = q.get(world, camera).expect("a camera");
            let planes: Vec<Vec4> = f.half_spaces[..5].iter().map(|h| h.normal_d()).collect();
            oracle(&layout, &spec, &cells, t.translation(), &planes, false)
        })
        .collect();
    let overlap = cpu[0].kept.intersection(&cpu[1].kept).count();
    assert!(
        overlap < cpu[0].kept.len().min(cpu[1].kept.len()) / 2,
        "the cameras see mostly other blades ({overlap} in common)"
    );
    let mut matched = Vec::new();
    for v in 0..2 {
        let start = v * per_view;
        let gpu = by_id(
            &kept[start..start + counts[v] as usize],
            &of_slot,
            layout.spec.blades_per_chunk(),
        );
        let found = cpu.iter().position(|c| {
            let (missing, extra, _) = differences(c, &gpu);
            missing.is_empty() && extra.is_empty()
        });
        matched.push(
            found.unwrap_or_else(|| panic!("view {v} ({} blades) is neither camera's", gpu.len())),
        );
    }
    matched.sort_unstable();
    assert_eq!(matched, [0, 1], "each camera once");
    eprintln!(
        "{test}: the cameras keep {} and {} blades, {overlap} of them the same, each the \
         CPU's own",
        cpu[0].kept.len(),
        cpu[1].kept.len()
    );
}
