//! Streaming a field of any size: only the chunks near the cameras are spawned, they
//! follow the cameras, the chunks in view get the field pass's slots, and `FieldStats`
//! counts them.

use bevy::camera::primitives::Aabb;
use bevy::mesh::MeshTag;
use bevy::prelude::*;
use bevy_grass_wind::field::{
    BladeId, FieldBlades, FieldChunkBlades, FieldChunkCell, FieldLayout, FieldLevel,
    FieldPassSettings, FieldSlots, FieldStats, FieldsUnsupported, GrassField, NO_SLOT,
    instance_bytes,
};
use bevy_grass_wind::grass_wind::scatter::FieldSpec;

use crate::field::app;

/// A 12 m square field of 4 m chunks, 20 blades a m².
fn small_field() -> GrassField {
    GrassField {
        spec: FieldSpec {
            half_size: Vec2::splat(6.0),
            density: 20.0,
            chunk_size: 4.0,
            ..FieldSpec::default()
        },
        ..GrassField::default()
    }
}

#[test]
fn a_field_of_any_size_spawns_only_the_chunks_near_its_cameras() {
    let mut app = app(1.0);
    // 4 km square at the sandbox's density: 4 billion blades, 444,889 chunks of 6 m.
    let field = app
        .world_mut()
        .spawn(GrassField {
            spec: FieldSpec {
                half_size: Vec2::splat(2000.0),
                density: 250.0,
                chunk_size: 6.0,
                ..FieldSpec::default()
            },
            fade_start: Some(40.0),
            fade_distance: 10.0,
            ..GrassField::default()
        })
        .id();
    let camera = app
        .world_mut()
        .spawn((Camera3d::default(), Transform::from_xyz(100.0, 2.0, -300.0)))
        .id();
    app.update();
    app.update();
    let cells = |app: &mut App| {
        let world = app.world_mut();
        let mut q = world.query::<(&FieldChunkCell, &FieldLevel, &Aabb)>();
        let found: Vec<_> = q.iter(world).map(|(c, l, b)| (c.0, l.0, *b)).collect();
        found
    };
    let check = |app: &mut App, eye: Vec3| {
        let found = cells(app);
        let layout = app
            .world()
            .get::<FieldLayout>(field)
            .expect("built")
            .clone();
        // Nothing per blade is kept: the field's GPU memory is its settings (512 bytes as
        // WGSL lays them out, the ground mesh's place and the basis last) and one float
        // of flat ground, rounded up to 16 bytes.
        assert_eq!(layout.gpu_bytes, 528);
        assert!(!found.is_empty());
        // Every chunk a blade within the fade's end (50 m) could be drawn from is there,
        // and none far past it.
        let reach = 50.0;
        for &(cell, _, aabb) in &found {
            let (lo, hi) = layout.spec.chunk_rect(cell);
            let near = (eye.xz() - layout.center.xz()).clamp(lo, hi);
            let d = near.distance(eye.xz());
            assert!(d <= reach + 1.0 + 2.0 * 6.0, "chunk {cell:?} {d} m away");
            let (min, max) = layout.chunk_box(cell);
            assert_eq!(aabb, Aabb::from_min_max(min, max));
        }
        let (cx, cz) = layout.spec.grid();
        for z in 0..cz {
            for x in 0..cx {
                let (lo, hi) = layout.spec.chunk_rect((x, z));
                let d = eye.xz().clamp(lo, hi).distance(eye.xz());
                if d <= reach {
                    assert!(
                        found.iter().any(|f| f.0 == (x, z)),
                        "chunk {:?} {d} m from the camera is missing",
                        (x, z)
                    );
                }
            }
        }
        found.len()
    };
    let first = check(&mut app, Vec3::new(100.0, 2.0, -300.0));
    assert!(first < 400, "{first} chunks spawned");
    // The stats count them: 9,000 draws a chunk (250 a m², 6 m chunks), and the GPU
    // memory is the settings and ground (528 bytes) and one mesh of one ribbon of 7
    // joints, drawn for each kept blade (2 vertices a joint of 36 bytes: place, colour
    // and place on the ribbon; 6 indices of 4 bytes a segment), whatever the field's size.
    let stats = app.world().resource::<FieldStats>().clone();
    assert_eq!((stats.fields, stats.chunks), (1, first));
    assert_eq!(stats.blade_draws, first as u64 * 9_000);
    assert_eq!(stats.gpu_bytes, 528 + 14 * 36 + 36 * 4);
    // The field pass's slots: 128 MiB over 9,000 instances of 64 bytes (233 slots), a
    // u32 each, their instances and their marks (two bits a blade: 563 words a slot).
    // An instance of 6 segments: 7 words of head, then the joints, 6 × 3 halves (9
    // words); no camera needs the previous pose.
    let instance = 4 * (7 + 9);
    let slots = (128u64 << 20) / (9_000 * instance);
    assert_eq!(slots, 233);
    let marks = 4 * 9_000u64.div_ceil(16);
    assert_eq!(
        stats.instance_bytes,
        slots * 4 + slots * 9_000 * instance + slots * marks
    );
    // The chunks in the camera's view have a slot each, their mesh tag, and the field
    // pass poses those and no other.
    let world = app.world_mut();
    let mut q = world.query::<(
        &FieldChunkCell,
        &FieldChunkBlades,
        &MeshTag,
        &ViewVisibility,
    )>();
    let tagged: Vec<((u32, u32), u32, u32, bool)> = q
        .iter(world)
        .map(|(cell, blades, tag, seen)| (cell.0, blades.0, tag.0, seen.get()))
        .collect();
    let slots = world
        .query::<&FieldSlots>()
        .single(world)
        .expect("the field's slots");
    // The blades posed in each cell in view: those its drawn levels draw.
    let mut posed = std::collections::HashMap::new();
    for &(cell, blades, _, in_view) in &tagged {
        if in_view {
            let n = posed.entry(cell).or_insert(0u32);
            *n = (*n).max(blades);
        }
    }
    assert!(
        !posed.is_empty() && posed.len() < first,
        "{} of {first} chunks in view",
        posed.len()
    );
    let mut owner = std::collections::HashMap::new();
    for &(cell, _, tag, _) in &tagged {
        assert_eq!(
            tag != NO_SLOT,
            posed.contains_key(&cell),
            "chunk {cell:?}: tag {tag}"
        );
        if tag != NO_SLOT {
            assert_eq!(slots.slot(cell), Some(tag));
            assert_eq!(
                *owner.entry(tag).or_insert(cell),
                cell,
                "slot {tag} given twice"
            );
        }
    }
    assert_eq!(
        stats.posed_blades,
        posed.values().map(|&n| u64::from(n)).sum::<u64>()
    );
    assert_eq!(stats.unposed_chunks, 0);
    // The camera moves 1 km: the chunks follow it, as many as before.
    app.world_mut()
        .get_mut::<Transform>(camera)
        .expect("placed")
        .translation = Vec3::new(-900.0, 2.0, 400.0);
    app.update();
    app.update();
    let second = check(&mut app, Vec3::new(-900.0, 2.0, 400.0));
    assert!(second.abs_diff(first) < first / 10, "{first} then {second}");
    // The same blade by its id, from the layout and from the query, wherever the camera.
    let id = BladeId {
        cell: (400, 17),
        index: 123,
    };
    let world = app.world_mut();
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    let blade = layout.blade(id).expect("a blade");
    let (got, near) = world
        .run_system_cached_with(
            |In((field, id, at)): In<(Entity, BladeId, Vec3)>, fields: FieldBlades| {
                let by_id = fields.blade(field, id).map(|b| b.data);
                let near = fields.nearest_blade(at).map(|b| (b.id, b.data));
                (by_id, near)
            },
            (field, id, blade.root + Vec3::new(0.001, 0.0, 0.0)),
        )
        .expect("the query runs");
    assert_eq!(got, Some(blade));
    assert_eq!(near, Some((id, blade)));
}

#[test]
fn a_large_field_with_no_fade_is_drawn_near_its_cameras_and_said_so() {
    let mut app = app(1.0);
    app.world_mut().spawn(GrassField {
        spec: FieldSpec {
            half_size: Vec2::splat(1500.0),
            density: 10.0,
            chunk_size: 8.0,
            ..FieldSpec::default()
        },
        ..GrassField::default()
    });
    app.update();
    // With no camera it waits.
    let world = app.world_mut();
    assert_eq!(world.query::<&FieldChunkCell>().iter(world).count(), 0);
    app.world_mut()
        .spawn((Camera3d::default(), Transform::from_xyz(0.0, 2.0, 0.0)));
    app.update();
    app.update();
    let world = app.world_mut();
    let chunks = world.query::<&FieldChunkCell>().iter(world).count();
    // The chunks within r = 250 m of the camera, plus a chunk (8 m) and a blade's reach
    // (0.8 m): (π r² + 4 r a + a²) / a² = 3,418 for r = 258.8 m and chunks of a = 8 m.
    assert!((3_300..3_500).contains(&chunks), "{chunks} chunks");
}

#[test]
fn chunks_in_view_beyond_the_instance_budget_are_left_out_farthest_first() {
    let mut app = app(1.0);
    // Room for the poses of 5 chunks of 9,000 blades.
    app.insert_resource(FieldPassSettings {
        max_instance_bytes: 5 * 9_000 * instance_bytes(FieldSpec::default().segments, false),
        ..default()
    });
    let field = app
        .world_mut()
        .spawn(GrassField {
            spec: FieldSpec {
                half_size: Vec2::splat(60.0),
                density: 250.0,
                chunk_size: 6.0,
                ..FieldSpec::default()
            },
            ..GrassField::default()
        })
        .id();
    let eye = Vec3::new(3.0, 2.0, 3.0);
    app.world_mut().spawn((
        Camera3d::default(),
        Transform::from_translation(eye).looking_at(Vec3::new(30.0, 0.0, 30.0), Vec3::Y),
    ));
    app.update();
    app.update();
    let world = app.world_mut();
    let slots = world
        .query::<&FieldSlots>()
        .single(world)
        .expect("the field's slots")
        .clone();
    assert_eq!(slots.capacity(), 5);
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    let mut q = world.query::<(&FieldChunkCell, &MeshTag, &ViewVisibility)>();
    let distance = |cell: (u32, u32)| {
        let (min, max) = layout.chunk_box(cell);
        eye.distance((min + max) * 0.5)
    };
    let (mut posed, mut left) = (Vec::new(), Vec::new());
    for (cell, tag, seen) in q.iter(world) {
        if !seen.get() {
            assert_eq!(tag.0, NO_SLOT);
        } else if tag.0 == NO_SLOT {
            left.push(distance(cell.0));
        } else {
            posed.push(distance(cell.0));
        }
    }
    assert_eq!(posed.len(), 5, "every slot is used");
    assert!(left.len() > 5, "{} chunks in view left out", left.len());
    let farthest_posed = posed.iter().copied().fold(0.0, f32::max);
    let nearest_left = left.iter().copied().fold(f32::INFINITY, f32::min);
    assert!(
        farthest_posed <= nearest_left,
        "posed up to {farthest_posed} m, left out from {nearest_left} m"
    );
    let stats = world.resource::<FieldStats>();
    assert_eq!(stats.unposed_chunks, left.len() as u64);
    assert_eq!(stats.posed_blades, 5 * 9_000);
    assert_eq!(slots.overflow as usize, left.len());
}

#[test]
fn where_the_adapter_cannot_run_the_field_pass_no_chunk_is_spawned_and_queries_still_answer() {
    let mut app = app(1.0);
    // What the field plugin inserts at start-up on such an adapter (WebGL2).
    app.insert_resource(FieldsUnsupported(
        "it has no compute shaders (WebGL2, say)".into(),
    ));
    let field = app.world_mut().spawn(small_field()).id();
    app.world_mut()
        .spawn((Camera3d::default(), Transform::from_xyz(0.0, 2.0, 8.0)));
    for _ in 0..3 {
        app.update();
    }
    let world = app.world_mut();
    let chunks = world.query::<&FieldChunkCell>().iter(world).count();
    assert_eq!(chunks, 0, "no chunk is spawned");
    let stats = world.resource::<FieldStats>().clone();
    assert_eq!(
        (stats.chunks, stats.blade_draws, stats.posed_blades),
        (0, 0, 0)
    );
    // The field is still built: its blades are known on the CPU.
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    assert!(layout.valid);
    let (id, _) = layout.blades()[0];
    let found = app
        .world_mut()
        .run_system_cached_with(
            |In((field, id)): In<(Entity, BladeId)>, fields: FieldBlades| {
                fields.blade(field, id).map(|b| b.id)
            },
            (field, id),
        )
        .expect("the system runs");
    assert_eq!(found, Some(id));
}

#[test]
fn a_field_made_invalid_loses_its_slots_and_the_pass_poses_nothing_for_it() {
    let mut app = app(1.0);
    let field = app.world_mut().spawn(small_field()).id();
    app.update();
    app.update();
    assert!(app.world().get::<FieldSlots>(field).is_some());
    app.world_mut()
        .get_mut::<GrassField>(field)
        .expect("a field")
        .spec
        .density = f32::NAN;
    app.update();
    app.update();
    let world = app.world_mut();
    assert!(!world.get::<FieldLayout>(field).expect("built").valid);
    assert!(
        world.get::<FieldSlots>(field).is_none(),
        "its slots are gone"
    );
    assert_eq!(world.query::<&FieldChunkCell>().iter(world).count(), 0);
    assert_eq!(world.resource::<FieldStats>().posed_blades, 0);
}

#[test]
fn a_camera_of_lower_detail_keeps_fewer_chunks_and_the_far_level_culls_nearer() {
    use bevy::camera::visibility::VisibilityRange;
    use bevy_grass_wind::field::{FieldCamera, FieldCameras, FieldLod};
    let mut app = app(1.0);
    // A field fading out from 40 to 50 m, its far level from 10 to 12 m.
    app.world_mut().spawn(GrassField {
        spec: FieldSpec {
            half_size: Vec2::splat(200.0),
            density: 2.0,
            chunk_size: 6.0,
            ..FieldSpec::default()
        },
        fade_start: Some(40.0),
        fade_distance: 10.0,
        lod: Some(FieldLod {
            distance: 10.0,
            margin: 2.0,
            ..FieldLod::default()
        }),
        ..GrassField::default()
    });
    let camera = app
        .world_mut()
        .spawn((Camera3d::default(), Transform::from_xyz(0.0, 2.0, 0.0)))
        .id();
    let chunks = |app: &mut App| {
        app.update();
        app.update();
        let world = app.world_mut();
        let mut q = world.query::<(&FieldChunkCell, &FieldLevel, Option<&VisibilityRange>)>();
        let cells: std::collections::HashSet<(u32, u32)> =
            q.iter(world).map(|(c, _, _)| c.0).collect();
        let far_start = q
            .iter(world)
            .filter(|(_, l, _)| l.0 == 1)
            .map(|(_, _, r)| {
                r.expect("a far chunk is culled by distance")
                    .start_margin
                    .start
            })
            .fold(f32::INFINITY, f32::min);
        let far_end = q
            .iter(world)
            .filter(|(_, l, _)| l.0 == 1)
            .map(|(_, _, r)| r.expect("culled").end_margin.end)
            .fold(0.0, f32::max);
        (cells.len(), far_start, far_end)
    };
    let (full, full_start, full_end) = chunks(&mut app);
    app.world_mut()
        .entity_mut(camera)
        .insert(FieldCamera { detail: 0.25 });
    let (quarter, quarter_start, quarter_end) = chunks(&mut app);
    // The chunks within 50 m, then within 12.5 m (each plus a blade and a chunk of reach).
    assert!(
        quarter * 6 < full,
        "{quarter} chunks at a quarter of the detail against {full}"
    );
    assert_eq!(app.world().resource::<FieldCameras>().floor(), 0.25);
    // The far level's culling starts at a quarter of its distance (less the chunk's
    // reach); it ends where it did.
    let slack = (Vec3::new(6.0, 0.0, 6.0).length() + 1.0) * 0.5;
    assert!(
        full_start > 10.0 - slack - 1.0 && full_start <= 10.0,
        "{full_start}"
    );
    assert!(
        quarter_start <= (2.5 - slack + 1.0).max(0.0),
        "{quarter_start}"
    );
    assert_eq!(quarter_end, full_end);
    // A refused detail draws in full.
    app.world_mut()
        .entity_mut(camera)
        .insert(FieldCamera { detail: 2.0 });
    let (again, again_start, _) = chunks(&mut app);
    assert_eq!(again, full);
    assert_eq!(again_start, full_start);
    assert!(app.world().resource::<FieldCameras>().cameras.is_empty());
}
