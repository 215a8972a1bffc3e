//! A field of GPU-drawn grass on rolling hills, with its own ground, in the model's
//! wind; the camera circles slowly and the sun casts shadows.
//!
//! ```sh
//! cargo run --release --example field
//! ```

use bevy::prelude::*;
use bevy_grass_wind::prelude::*;

fn main() {
    App::new().add_plugins((DefaultPlugins, FieldExample)).run();
}

/// The example, for an app that has Bevy's renderer.
pub struct FieldExample;

impl Plugin for FieldExample {
    fn build(&self, app: &mut App) {
        // With Bevy's PBR in the app, the wind plugin adds the fields' plugin too.
        app.add_plugins(GrassWindPlugin::default())
            .insert_resource(ClearColor(Color::srgb(0.55, 0.72, 0.9)))
            .add_systems(Startup, setup)
            .add_systems(Update, circle_camera);
    }
}

fn setup(mut commands: Commands) {
    commands.spawn((
        Camera3d::default(),
        // Ground to the horizon under a sky, fading into the distance fog.
        FieldHorizon::default(),
        Transform::from_xyz(0.0, 9.0, 22.0),
    ));
    commands.spawn((
        DirectionalLight {
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(5.0, 10.0, 3.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    // The model's wind, exactly: +X, strength 1, two layers of noise.
    commands.spawn(Wind::default());
    // 30 m square, 120 blades a square metre, on hills; FieldSoil makes its ground.
    commands.spawn((
        GrassField::new(Vec2::splat(30.0))
            .with_density(120.0)
            .with_heights(|p| 1.2 + 0.8 * (p.x * 0.3).sin() * (p.y * 0.2).cos()),
        FieldSoil::default(),
    ));
}

/// Circles the camera round the field, once a minute.
fn circle_camera(time: Res<Time>, mut cameras: Query<&mut Transform, With<Camera3d>>) {
    let angle = time.elapsed_secs() * std::f32::consts::TAU / 60.0;
    for mut camera in &mut cameras {
        *camera = Transform::from_xyz(22.0 * angle.sin(), 9.0, 22.0 * angle.cos())
            .looking_at(Vec3::new(0.0, 1.0, 0.0), Vec3::Y);
    }
}
