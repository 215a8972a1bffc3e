//! The render feature's patch meshes, headless: the ribbons follow the poses, in the
//! patch's frame, and follow changes to looks, segments and membership.

use crate::common::*;
use bevy::mesh::{Indices, VertexAttributeValues};
use bevy::prelude::*;
use bevy_grass_wind::patch::{BladeLook, GrassPatch, GrassPatchPlugin, InPatch, PatchBlades};
use bevy_grass_wind::prelude::*;

fn app() -> App {
    init_pools();
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        TransformPlugin,
        AssetPlugin::default(),
        GrassWindPlugin::default(),
        GrassPatchPlugin,
    ))
    .init_asset::<Mesh>()
    .init_asset::<StandardMaterial>()
    .insert_resource(bevy::time::TimeUpdateStrategy::ManualDuration(
        std::time::Duration::from_secs_f64(1.0 / 60.0),
    ));
    app.finish();
    app.cleanup();
    app
}

fn mesh_of(app: &App, patch: Entity) -> &Mesh {
    let handle = &app
        .world()
        .get::<Mesh3d>(patch)
        .expect("a patch gets a mesh")
        .0;
    app.world()
        .resource::<Assets<Mesh>>()
        .get(handle)
        .expect("the patch's mesh exists")
}

fn attribute3(mesh: &Mesh, attribute: bevy::mesh::MeshVertexAttribute) -> Vec<Vec3> {
    match mesh.attribute(attribute) {
        Some(VertexAttributeValues::Float32x3(v)) => v.iter().map(|&a| Vec3::from(a)).collect(),
        other => panic!("{attribute:?}: {other:?}"),
    }
}

fn colors(mesh: &Mesh) -> Vec<[f32; 4]> {
    match mesh.attribute(Mesh::ATTRIBUTE_COLOR) {
        Some(VertexAttributeValues::Float32x4(v)) => v.clone(),
        other => panic!("colours: {other:?}"),
    }
}

fn index_count(mesh: &Mesh) -> usize {
    match mesh.indices() {
        Some(Indices::U32(i)) => i.len(),
        other => panic!("indices: {other:?}"),
    }
}

/// Checks the mesh against the blades' poses: two vertices a joint, centerd on it (in
/// the patch's frame), the look's width tapering to the tip, unit normals across the
/// ribbon, colours root to tip; each blade once, in whatever order the mesh has them
/// (found by their roots).
fn check(app: &App, patch: Entity, blades: &[Entity]) {
    let mesh = mesh_of(app, patch);
    let to_world = app
        .world()
        .get::<GlobalTransform>(patch)
        .expect("patch")
        .affine();
    let positions = attribute3(mesh, Mesh::ATTRIBUTE_POSITION);
    let normals = attribute3(mesh, Mesh::ATTRIBUTE_NORMAL);
    let colors = colors(mesh);
    let mut v = 0;
    let mut triangles = 0;
    let mut left: Vec<Entity> = blades.to_vec();
    while v < positions.len() {
        let root = to_world.transform_point3((positions[v] + positions[v + 1]) * 0.5);
        let k = left
            .iter()
            .position(|&e| {
                let pose = app.world().get::<BladePose>(e).expect("pose");
                pose.joints()
                    .first()
                    .is_some_and(|j| (*j - root).length() < 1e-4)
            })
            .unwrap_or_else(|| panic!("no blade is rooted at {root} (vertex {v})"));
        let e = left.swap_remove(k);
        let pose = app.world().get::<BladePose>(e).expect("pose");
        let look = *app.world().get::<BladeLook>(e).expect("look");
        let n = pose.segment_count();
        triangles += 2 * n;
        for (j, &joint) in pose.joints().iter().enumerate() {
            let (a, b) = (
                to_world.transform_point3(positions[v]),
                to_world.transform_point3(positions[v + 1]),
            );
            assert!(
                ((a + b) * 0.5 - joint).length() < 1e-4,
                "{e} joint {j}: {a} {b} vs {joint}"
            );
            let s = j as f32 / n as f32;
            let width = look.width * (1.0 - s * (1.0 - look.tip_width));
            assert!(
                ((a - b).length() - width).abs() < 1e-4,
                "{e} joint {j}: width"
            );
            for k in [v, v + 1] {
                assert!(
                    (normals[k].length() - 1.0).abs() < 1e-4,
                    "{e} joint {j}: normal"
                );
                let world_normal = to_world.transform_vector3(normals[k]).normalize();
                assert!(
                    world_normal.dot((b - a).normalize()).abs() < 1e-3,
                    "normal across"
                );
                let (root, tip) = (
                    look.root_color.to_linear().to_f32_array(),
                    look.tip_color.to_linear().to_f32_array(),
                );
                for c in 0..4 {
                    let want = root[c] + (tip[c] - root[c]) * s;
                    assert!(
                        (colors[k][c] - want).abs() < 1e-5,
                        "{e} joint {j}: colour {c}"
                    );
                }
            }
            v += 2;
        }
    }
    assert!(left.is_empty(), "blades missing from the mesh: {left:?}");
    assert_eq!(positions.len(), v, "vertex count");
    assert_eq!(normals.len(), v);
    assert_eq!(colors.len(), v);
    assert_eq!(index_count(mesh), 3 * triangles, "index count");
}

#[test]
fn ribbons_follow_poses_looks_segments_and_membership() {
    let mut app = app();
    app.world_mut().spawn(Wind::default());
    let patch = app
        .world_mut()
        .spawn((
            GrassPatch::default(),
            Transform::from_xyz(3.0, 0.5, -2.0)
                .with_rotation(Quat::from_rotation_y(0.7))
                .with_scale(Vec3::splat(1.5)),
        ))
        .id();
    let mut rng = Rng(5);
    let mut blades: Vec<Entity> = (0..12)
        .map(|i| {
            let root = Vec3::new(
                rng.range(-4.0, 4.0) as f32,
                0.0,
                rng.range(-4.0, 4.0) as f32,
            );
            app.world_mut()
                .spawn((
                    Blade::new(rng.range(0.3, 1.2) as f32, 3 + i % 5),
                    Transform::from_translation(root)
                        .with_rotation(Quat::from_rotation_y(rng.range(0.0, 6.0) as f32)),
                    InPatch(patch),
                    BladeLook {
                        width: 0.04 + 0.01 * i as f32,
                        ..BladeLook::default()
                    },
                ))
                .id()
        })
        .collect();
    for _ in 0..3 {
        app.update();
    }
    check(&app, patch, &blades);

    // A new look: the colours follow on the next tick.
    app.world_mut()
        .get_mut::<BladeLook>(blades[4])
        .expect("look")
        .tip_color = Color::srgb(0.9, 0.1, 0.1);
    app.update();
    check(&app, patch, &blades);

    // More segments: the layout and the indices follow.
    app.world_mut()
        .get_mut::<Blade>(blades[7])
        .expect("blade")
        .segments = 11;
    app.update();
    check(&app, patch, &blades);

    // A blade leaves, one joins, the patch moves.
    let gone = blades.remove(2);
    app.world_mut().despawn(gone);
    let joined = app
        .world_mut()
        .spawn((
            Blade::new(0.8, 6),
            Transform::from_xyz(1.0, 0.0, 1.0),
            InPatch(patch),
        ))
        .id();
    blades.push(joined);
    app.world_mut()
        .get_mut::<Transform>(patch)
        .expect("patch")
        .translation = Vec3::new(-1.0, 0.0, 4.0);
    app.update();
    check(&app, patch, &blades);
}

#[test]
fn thousands_of_ribbons_written_in_parallel_runs_match_their_poses() {
    // More blades than one task takes, of several segment counts, one changing.
    let mut app = app();
    app.world_mut().spawn(Wind::default());
    let patch = app
        .world_mut()
        .spawn((GrassPatch::default(), Transform::from_xyz(0.5, 0.0, 0.0)))
        .id();
    let mut rng = Rng(77);
    let blades: Vec<Entity> = (0..6000u32)
        .map(|i| {
            let root = Vec3::new(
                rng.range(-40.0, 40.0) as f32,
                0.0,
                rng.range(-40.0, 40.0) as f32,
            );
            app.world_mut()
                .spawn((
                    Blade::new(rng.range(0.3, 1.2) as f32, 4 + i % 3),
                    Transform::from_translation(root),
                    InPatch(patch),
                ))
                .id()
        })
        .collect();
    app.update();
    app.update();
    check(&app, patch, &blades);
    app.world_mut()
        .get_mut::<Blade>(blades[4500])
        .expect("blade")
        .segments = 9;
    app.update();
    check(&app, patch, &blades);
}

#[test]
fn membership_is_bevys_and_the_patch_follows_the_plugins_schedule() {
    // The grass plugin in `Update`, the patch plugin added before it: the mesh is still
    // written after the poses, in `Update`.
    init_pools();
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        TransformPlugin,
        AssetPlugin::default(),
        GrassPatchPlugin,
        GrassWindPlugin::new(Update),
    ))
    .init_asset::<Mesh>()
    .init_asset::<StandardMaterial>();
    app.finish();
    app.cleanup();
    app.world_mut().spawn(Wind::default());
    let patch = app.world_mut().spawn(GrassPatch::default()).id();
    let blades: Vec<Entity> = (0..4)
        .map(|i| {
            app.world_mut()
                .spawn((
                    Blade::new(1.0, 3),
                    Transform::from_xyz(i as f32, 0.0, 0.0),
                    InPatch(patch),
                ))
                .id()
        })
        .collect();
    app.update();
    app.update();
    let members = |app: &App| {
        app.world()
            .get::<PatchBlades>(patch)
            .map(|m| m.entities().to_vec())
    };
    assert_eq!(
        members(&app),
        Some(blades.clone()),
        "in the order they joined"
    );
    check(&app, patch, &blades);

    // A despawned blade leaves the patch; the last one leaving empties the mesh.
    app.world_mut().despawn(blades[1]);
    app.update();
    assert_eq!(members(&app), Some(vec![blades[0], blades[2], blades[3]]));
    check(&app, patch, &[blades[0], blades[2], blades[3]]);
    for &e in &[blades[0], blades[2], blades[3]] {
        app.world_mut().entity_mut(e).remove::<InPatch>();
    }
    app.update();
    assert_eq!(members(&app), None);
    assert_eq!(
        attribute3(mesh_of(&app, patch), Mesh::ATTRIBUTE_POSITION).len(),
        0
    );
}
