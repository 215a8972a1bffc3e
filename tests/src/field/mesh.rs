//! A field on a mesh without a renderer: it waits for its mesh, stands on it as it is
//! placed, follows it when the mesh changes or its entity moves, and a mesh that cannot
//! be ground is reported once and the field built on flat ground.

use bevy::mesh::{Indices, PrimitiveTopology};

use super::*;

/// A flat square of two triangles, `half` across each way, at height `y` in its frame.
fn square(half: f32, y: f32) -> Mesh {
    let mut mesh = Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    );
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_POSITION,
        vec![
            [-half, y, -half],
            [half, y, -half],
            [-half, y, half],
            [half, y, half],
        ],
    );
    mesh.insert_indices(Indices::U16(vec![0, 2, 1, 1, 2, 3]));
    mesh
}

/// Every blade's root height, and how many there are.
fn heights(app: &App, field: Entity) -> Vec<f32> {
    super::built_blades(app.world(), field)
        .iter()
        .map(|b| b.root.y)
        .collect()
}

#[test]
fn a_field_waits_for_its_mesh_and_follows_it_and_its_entity() {
    let mut app = app(1.0);
    let handle = app.world().resource::<Assets<Mesh>>().reserve_handle();
    // The mesh's entity stands 0.5 up; the mesh covers X, Z in [-2, 2] of the field's
    // [-6, 6] × [-4, 4].
    let ground = app
        .world_mut()
        .spawn(Transform::from_xyz(0.0, 0.5, 0.0))
        .id();
    let field = app
        .world_mut()
        .spawn((
            small_field().with_mesh_ground(handle.clone(), Some(ground)),
            Transform::from_xyz(0.0, 0.2, 0.0),
        ))
        .id();
    for _ in 0..3 {
        app.update();
    }
    assert!(
        app.world().get::<FieldLayout>(field).is_none(),
        "built before its mesh was there"
    );
    app.world_mut()
        .resource_mut::<Assets<Mesh>>()
        .insert(&handle, square(2.0, 1.0))
        .expect("the reserved handle");
    for _ in 0..3 {
        app.update();
    }
    let layout = app
        .world()
        .get::<FieldLayout>(field)
        .expect("built")
        .clone();
    assert!(layout.mesh.is_some(), "built on its mesh");
    // World height 1.5: the entity's 0.5 and the mesh's 1.
    let on = heights(&app, field);
    assert!(on.len() > 300, "{} blades", on.len());
    assert!(on.iter().all(|&y| (y - 1.5).abs() < 1e-5), "{on:?}");
    // Only on the mesh's 4 × 4 of the rectangle's 12 × 8: about a sixth of its blades.
    let flat = FieldLayout {
        mesh: None,
        ..layout.clone()
    };
    let all = flat.blades().len();
    assert!(
        on.len() * 4 < all && on.len() * 8 > all,
        "{} of {all}",
        on.len()
    );
    for (_, b) in layout.blades() {
        assert!(
            b.root.x.abs() <= 2.0 + 1e-4 && b.root.z.abs() <= 2.0 + 1e-4,
            "{}",
            b.root
        );
    }
    // The mesh changes: the blades follow.
    app.world_mut()
        .resource_mut::<Assets<Mesh>>()
        .insert(&handle, square(2.0, 2.0))
        .expect("the handle");
    for _ in 0..3 {
        app.update();
    }
    let raised = heights(&app, field);
    assert_eq!(raised.len(), on.len());
    assert!(raised.iter().all(|&y| (y - 2.5).abs() < 1e-5), "{raised:?}");
    // Its entity moves: the blades follow.
    app.world_mut()
        .get_mut::<Transform>(ground)
        .expect("the mesh's entity")
        .translation
        .y = -1.0;
    for _ in 0..3 {
        app.update();
    }
    let lowered = heights(&app, field);
    assert_eq!(lowered.len(), on.len());
    assert!(
        lowered.iter().all(|&y| (y - 1.0).abs() < 1e-5),
        "{lowered:?}"
    );
}

#[test]
fn a_mesh_that_cannot_be_ground_is_reported_once_and_the_field_built_flat() {
    if !grass_wind_tests::in_own_process(
        "field::mesh::a_mesh_that_cannot_be_ground_is_reported_once_and_the_field_built_flat",
    ) {
        return;
    }
    let mut app = app(1.0);
    let (warnings, _guard) = crate::bad_input::Warnings::capture(&mut app);
    let lines = Mesh::new(PrimitiveTopology::LineList, RenderAssetUsages::default())
        .with_inserted_attribute(
            Mesh::ATTRIBUTE_POSITION,
            vec![[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0]],
        );
    let mut past = square(2.0, 0.0);
    past.insert_indices(Indices::U16(vec![0, 2, 9]));
    let mut meshes = app.world_mut().resource_mut::<Assets<Mesh>>();
    let (lines, past) = (meshes.add(lines), meshes.add(past));
    let fields: Vec<Entity> = [lines, past]
        .iter()
        .map(|mesh| {
            app.world_mut()
                .spawn(small_field().with_mesh_ground(mesh.clone(), None))
                .id()
        })
        .collect();
    for _ in 0..5 {
        app.update();
    }
    // Built again (moved), a field whose mesh is still bad is not reported again.
    for &field in &fields {
        app.world_mut()
            .entity_mut(field)
            .insert(Transform::from_xyz(0.5, 0.0, 0.0));
    }
    for _ in 0..3 {
        app.update();
    }
    let logged = warnings.logged();
    for (field, says) in fields.iter().zip(["not a triangle list", "names vertex 9"]) {
        let said: Vec<_> = logged
            .iter()
            .filter(|w| w.contains(&format!("GrassField on {field}")))
            .collect();
        assert_eq!(said.len(), 1, "{logged:?}");
        assert!(
            said[0].contains(says) && said[0].contains("flat ground"),
            "{}",
            said[0]
        );
        let layout = app.world().get::<FieldLayout>(*field).expect("built");
        assert!(layout.mesh.is_none());
        assert!(super::built_blades(app.world(), *field).len() > 1000);
    }
}
