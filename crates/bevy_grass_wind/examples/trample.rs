//! A walker leaving a trail: a `GrassTrampler` on an entity that walks in a circle
//! through a patch of CPU-posed blades; the grass it crossed leans away from its path
//! and stands again over three seconds. Hold **M** to mow as it walks (a `GrassCutter`).
//!
//! ```sh
//! cargo run --release --example trample
//! ```
//!
//! The map is one for the world: CPU blades (this patch, attachments) and GPU fields
//! (and their `FieldBladeAnchor`s) all read it, so a field under the walker is trampled
//! the same way.

use bevy::prelude::*;
use bevy_grass_wind::patch::{BladeLook, GrassPatch, GrassPatchPlugin, Scatter};
use bevy_grass_wind::prelude::*;

fn main() {
    App::new()
        .add_plugins(DefaultPlugins)
        .add_plugins(TrampleExample)
        .run();
}

/// The example's plugins and systems, for an app that has Bevy's renderer.
pub struct TrampleExample;

impl Plugin for TrampleExample {
    fn build(&self, app: &mut App) {
        app.add_plugins((GrassWindPlugin::default(), GrassPatchPlugin))
            .insert_resource(ClearColor(Color::srgb(0.55, 0.72, 0.9)))
            .add_systems(Startup, setup)
            .add_systems(Update, (walk, mow, report));
    }
}

/// The walker.
#[derive(Component)]
pub struct Walker;

/// The circle the walker follows, in metres, and its speed in metres a second.
pub const CIRCLE: f32 = 2.0;
/// The walker's speed.
pub const SPEED: f32 = 1.2;

/// The camera, the sun, a gentle wind, a patch of 4,000 blades and the walker.
pub fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    commands.spawn((
        Camera3d::default(),
        // Ground to the horizon under a sky, fading into the distance fog.
        FieldHorizon::default(),
        Transform::from_xyz(0.0, 5.5, 5.5).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn((
        DirectionalLight {
            illuminance: 10_000.0,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(3.0, 8.0, 4.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn(Wind::default().with_strength(0.4));
    commands.spawn((
        Mesh3d(meshes.add(Plane3d::default().mesh().size(8.0, 8.0))),
        MeshMaterial3d(materials.add(Color::srgb(0.22, 0.2, 0.1))),
    ));
    let patch = commands.spawn(GrassPatch::default()).id();
    Scatter {
        count: 4_000,
        half_size: Vec2::splat(3.0),
        seed: 3,
        height: 0.35..0.6,
        look: BladeLook {
            width: 0.03,
            ..default()
        },
        ..default()
    }
    .spawn(&mut commands, patch, Vec3::ZERO);
    commands.spawn((
        Walker,
        GrassTrampler {
            radius: 0.35,
            strength: 1.0,
        },
        Mesh3d(meshes.add(Capsule3d::new(0.12, 0.5))),
        MeshMaterial3d(materials.add(Color::srgb(0.8, 0.3, 0.2))),
        Transform::from_xyz(CIRCLE, 0.37, 0.0),
    ));
}

/// Walks the circle.
pub fn walk(time: Res<Time>, mut walkers: Query<&mut Transform, With<Walker>>) {
    let angle = time.elapsed_secs() * SPEED / CIRCLE;
    for mut walker in &mut walkers {
        walker.translation = Vec3::new(CIRCLE * angle.cos(), 0.37, CIRCLE * angle.sin());
    }
}

/// **M** held: the walker mows to a fifth of the grass's height.
pub fn mow(
    keys: Res<ButtonInput<KeyCode>>,
    mut commands: Commands,
    walkers: Query<Entity, With<Walker>>,
) {
    for walker in &walkers {
        if keys.just_pressed(KeyCode::KeyM) {
            commands.entity(walker).insert(GrassCutter {
                radius: 0.35,
                keep: 0.2,
            });
        } else if keys.just_released(KeyCode::KeyM) {
            commands.entity(walker).remove::<GrassCutter>();
        }
    }
}

/// Prints the cells in use every two seconds.
pub fn report(time: Res<Time>, map: Res<TrampleMap>, mut last: Local<u32>) {
    let now = (time.elapsed_secs() / 2.0) as u32;
    if now != *last {
        *last = now;
        info!("trample map: {} cells in use", map.len());
    }
}
