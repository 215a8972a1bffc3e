//! Lasting edits: a field of GPU grass with a pad cleared under a building, a lawn
//! mown to a fifth of the grass's height, and a path through the pad painted back. Each
//! is a `GrassEdit` message, as a level editor, a save file or a server would send it;
//! **C** clears a disc where the camera looks, **R** restores it, **S** saves the mask
//! to `edits.mask` and **L** loads it back.
//!
//! ```sh
//! cargo run --release --example edits
//! ```

use bevy::prelude::*;
use bevy_grass_wind::field::{EditAction, GrassBrush, GrassEdit, GrassFieldEdits};
use bevy_grass_wind::prelude::*;

fn main() {
    App::new().add_plugins((DefaultPlugins, EditsExample)).run();
}

/// The example, for an app that has Bevy's renderer.
pub struct EditsExample;

impl Plugin for EditsExample {
    fn build(&self, app: &mut App) {
        app.add_plugins(GrassWindPlugin::default())
            .insert_resource(ClearColor(Color::srgb(0.55, 0.72, 0.9)))
            .add_systems(Startup, setup)
            .add_systems(Update, keys);
    }
}

/// The field the edits are made to.
#[derive(Component)]
pub struct Meadow;

/// The building's pad: where it stands, and its half size.
pub const PAD: (Vec3, Vec2) = (Vec3::new(-2.2, 0.0, -1.0), Vec2::new(2.6, 2.0));
/// The lawn: a strip mown to a fifth of the height.
pub const LAWN: (Vec3, Vec2) = (Vec3::new(3.0, 0.0, 1.0), Vec2::new(2.5, 3.0));

fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut edits: MessageWriter<GrassEdit>,
) {
    commands.spawn((
        Camera3d::default(),
        // Ground to the horizon under a sky, fading into the distance fog.
        FieldHorizon::default(),
        Transform::from_xyz(0.0, 9.5, 8.5).looking_at(Vec3::new(0.0, 0.0, 0.2), Vec3::Y),
    ));
    commands.spawn((
        DirectionalLight {
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(4.0, 10.0, 6.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn(Wind::default().with_strength(0.5));
    let field = commands
        .spawn((
            Meadow,
            GrassField::new(Vec2::splat(9.0)).with_density(150.0),
            FieldSoil::default(),
        ))
        .id();
    // The building, on its pad.
    commands.spawn((
        Mesh3d(meshes.add(Cuboid::new(3.0, 2.0, 2.0))),
        MeshMaterial3d(materials.add(Color::srgb(0.75, 0.7, 0.65))),
        Transform::from_translation(PAD.0 + Vec3::Y),
    ));
    let rect = |(center, half_size): (Vec3, Vec2), yaw| GrassBrush::Rect {
        center,
        half_size,
        yaw,
    };
    edits.write_batch([
        // No grass under the building, nor a little way round it.
        GrassEdit {
            field,
            brush: rect(PAD, 0.0),
            action: EditAction::Clear,
        },
        // A lawn, mown for good.
        GrassEdit {
            field,
            brush: rect(LAWN, 0.0),
            action: EditAction::Mow { keep: 0.2 },
        },
        // A path round the pad's corner, painted back: grass again, fading at its rim.
        GrassEdit {
            field,
            brush: GrassBrush::Circle {
                center: PAD.0 + Vec3::new(-2.6, 0.0, 2.0),
                radius: 1.2,
                falloff: 0.6,
            },
            action: EditAction::Restore,
        },
    ]);
}

/// **C** and **R**: clear or restore a disc where the camera looks; **S** and **L**:
/// save the mask to `edits.mask` and load it back.
fn keys(
    keys: Res<ButtonInput<KeyCode>>,
    cameras: Query<&GlobalTransform, With<Camera3d>>,
    mut fields: Query<(Entity, &mut GrassFieldEdits), With<Meadow>>,
    mut edits: MessageWriter<GrassEdit>,
) {
    let (Ok(camera), Ok((field, mut mask))) = (cameras.single(), fields.single_mut()) else {
        return;
    };
    // Where the camera's view meets the ground.
    let (eye, ahead) = (camera.translation(), camera.forward());
    let center = eye - ahead * (eye.y / ahead.y.min(-1e-3));
    let disc = GrassBrush::Circle {
        center,
        radius: 1.0,
        falloff: 0.4,
    };
    if keys.just_pressed(KeyCode::KeyC) {
        edits.write(GrassEdit {
            field,
            brush: disc,
            action: EditAction::Clear,
        });
    }
    if keys.just_pressed(KeyCode::KeyR) {
        edits.write(GrassEdit {
            field,
            brush: disc,
            action: EditAction::Restore,
        });
    }
    if keys.just_pressed(KeyCode::KeyS) {
        match std::fs::write("edits.mask", mask.save()) {
            Ok(()) => info!("saved the mask to edits.mask"),
            Err(e) => warn!("edits.mask: {e}"),
        }
    }
    if keys.just_pressed(KeyCode::KeyL) {
        match std::fs::read("edits.mask").map(|bytes| mask.load(&bytes)) {
            Ok(Ok(())) => info!("loaded the mask from edits.mask"),
            Ok(Err(e)) => warn!("edits.mask: {e}; the mask in use is kept"),
            Err(e) => warn!("edits.mask: {e}"),
        }
    }
}
