//! The scene: the sun and sky light, the ground, the global wind, a meadow drawn by the
//! GPU, and by the camera a patch of CPU-posed blades.

use bevy::light::CascadeShadowConfigBuilder;
use bevy::prelude::*;
use bevy_grass_wind::field::{
    FieldGroundExtension, FieldGroundMaterial, FieldGroundOf, FieldHorizon, FieldLod,
    FieldPassSettings, FieldQuality, FieldShadows, FieldStyle, FieldStyleHandle, GrassField,
};
use bevy_grass_wind::grass_wind::scatter::FieldSpec;
use bevy_grass_wind::patch::{BladeLook, GrassPatch, Scatter};
use bevy_grass_wind::prelude::*;

/// Spawns the scene with a square meadow of `blades` blades, `half` its half side.
pub struct ScenePlugin {
    pub blades: u64,
    pub half: f32,
    /// The meadow's style (`--style`): its name and its values, read at start.
    pub style: Option<(String, FieldStyle)>,
    /// The meadow's quality tier (`--quality`).
    pub quality: FieldQuality,
}

impl Plugin for ScenePlugin {
    fn build(&self, app: &mut App) {
        // Room for every blade of the meadow in each view, up to 2M a view (16 MB), for
        // two views: the walker's camera and the minimap's (the sun's cascades draw
        // their camera's blades and take no room).
        let per_view = self.blades.clamp(1 << 19, 2_000_000) as u32;
        app.insert_resource(ClearColor(Color::srgb(0.53, 0.72, 0.92)))
            .insert_resource(FieldPassSettings {
                instances_per_view: per_view,
                views: 2,
                ..default()
            })
            .insert_resource(Sandbox {
                blades: self.blades,
                half: self.half,
                style: self.style.clone(),
                quality: self.quality,
            })
            .add_systems(Startup, setup_scene)
            .add_systems(PostStartup, horizon_for_the_camera);
    }
}

/// What the scene was built with.
#[derive(Resource)]
pub struct Sandbox {
    pub blades: u64,
    /// Half the meadow's side.
    pub half: f32,
    /// The meadow's style, if one was picked.
    pub style: Option<(String, FieldStyle)>,
    /// The meadow's quality tier.
    pub quality: FieldQuality,
}

/// Blades per unit² of the meadow.
pub const MEADOW_DENSITY: f32 = 250.0;

/// CPU-posed blades in the patch by the camera.
pub const CPU_BLADES: usize = 600;

/// Half the side of the square meadow that holds `blades` blades at `density` a unit².
pub fn field_half_extent(blades: usize, density: f32) -> f32 {
    (blades as f32 / density).sqrt().max(1.0) * 0.5
}

/// Spawns the scene; a system in `Startup`.
pub fn setup_scene(
    mut commands: Commands,
    sandbox: Res<Sandbox>,
    server: Res<AssetServer>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut grounds: ResMut<Assets<FieldGroundMaterial>>,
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

    // The global wind: the model's, with gusts that travel across the field.
    commands.spawn((
        Name::new("meadow wind"),
        Wind::default()
            .with_direction(Vec3::new(1.0, 0.0, 0.35))
            .with_wave_speed(6.0),
    ));

    // The meadow, drawn and bent by the GPU.
    let half = sandbox.half;
    let mut meadow = GrassField {
        spec: FieldSpec {
            half_size: Vec2::splat(half),
            density: if sandbox.blades == 0 {
                0.0
            } else {
                MEADOW_DENSITY
            },
            seed: 7,
            segments: 6,
            height: 0.3..0.75,
            width: 0.02..0.035,
            stiffness: 0.6..1.0,
            exponent: 1.2..2.2,
            shade: 0.75..1.15,
            chunk_size: 6.0,
            follow_normal: false,
            variation: None,
            clumps: None,
        },
        // From 8 m to 16 m, the far level takes over: 40% of the blades, widened to keep
        // the cover, through 3 of their 6 segments.
        lod: Some(FieldLod {
            distance: 8.0,
            margin: 8.0,
            blades: 0.4,
            segments: 3,
        }),
        fade_start: Some(60.0),
        fade_distance: 20.0,
        // The blades within 8 m cast shadows (thinning out from 6 m): the sun's first two
        // cascades draw them, and its farther two none.
        shadows: FieldShadows::Near(8.0),
        ..default()
    };
    // Dressed in its style from the first frame, and again as the style's file changes.
    if let Some((_, style)) = &sandbox.style {
        style.apply(&mut meadow);
        if sandbox.blades == 0 {
            meadow.spec.density = 0.0;
        }
    }
    let ground_for = FieldGroundExtension::for_field(&meadow, Vec3::ZERO);
    let field = if let Some((name, _)) = &sandbox.style {
        let handle = server.load::<FieldStyle>(format!("styles://{name}.style.ron"));
        commands
            .spawn((meadow, FieldStyleHandle(handle), sandbox.quality))
            .id()
    } else {
        commands.spawn((meadow, sandbox.quality)).id()
    };
    // Ground, under the whole meadow: soil near the camera, the meadow's colour far off,
    // where its blades thin out and fade (and it follows the meadow's colours as its
    // style or the panel changes them). Past it, the horizon's ground goes on in the
    // meadow's far colour (`horizon_for_the_camera`).
    let ground = sandbox.half * 2.0;
    commands.spawn((
        Mesh3d(meshes.add(Plane3d::default().mesh().size(ground, ground))),
        MeshMaterial3d(grounds.add(FieldGroundMaterial {
            base: StandardMaterial {
                base_color: Color::srgb(0.23, 0.19, 0.11),
                perceptual_roughness: 0.95,
                ..default()
            },
            extension: ground_for,
        })),
        FieldGroundOf(field),
    ));

    // A patch of CPU-posed blades by the camera (the meadow's flowers are its own
    // blades: flowers on CPU blades are the `attachments` example's).
    let patch = commands.spawn(GrassPatch::default()).id();
    Scatter {
        count: CPU_BLADES,
        half_size: Vec2::splat(1.2),
        seed: 7,
        height: 0.45..0.9,
        look: BladeLook {
            width: 0.04,
            ..default()
        },
        ..default()
    }
    .spawn(&mut commands, patch, Vec3::new(0.8, 0.0, 1.5));
}

/// Ground to the horizon under a sky for the walker's camera: past the meadow, its far
/// colour goes on into the distance fog.
fn horizon_for_the_camera(
    mut commands: Commands,
    cameras: Query<Entity, With<crate::camera::MainCamera>>,
    fields: Query<Entity, With<GrassField>>,
) {
    let Some(field) = fields.iter().next() else {
        return;
    };
    for camera in &cameras {
        commands
            .entity(camera)
            .insert(FieldHorizon::of_field(field));
    }
}
