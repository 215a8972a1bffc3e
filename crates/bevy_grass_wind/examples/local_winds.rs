//! Local winds: a fan blowing through a box (toggled with **F**) and a blast that
//! pushes the grass away from a point (fired with **Space**), over a GPU field and the
//! model's global wind.
//!
//! ```sh
//! cargo run --release --example local_winds
//! ```

use bevy::prelude::*;
use bevy_grass_wind::field::FieldSpec;
use bevy_grass_wind::prelude::*;

fn main() {
    App::new()
        .add_plugins(DefaultPlugins)
        .add_plugins(LocalWindsExample)
        .run();
}

/// The example's plugins and systems, for an app that has Bevy's renderer.
pub struct LocalWindsExample;

impl Plugin for LocalWindsExample {
    fn build(&self, app: &mut App) {
        app.add_plugins(GrassWindPlugin::default())
            .insert_resource(ClearColor(Color::srgb(0.55, 0.72, 0.9)))
            .add_systems(Startup, setup)
            .add_systems(Update, (toggle_fan, fire_blast, blow_blasts).chain());
    }
}

/// The fan's wind, on when its strength is above 0.
#[derive(Component)]
pub struct Fan;

/// A blast: a radial wind that swells and dies away over [`BLAST_SECONDS`].
#[derive(Component)]
pub struct Blast {
    /// Seconds since it was fired.
    pub age: f32,
}

/// How long a blast lasts.
pub const BLAST_SECONDS: f32 = 1.5;
/// The fan's strength when on.
pub const FAN_STRENGTH: f64 = 0.9;

/// The camera, the sun, the global wind (gentle), the field, and the fan.
pub fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    commands.spawn((
        Camera3d::default(),
        Transform::from_xyz(0.0, 9.0, 13.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn((
        DirectionalLight {
            illuminance: 10_000.0,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(3.0, 8.0, 4.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn(Wind::default().with_strength(0.3));
    commands.spawn((
        Mesh3d(meshes.add(Plane3d::default().mesh().size(18.0, 18.0))),
        MeshMaterial3d(materials.add(Color::srgb(0.22, 0.2, 0.1))),
    ));
    commands.spawn(GrassField {
        spec: FieldSpec {
            half_size: Vec2::splat(8.0),
            density: 150.0,
            ..default()
        },
        ..default()
    });
    // A fan at the field's −X edge blowing along +Z through a box 8 m long, fading out
    // over its last metre.
    commands.spawn((
        Fan,
        Wind::steady(1.0)
            .with_strength(FAN_STRENGTH)
            .with_direction(Vec3::Z)
            .with_region(WindRegion::cuboid(Vec3::new(3.0, 4.0, 8.0), 1.0)),
        Transform::from_xyz(-4.0, 0.0, 0.0),
    ));
}

/// **F** turns the fan on and off.
pub fn toggle_fan(keys: Res<ButtonInput<KeyCode>>, mut fans: Query<&mut Wind, With<Fan>>) {
    if keys.just_pressed(KeyCode::KeyF) {
        for mut fan in &mut fans {
            let on = fan.strength > 0.0;
            fan.strength = if on { 0.0 } else { FAN_STRENGTH };
        }
    }
}

/// **Space** fires a blast at a point of the field that moves with time.
pub fn fire_blast(keys: Res<ButtonInput<KeyCode>>, time: Res<Time>, mut commands: Commands) {
    if keys.just_pressed(KeyCode::Space) {
        let a = time.elapsed_secs();
        commands.spawn((
            Blast { age: 0.0 },
            Wind::steady(1.0).with_region(WindRegion::sphere(0.5, 0.5).with_radial(true)),
            Transform::from_xyz(3.0 * a.cos(), 0.0, 3.0 * a.sin()),
        ));
    }
}

/// Each blast's sphere grows as its push fades; it is despawned when spent.
pub fn blow_blasts(
    time: Res<Time>,
    mut commands: Commands,
    mut blasts: Query<(Entity, &mut Blast, &mut Wind)>,
) {
    for (entity, mut blast, mut wind) in &mut blasts {
        blast.age += time.delta_secs();
        let share = blast.age / BLAST_SECONDS;
        if share >= 1.0 {
            commands.entity(entity).despawn();
            continue;
        }
        wind.strength = f64::from(1.0 - share);
        wind.region = Some(WindRegion::sphere(0.5 + 5.0 * share, 1.0).with_radial(true));
    }
}
