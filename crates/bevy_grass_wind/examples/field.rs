//! A field of GPU-drawn grass on rolling hills: a heightmap image, a camera that circles
//! slowly, the sun with shadows and the model's default wind.
//!
//! ```sh
//! cargo run --release --example field
//! ```

use bevy::asset::RenderAssetUsages;
use bevy::prelude::*;
use bevy::render::render_resource::{Extent3d, TextureDimension, TextureFormat};
use bevy_grass_wind::field::{FieldHeightmap, GrassField, GrassFieldPlugin};
use bevy_grass_wind::grass_wind::scatter::{FieldSpec, Grid};
use bevy_grass_wind::prelude::*;

fn main() {
    App::new()
        .add_plugins(DefaultPlugins)
        .add_plugins(FieldExample)
        .run();
}

/// The example's plugins and systems, for an app that has Bevy's renderer.
pub struct FieldExample;

impl Plugin for FieldExample {
    fn build(&self, app: &mut App) {
        app.add_plugins((GrassWindPlugin::default(), GrassFieldPlugin))
            .insert_resource(ClearColor(Color::srgb(0.55, 0.72, 0.9)))
            .add_systems(Startup, setup)
            .add_systems(Update, circle_camera);
    }
}

/// Half the side of the square field, in metres.
pub const HALF: f32 = 15.0;
/// The hills' height at a heightmap value of 1, in metres.
pub const HILLS: f32 = 2.5;
/// The heightmap's side, in pixels.
const PIXELS: u32 = 64;

/// The heightmap's values, 0 to 1, row by row (row 0 at −Z, column 0 at −X).
fn hills() -> Vec<f32> {
    (0..PIXELS * PIXELS)
        .map(|i| {
            let (x, z) = ((i % PIXELS) as f32, (i / PIXELS) as f32);
            let s = std::f32::consts::TAU / PIXELS as f32;
            let v = 0.5 + 0.3 * (x * s * 1.5).sin() * (z * s).cos() + 0.2 * (z * s * 2.0).sin();
            // Stored as 8 bits, as an image on disk would be.
            (v.clamp(0.0, 1.0) * 255.0).round() / 255.0
        })
        .collect()
}

/// The camera, the sun, the wind, the ground and the field.
pub fn setup(
    mut commands: Commands,
    mut images: ResMut<Assets<Image>>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    commands.spawn((
        Camera3d::default(),
        Transform::from_xyz(0.0, 9.0, 22.0).looking_at(Vec3::new(0.0, 1.0, 0.0), Vec3::Y),
    ));
    commands.spawn((
        DirectionalLight {
            illuminance: 10_000.0,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(5.0, 10.0, 3.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    // The model's wind, exactly: +X, strength 1, the seed's two layers of noise.
    commands.spawn(Wind::default());

    // The heightmap, kept in the main world too: the field reads it to place blades.
    let values = hills();
    let data = values
        .iter()
        .flat_map(|&v| [(v * 255.0) as u8, 0, 0, 255])
        .collect();
    let heightmap = images.add(Image::new(
        Extent3d {
            width: PIXELS,
            height: PIXELS,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        data,
        TextureFormat::Rgba8Unorm,
        RenderAssetUsages::default(),
    ));

    // The ground under the grass, raised by the same heights the field reads.
    if let Ok(grid) = Grid::new(PIXELS, PIXELS, values) {
        let mut ground = Plane3d::default()
            .mesh()
            .size(2.0 * HALF, 2.0 * HALF)
            .subdivisions(PIXELS)
            .build();
        if let Some(bevy::mesh::VertexAttributeValues::Float32x3(positions)) =
            ground.attribute_mut(Mesh::ATTRIBUTE_POSITION)
        {
            for p in positions.iter_mut() {
                let uv = (Vec2::new(p[0], p[2]) + HALF) / (2.0 * HALF);
                p[1] = grid.sample(uv) * HILLS;
            }
        }
        ground.compute_normals();
        commands.spawn((
            Mesh3d(meshes.add(ground)),
            MeshMaterial3d(materials.add(StandardMaterial {
                base_color: Color::srgb(0.22, 0.2, 0.1),
                perceptual_roughness: 0.95,
                ..default()
            })),
        ));
    }

    commands.spawn(GrassField {
        spec: FieldSpec {
            half_extents: Vec2::splat(HALF),
            density: 120.0,
            ..default()
        },
        heightmap: Some(FieldHeightmap {
            image: heightmap,
            height: HILLS,
        }),
        ..default()
    });
}

/// Circles the camera round the field, once a minute.
pub fn circle_camera(time: Res<Time>, mut cameras: Query<&mut Transform, With<Camera3d>>) {
    let angle = time.elapsed_secs() * std::f32::consts::TAU / 60.0;
    for mut camera in &mut cameras {
        *camera = Transform::from_xyz(22.0 * angle.sin(), 9.0, 22.0 * angle.cos())
            .looking_at(Vec3::new(0.0, 1.0, 0.0), Vec3::Y);
    }
}
