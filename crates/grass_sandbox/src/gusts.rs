//! The fan at the field's edge (a local wind in a box, F to switch it), the gusts fired
//! with G (radial local winds that grow and fade), and the walker: a radial wind at the
//! camera's focus that parts the grass around it, and a trampler that leaves a trail
//! (the GPU meadow near the camera and the CPU blades); M held mows.

use bevy::prelude::*;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::trample::{GrassCutter, GrassTrampler};

use crate::camera::{OrbitCamera, keyboard_is_free};
use crate::scene::Sandbox;

/// Spawns the fan and fires gusts.
pub struct GustsPlugin;

impl Plugin for GustsPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(Startup, (setup_fan, setup_walker))
            .add_systems(
                Update,
                (
                    (toggle_fan, fire_gusts, mow).run_if(keyboard_is_free),
                    grow_gusts,
                    spin_fan,
                    follow_walker,
                ),
            );
    }
}

#[derive(Component)]
struct Fan;

#[derive(Component)]
struct FanRotor;

#[derive(Component)]
struct Gust {
    age: f32,
}

/// The walker: a radial local wind at the camera's focus that parts the grass around it,
/// as a game parts it around its player.
#[derive(Component)]
struct Walker;

fn setup_walker(mut commands: Commands, orbit: Res<OrbitCamera>) {
    commands.spawn((
        Walker,
        Name::new("walker"),
        Wind::steady(0.9).with_region(WindRegion::sphere(0.9, 0.5).with_radial(true)),
        GrassTrampler {
            radius: 0.35,
            strength: 1.0,
        },
        Transform::from_translation(orbit.focus.with_y(0.0)),
    ));
}

/// M held: the walker mows the grass to a fifth of its height.
fn mow(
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

fn follow_walker(orbit: Res<OrbitCamera>, mut walkers: Query<&mut Transform, With<Walker>>) {
    if orbit.is_changed() {
        for mut t in &mut walkers {
            t.translation = orbit.focus.with_y(0.0);
        }
    }
}

#[derive(Resource)]
struct GustLook {
    mesh: Handle<Mesh>,
    material: Handle<StandardMaterial>,
}

fn setup_fan(
    mut commands: Commands,
    sandbox: Res<Sandbox>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    // A fan at the edge of the field, blowing along +Z through a box of 3 × 8.
    let housing = materials.add(StandardMaterial {
        base_color: Color::srgb(0.3, 0.32, 0.36),
        metallic: 0.6,
        ..default()
    });
    let side = sandbox.half;
    let fan_at = Vec3::new(-side * 0.45, 0.0, -side * 0.5);
    commands
        .spawn((
            Fan,
            Name::new("fan"),
            Wind::steady(0.85)
                .with_direction(Vec3::Z)
                .with_region(WindRegion::cuboid(Vec3::new(3.0, 6.0, 10.0), 1.0)),
            Transform::from_translation(fan_at + Vec3::new(0.0, 0.0, 5.0)),
            Visibility::default(),
        ))
        .with_children(|fan| {
            fan.spawn((
                Mesh3d(meshes.add(Cuboid::new(0.3, 1.4, 0.3))),
                MeshMaterial3d(housing.clone()),
                Transform::from_xyz(0.0, 0.7, -5.2),
            ));
            fan.spawn((
                FanRotor,
                Mesh3d(meshes.add(Cuboid::new(1.6, 0.12, 0.04))),
                MeshMaterial3d(housing.clone()),
                Transform::from_xyz(0.0, 1.2, -5.0),
            ));
        });

    commands.insert_resource(GustLook {
        mesh: meshes.add(Torus::new(0.95, 1.0)),
        material: materials.add(StandardMaterial {
            base_color: Color::srgba(1.0, 1.0, 1.0, 0.35),
            alpha_mode: AlphaMode::Blend,
            unlit: true,
            ..default()
        }),
    });
}

/// F switches the fan on and off.
fn toggle_fan(keys: Res<ButtonInput<KeyCode>>, mut fans: Query<&mut Wind, With<Fan>>) {
    if keys.just_pressed(KeyCode::KeyF) {
        for mut fan in &mut fans {
            fan.strength = if fan.strength > 0.0 { 0.0 } else { 1.0 };
        }
    }
}

/// G fires a radial gust at the camera's focus: a blast that grows and fades.
fn fire_gusts(
    mut commands: Commands,
    keys: Res<ButtonInput<KeyCode>>,
    orbit: Res<OrbitCamera>,
    look: Res<GustLook>,
) {
    if keys.just_pressed(KeyCode::KeyG) {
        commands.spawn((
            Gust { age: 0.0 },
            Name::new("gust"),
            Wind::steady(1.0).with_region(WindRegion::sphere(0.5, 0.4).with_radial(true)),
            Transform::from_translation(orbit.focus.with_y(0.0)),
            Mesh3d(look.mesh.clone()),
            MeshMaterial3d(look.material.clone()),
        ));
    }
}

fn grow_gusts(
    mut commands: Commands,
    time: Res<Time>,
    mut gusts: Query<(Entity, &mut Gust, &mut Wind, &mut Transform)>,
) {
    const LIFE: f32 = 1.6;
    for (entity, mut gust, mut wind, mut transform) in &mut gusts {
        gust.age += time.delta_secs();
        if gust.age > LIFE {
            commands.entity(entity).despawn();
            continue;
        }
        let k = gust.age / LIFE;
        let radius = 0.5 + 6.0 * k;
        wind.region = Some(WindRegion::sphere(radius, radius * 0.6).with_radial(true));
        wind.strength = f64::from(1.0 - k * k);
        transform.scale = Vec3::new(radius, 1.0, radius);
    }
}

fn spin_fan(
    time: Res<Time>,
    fans: Query<&Wind, With<Fan>>,
    mut rotors: Query<&mut Transform, With<FanRotor>>,
) {
    let on = fans.iter().any(|w| w.strength > 0.0);
    if on {
        for mut t in &mut rotors {
            t.rotate_local_z(time.delta_secs() * 14.0);
        }
    }
}
