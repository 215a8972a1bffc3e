//! Fields on meshes: a rolling meadow mesh, turned, with a field larger than it (the
//! grass stops where the mesh does), and a boulder, a sphere flattened by its entity's
//! scale, with moss-short grass on its top standing along its normals. Each field names
//! the mesh and the entity that places it (`GrassField::with_mesh_ground`); the plugin bakes the
//! mesh's triangles into a lookup grid that the shader and `FieldBlades` both read, so
//! every blade drawn stands on the mesh, and gameplay's blades are the drawn ones.
//!
//! ```sh
//! cargo run --release --example mesh_ground
//! ```

use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, PrimitiveTopology};
use bevy::prelude::*;
use bevy_grass_wind::prelude::*;

fn main() {
    App::new()
        .add_plugins((DefaultPlugins, MeshGroundExample))
        .run();
}

/// The example, for an app that has Bevy's renderer.
pub struct MeshGroundExample;

impl Plugin for MeshGroundExample {
    fn build(&self, app: &mut App) {
        app.add_plugins(GrassWindPlugin::default())
            .insert_resource(ClearColor(Color::srgb(0.55, 0.72, 0.9)))
            .add_systems(Startup, setup);
    }
}

/// Quads along each side of the meadow's mesh.
pub const QUADS: u32 = 48;

/// Half the side of the meadow's mesh.
pub const MEADOW_HALF: f32 = 12.0;

/// The meadow's height at (x, z) in its mesh's frame: a slope with a long bump.
pub fn meadow_height(x: f32, z: f32) -> f32 {
    0.12 * x + 1.6 * (-((x - 2.0).powi(2) + 0.4 * (z + 1.0).powi(2)) / 20.0).exp()
}

/// The meadow's mesh: a square of `QUADS` × `QUADS` quads, raised by [`meadow_height`].
pub fn meadow_mesh() -> Mesh {
    let n = QUADS + 1;
    let mut positions = Vec::with_capacity((n * n) as usize);
    for k in 0..n {
        for i in 0..n {
            let x = -MEADOW_HALF + 2.0 * MEADOW_HALF * i as f32 / QUADS as f32;
            let z = -MEADOW_HALF + 2.0 * MEADOW_HALF * k as f32 / QUADS as f32;
            positions.push([x, meadow_height(x, z), z]);
        }
    }
    let mut indices = Vec::with_capacity((6 * QUADS * QUADS) as usize);
    for k in 0..QUADS {
        for i in 0..QUADS {
            let a = k * n + i;
            indices.extend([a, a + n, a + 1, a + 1, a + n, a + n + 1]);
        }
    }
    let mut mesh = Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, positions)
    .with_inserted_indices(Indices::U32(indices));
    mesh.compute_normals();
    mesh
}

/// Where the meadow's mesh stands, turned.
pub fn meadow_place() -> Transform {
    Transform::from_xyz(0.0, -1.0, 0.0).with_rotation(Quat::from_rotation_y(0.4))
}

/// Where the boulder stands: a sphere of radius 1 made 3 across and 1.2 high.
pub fn boulder_place() -> Transform {
    Transform::from_xyz(-4.0, 0.2, 3.0).with_scale(Vec3::new(3.0, 1.2, 3.0))
}

fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    commands.spawn((
        Camera3d::default(),
        // Ground to the horizon under a sky, fading into the distance fog, below the
        // meadow's lowest corner (1.44 m under its mesh, placed 1 m down).
        FieldHorizon {
            ground_height: -2.5,
            ..default()
        },
        Transform::from_xyz(-2.0, 9.0, 19.0).looking_at(Vec3::new(0.0, 0.0, -1.0), Vec3::Y),
    ));
    commands.spawn((
        DirectionalLight {
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(5.0, 10.0, 3.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn(Wind::default().with_strength(0.6));
    let soil = materials.add(StandardMaterial {
        base_color: Color::srgb(0.23, 0.19, 0.11),
        perceptual_roughness: 0.95,
        ..default()
    });
    let rock = materials.add(StandardMaterial {
        base_color: Color::srgb(0.42, 0.41, 0.39),
        perceptual_roughness: 0.9,
        ..default()
    });
    let meadow = meshes.add(meadow_mesh());
    let boulder = meshes.add(Sphere::new(1.0).mesh().uv(48, 24));
    let meadow_entity = commands
        .spawn((Mesh3d(meadow.clone()), MeshMaterial3d(soil), meadow_place()))
        .id();
    let boulder_entity = commands
        .spawn((
            Mesh3d(boulder.clone()),
            MeshMaterial3d(rock),
            boulder_place(),
        ))
        .id();
    // The meadow's field is larger than its mesh: past the mesh's rim there is no grass.
    commands.spawn((
        GrassField::new(Vec2::splat(32.0))
            .with_density(110.0)
            .with_mesh_ground(meadow, Some(meadow_entity)),
        Transform::default(),
    ));
    // Short, dense grass over the boulder, each blade along the rock's normal.
    let mut moss = GrassField::new(Vec2::splat(6.2))
        .with_density(300.0)
        .with_mesh_ground(boulder, Some(boulder_entity));
    moss.spec.height = 0.10..0.22;
    moss.spec.width = 0.02..0.035;
    moss.spec.follow_normal = true;
    moss.root_color = Color::srgb(0.12, 0.30, 0.05);
    moss.tip_color = Color::srgb(0.45, 0.65, 0.15);
    commands.spawn((
        moss,
        Transform::from_translation(boulder_place().translation),
    ));
}
