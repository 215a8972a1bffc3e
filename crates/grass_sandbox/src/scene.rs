//! The scene: the sun and sky light, the ground, the global wind, the field of blades
//! and the flowers on some of their tips.

use bevy::light::CascadeShadowConfigBuilder;
use bevy::prelude::*;
use bevy_grass_wind::patch::{BladeLook, GrassPatch, Scatter};
use bevy_grass_wind::prelude::*;

/// Spawns the scene with a field of `blades` blades.
pub struct ScenePlugin {
    pub blades: usize,
}

impl Plugin for ScenePlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(ClearColor(Color::srgb(0.53, 0.72, 0.92)))
            .insert_resource(Sandbox {
                blades: self.blades,
            })
            .add_systems(Startup, setup_scene);
    }
}

/// What the scene was built with.
#[derive(Resource)]
pub struct Sandbox {
    pub blades: usize,
}

/// Half the side of the square field that holds `blades` blades at about 30 a unit².
pub fn field_half_extent(blades: usize) -> f32 {
    (blades as f32 / 120.0).sqrt().clamp(2.0, 60.0)
}

/// Spawns the scene; a system in `Startup`.
pub fn setup_scene(
    mut commands: Commands,
    sandbox: Res<Sandbox>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    // Sun with shadows, and sky light.
    commands.spawn((
        DirectionalLight {
            illuminance: 12_000.0,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(6.0, 12.0, 4.0).looking_at(Vec3::ZERO, Vec3::Y),
        CascadeShadowConfigBuilder {
            maximum_distance: 40.0,
            first_cascade_far_bound: 8.0,
            ..default()
        }
        .build(),
    ));
    commands.insert_resource(GlobalAmbientLight {
        color: Color::srgb(0.75, 0.85, 1.0),
        brightness: 350.0,
        ..default()
    });

    // Ground.
    commands.spawn((
        Mesh3d(meshes.add(Plane3d::default().mesh().size(80.0, 80.0))),
        MeshMaterial3d(materials.add(StandardMaterial {
            base_color: Color::srgb(0.23, 0.19, 0.11),
            perceptual_roughness: 0.95,
            ..default()
        })),
    ));

    // The global wind: the model's, with gusts that travel across the field.
    commands.spawn(
        Wind::default()
            .with_direction(Vec3::new(1.0, 0.0, 0.35))
            .with_wave_speed(6.0),
    );

    // The field.
    let patch = commands.spawn(GrassPatch::default()).id();
    let side = field_half_extent(sandbox.blades);
    let blades = Scatter {
        count: sandbox.blades,
        half_extents: Vec2::splat(side),
        seed: 7,
        look: BladeLook {
            width: 0.045,
            ..default()
        },
        ..default()
    }
    .spawn(&mut commands, patch, Vec3::ZERO);

    // Flowers on some tips.
    let petal = meshes.add(
        Sphere::new(0.035)
            .mesh()
            .ico(1)
            .unwrap_or_else(|_| Sphere::new(0.035).into()),
    );
    let colors = [
        Color::srgb(0.95, 0.85, 0.2),
        Color::srgb(0.95, 0.95, 0.95),
        Color::srgb(0.85, 0.3, 0.55),
    ];
    let flower_materials: Vec<_> = colors
        .iter()
        .map(|&c| {
            materials.add(StandardMaterial {
                base_color: c,
                ..default()
            })
        })
        .collect();
    for (k, &blade) in blades.iter().enumerate().step_by(97) {
        commands.spawn((
            BladeAttachment::tip(blade),
            Mesh3d(petal.clone()),
            MeshMaterial3d(flower_materials[k % flower_materials.len()].clone()),
        ));
    }
}
