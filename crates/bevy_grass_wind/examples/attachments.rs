//! Things that ride on grass: flowers on the tips of GPU-drawn field blades, through
//! `FieldBladeAnchor` (a CPU twin of a drawn blade), and a butterfly on the tip of a
//! blade posed on the CPU, flapping as the blade sways.
//!
//! ```sh
//! cargo run --release --example attachments
//! ```

use bevy::prelude::*;
use bevy_grass_wind::field::BladeId;
use bevy_grass_wind::field::FieldSpec;
use bevy_grass_wind::patch::{BladeLook, GrassPatch, GrassPatchPlugin, InPatch};
use bevy_grass_wind::prelude::*;

fn main() {
    App::new()
        .add_plugins(DefaultPlugins)
        .add_plugins(AttachmentsExample)
        .run();
}

/// The example's plugins and systems, for an app that has Bevy's renderer.
pub struct AttachmentsExample;

impl Plugin for AttachmentsExample {
    fn build(&self, app: &mut App) {
        app.add_plugins((GrassWindPlugin::default(), GrassPatchPlugin))
            .insert_resource(ClearColor(Color::srgb(0.55, 0.72, 0.9)))
            .add_systems(Startup, setup)
            .add_systems(Update, flap);
    }
}

/// Flowers in the field: one on every this many blades of its one chunk.
pub const FLOWER_EVERY: usize = 97;
/// How many flowers.
pub const FLOWERS: usize = 60;

/// A butterfly's wing.
#[derive(Component)]
pub struct Wing {
    /// +1 for the right wing, −1 for the left.
    pub side: f32,
}

/// The camera, the sun, a gusty wind, the field and its flowers, a tall CPU blade and
/// its butterfly.
pub fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    commands.spawn((
        Camera3d::default(),
        Transform::from_xyz(0.0, 2.2, 5.5).looking_at(Vec3::new(0.0, 0.5, 0.0), Vec3::Y),
    ));
    commands.spawn((
        DirectionalLight {
            illuminance: 10_000.0,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(3.0, 8.0, 4.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn(Wind::default().with_wave_speed(3.0));
    commands.spawn((
        Mesh3d(meshes.add(Plane3d::default().mesh().size(10.0, 10.0))),
        MeshMaterial3d(materials.add(Color::srgb(0.22, 0.2, 0.1))),
    ));

    let field = commands
        .spawn(GrassField {
            spec: FieldSpec {
                half_size: Vec2::splat(4.0),
                density: 300.0,
                ..default()
            },
            ..default()
        })
        .id();

    // A flower on some field blades: each anchor is the CPU twin of a drawn blade, and
    // the flower is attached to the twin's tip, so it rides the blade the GPU draws.
    let petal = meshes.add(Sphere::new(0.03).mesh().uv(8, 6));
    let colors = [
        Color::srgb(0.95, 0.85, 0.2),
        Color::srgb(0.95, 0.95, 0.95),
        Color::srgb(0.85, 0.3, 0.55),
    ];
    let flower_materials: Vec<_> = colors.iter().map(|&c| materials.add(c)).collect();
    for k in 0..FLOWERS {
        let anchor = commands
            .spawn(FieldBladeAnchor::new(
                field,
                BladeId {
                    cell: (0, 0),
                    index: (k * FLOWER_EVERY) as u32,
                },
            ))
            .id();
        commands.spawn((
            BladeAttachment::tip(anchor),
            Mesh3d(petal.clone()),
            MeshMaterial3d(flower_materials[k % colors.len()].clone()),
        ));
    }

    // One tall blade posed on the CPU, drawn in a patch, with a butterfly on its tip.
    let patch = commands.spawn(GrassPatch::default()).id();
    let blade = commands
        .spawn((
            Blade::new(1.3, 10).with_stiffness(0.8),
            BladeLook {
                width: 0.05,
                ..default()
            },
            InPatch(patch),
            Transform::from_xyz(0.6, 0.0, 1.5),
        ))
        .id();
    let wing = meshes.add(Ellipse::new(0.05, 0.03));
    let wing_material = materials.add(StandardMaterial {
        base_color: Color::srgb(0.95, 0.55, 0.1),
        double_sided: true,
        cull_mode: None,
        ..default()
    });
    commands
        .spawn((
            BladeAttachment::tip(blade).with_offset(Transform::from_xyz(0.0, 0.02, 0.0)),
            Visibility::default(),
        ))
        .with_children(|butterfly| {
            for side in [1.0, -1.0] {
                butterfly.spawn((
                    Wing { side },
                    Mesh3d(wing.clone()),
                    MeshMaterial3d(wing_material.clone()),
                    Transform::default(),
                ));
            }
        });
}

/// Flaps the wings: each wing turns about the body's axis, and sits beside it.
pub fn flap(time: Res<Time>, mut wings: Query<(&Wing, &mut Transform)>) {
    let beat = (time.elapsed_secs() * 9.0).sin() * 0.9;
    for (wing, mut transform) in &mut wings {
        let rotation = Quat::from_rotation_z(wing.side * (0.6 + beat))
            * Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2);
        *transform = Transform::from_rotation(rotation)
            .with_translation(rotation * Vec3::new(wing.side * 0.05, 0.0, 0.0));
    }
}
