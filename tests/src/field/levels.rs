//! Chunks and their levels of detail: the far level a subset of the near one's blades
//! and joints, and bad or overlapping LOD settings refused.

use super::*;

/// Each vertex's (blade, joint, level) in a chunk mesh, as the shader reads them.
fn places(mesh: &Mesh) -> Vec<(u32, u32, u32)> {
    let Some(VertexAttributeValues::Float32x3(p)) = mesh.attribute(Mesh::ATTRIBUTE_POSITION) else {
        panic!("chunk meshes hold positions");
    };
    p.iter()
        .map(|v| (v[0] as u32, v[1] as u32 / 2, v[2] as u32))
        .collect()
}

#[test]
fn far_chunks_draw_a_subset_of_the_same_blades_through_the_same_joints() {
    let lod = FieldLod {
        distance: 12.0,
        margin: 4.0,
        blades: 0.3,
        segments: 2,
    };
    let mut app = app(1.0);
    let field = app
        .world_mut()
        .spawn(GrassField {
            lod: Some(lod),
            fade_start: Some(40.0),
            fade_distance: 5.0,
            ..small_field()
        })
        .id();
    app.update();
    let world = app.world_mut();
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    let mut q = world.query::<(
        &FieldChunkOf,
        &FieldChunkCell,
        &FieldLevel,
        &MeshTag,
        &Aabb,
        &Mesh3d,
        &VisibilityRange,
    )>();
    let chunks: Vec<_> = q
        .iter(world)
        .map(|(of, cell, level, tag, aabb, mesh, range)| {
            assert_eq!(of.0, field);
            // In no view (no camera here): no slot of the field pass's.
            assert_eq!(tag.0, NO_SLOT, "chunk {:?}", cell.0);
            (level.0, cell.0, *aabb, mesh.0.clone(), range.clone())
        })
        .collect();
    let meshes = world.resource::<Assets<Mesh>>();
    let (cx, cz) = layout.spec.grid();
    assert_eq!(
        chunks.len(),
        2 * (cx * cz) as usize,
        "a near and a far entity a chunk"
    );
    for cell in (0..cz).flat_map(|z| (0..cx).map(move |x| (x, z))) {
        let near: Vec<_> = chunks.iter().filter(|c| c.1 == cell && c.0 == 0).collect();
        let far: Vec<_> = chunks.iter().filter(|c| c.1 == cell && c.0 == 1).collect();
        assert_eq!((near.len(), far.len()), (1, 1), "chunk {cell:?}");
        let (near, far) = (near[0], far[0]);
        // The same box, so Bevy measures both levels from the same center; it holds
        // the chunk's blades.
        assert_eq!(near.2, far.2);
        let (min, max) = layout.chunk_box(cell);
        assert_eq!(near.2, Aabb::from_min_max(min, max));
        let chunk = layout.chunk(cell);
        assert!(chunk.min.cmpge(min).all() && chunk.max.cmple(max).all());
        let near_places = places(meshes.get(&near.3).expect("near mesh"));
        let far_places = places(meshes.get(&far.3).expect("far mesh"));
        // Near: one blade's ribbon through every joint, level 0 (drawn once for each blade
        // the field cull keeps).
        assert_eq!(near_places.len(), 2 * 7);
        assert!(near_places.iter().all(|p| p.0 == 0 && p.2 == 0));
        let mut joints: Vec<u32> = near_places.iter().map(|p| p.1).collect();
        joints.sort_unstable();
        assert_eq!(joints, (0..14).map(|k| k / 2).collect::<Vec<_>>());
        // Far: through joints 0, 3 and 6 of the same blade: points of the near drawing, so
        // nothing moves at the switch.
        assert_eq!(far_places.len(), 2 * 3);
        for p in &far_places {
            assert!(p.0 == 0 && [0, 3, 6].contains(&p.1) && p.2 == 1, "{p:?}");
            assert!(near_places.contains(&(p.0, p.1, 0)));
        }
        // Culling never hides a blade the shader would draw: the near chunk is kept
        // while any of its roots is nearer than the LOD band's end, the far one
        // from when any is past its start until all are past the field's fade.
        let center = (min + max) * 0.5;
        let reach = chunk
            .blades
            .iter()
            .map(|b| b.root.distance(center))
            .fold(0.0f32, f32::max);
        assert_eq!(near.4.start_margin.start, 0.0);
        assert!(near.4.end_margin.end >= 16.0 + reach);
        assert!(far.4.start_margin.start <= (12.0 - reach).max(0.0));
        assert!(far.4.end_margin.end >= 45.0 + reach);
        for range in [&near.4, &far.4] {
            assert!(range.use_aabb);
            // Abrupt, so Bevy adds no dither (a fragment discard): the shader thins.
            assert!(range.is_abrupt(), "a soft range turns the dither on");
        }
    }
}

#[test]
fn a_bad_lod_is_reported_and_the_field_drawn_in_full() {
    let mut app = app(1.0);
    let field = app
        .world_mut()
        .spawn(GrassField {
            lod: Some(FieldLod {
                blades: f32::NAN,
                ..FieldLod::default()
            }),
            ..small_field()
        })
        .id();
    app.update();
    let world = app.world_mut();
    assert!(!built_blades(world, field).is_empty());
    let mut q = world.query::<&FieldLevel>();
    assert!(q.iter(world).all(|l| l.0 == 0));
    assert!(
        FieldLod {
            blades: f32::NAN,
            ..FieldLod::default()
        }
        .validate()
        .expect_err("NaN")
        .to_string()
        .contains("lod.blades")
    );
}

#[test]
fn a_fade_that_starts_inside_the_lod_band_is_refused() {
    let lod = FieldLod::default(); // its band is 25 to 30 m
    for (fade_start, refused) in [(10.0, true), (27.0, true), (29.99, true), (30.0, false)] {
        let spec = GrassField {
            lod: Some(lod),
            fade_start: Some(fade_start),
            ..small_field()
        };
        match spec.checked_lod() {
            Err(e) => {
                assert!(refused, "fade from {fade_start}: {e}");
                let text = e.to_string();
                assert!(text.contains("fade_start") && text.contains("30"), "{text}");
            }
            Ok(got) => {
                assert!(!refused, "fade from {fade_start} is inside the band");
                assert_eq!(got, Some(lod));
            }
        }
        let mut app = app(1.0);
        app.world_mut().spawn(spec);
        app.update();
        let world = app.world_mut();
        let far = world
            .query::<&FieldLevel>()
            .iter(world)
            .filter(|l| l.0 == 1)
            .count();
        // Refused: drawn in full, without the far level (as any bad LOD is).
        assert_eq!(
            far == 0,
            refused,
            "fade from {fade_start}: {far} far chunks"
        );
    }
}
