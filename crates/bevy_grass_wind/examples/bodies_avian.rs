//! Bodies pressing the grass, with avian3d: a ball rolls and a crate slides across a GPU
//! field, each a `ColliderTrampler` that tramples in its collider's shape: the ball a
//! trail as wide as itself, the crate its own rectangle, turned with it. The crate is
//! lifted above its `max_height` every few seconds and tramples nothing in the air.
//!
//! ```sh
//! cargo run --release --example bodies_avian --features avian
//! ```

use avian3d::prelude::*;
use bevy::prelude::*;
use bevy_grass_wind::avian::ColliderTrampler;
use bevy_grass_wind::prelude::*;

fn main() {
    App::new()
        .add_plugins((DefaultPlugins, AvianBodiesExample))
        .run();
}

/// The example, for an app that has Bevy's renderer.
pub struct AvianBodiesExample;

impl Plugin for AvianBodiesExample {
    fn build(&self, app: &mut App) {
        app.add_plugins((PhysicsPlugins::default(), GrassWindPlugin::default()))
            .insert_resource(ClearColor(Color::srgb(0.55, 0.72, 0.9)))
            .add_systems(Startup, setup)
            .add_systems(Update, push_bodies);
    }
}

/// A body the example keeps going.
#[derive(Component)]
pub struct Body;

/// The ball.
#[derive(Component)]
pub struct Ball;

/// The crate.
#[derive(Component)]
pub struct Crate;

/// Where the bodies start, on the ground's X.
pub const START: f32 = -6.0;

fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    commands.spawn((
        Camera3d::default(),
        Transform::from_xyz(0.0, 7.0, 11.0).looking_at(Vec3::new(0.0, 0.0, 0.5), Vec3::Y),
    ));
    commands.spawn((
        DirectionalLight {
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(4.0, 10.0, 6.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn(Wind::default().with_strength(0.5));
    // Flat ground, for the grass and for the physics.
    commands.spawn((
        RigidBody::Static,
        Collider::cuboid(40.0, 0.2, 40.0),
        Transform::from_xyz(0.0, -0.1, 0.0),
    ));
    commands.spawn((
        GrassField::new(Vec2::splat(9.0)).with_density(150.0),
        FieldSoil::default(),
    ));
    commands.spawn((
        (Body, Ball),
        RigidBody::Dynamic,
        Collider::sphere(0.45),
        LinearVelocity(Vec3::new(2.2, 0.0, 0.0)),
        ColliderTrampler::default(),
        Mesh3d(meshes.add(Sphere::new(0.45))),
        MeshMaterial3d(materials.add(Color::srgb(0.85, 0.3, 0.2))),
        Transform::from_xyz(START, 0.45, -1.5),
    ));
    commands.spawn((
        (Body, Crate),
        RigidBody::Dynamic,
        Collider::cuboid(1.2, 0.6, 0.8),
        Friction::new(0.05),
        LinearVelocity(Vec3::new(2.5, 0.0, 0.0)),
        ColliderTrampler {
            max_height: Some(0.3),
            ..default()
        },
        Mesh3d(meshes.add(Cuboid::new(1.2, 0.6, 0.8))),
        MeshMaterial3d(materials.add(Color::srgb(0.6, 0.45, 0.25))),
        Transform::from_xyz(START, 0.3, 1.5).with_rotation(Quat::from_rotation_y(0.4)),
    ));
}

/// Keeps the bodies going: each one that has crossed the field starts again at the other
/// side, and the crate is tossed up now and then.
fn push_bodies(
    time: Res<Time>,
    mut bodies: Query<(&mut Transform, &mut LinearVelocity, Has<Crate>), With<Body>>,
) {
    for (mut at, mut velocity, is_crate) in &mut bodies {
        if at.translation.x > -START {
            at.translation.x = START;
        }
        if velocity.0.x < 1.5 {
            velocity.0.x = if is_crate { 2.5 } else { 2.2 };
        }
        // Every 6 s, a hop: in the air above its max_height, it tramples nothing.
        if is_crate && time.elapsed_secs() % 6.0 < time.delta_secs() {
            velocity.0.y = 4.0;
        }
    }
}
