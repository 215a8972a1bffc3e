//! This crate's panel beside bevy-inspector-egui's world inspector, as a game that
//! already runs that inspector adds it: one `EguiPlugin`, one egui, both windows.
//! `Wind`, `Blade`, `GrassField` and the other components are `Reflect`, so the world
//! inspector lists and edits them too.
//!
//! ```sh
//! cargo run -p grass_sandbox --example beside_world_inspector
//! ```

use bevy::prelude::*;
use bevy_egui::EguiPlugin;
use bevy_grass_wind::field::FieldSpec;
use bevy_grass_wind::field::{GrassField, GrassFieldPlugin};
use bevy_grass_wind::prelude::*;
use bevy_grass_wind_inspector::GrassWindInspectorPlugin;
use bevy_inspector_egui::quick::WorldInspectorPlugin;

fn main() {
    App::new()
        .add_plugins(DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window {
                title: "grass and wind beside the world inspector".into(),
                ..default()
            }),
            ..default()
        }))
        .add_plugins(BesideWorldInspectorExample)
        .run();
}

/// The example's plugins and systems, for an app that has Bevy's renderer: one
/// `EguiPlugin`, the world inspector, the grass plugins and this crate's panel.
pub struct BesideWorldInspectorExample;

impl Plugin for BesideWorldInspectorExample {
    fn build(&self, app: &mut App) {
        app.add_plugins(EguiPlugin::default())
            .add_plugins(WorldInspectorPlugin::new())
            .add_plugins((
                GrassWindPlugin::default(),
                GrassFieldPlugin,
                GrassWindInspectorPlugin::default(),
            ))
            .add_systems(Startup, setup);
    }
}

/// The camera, the sun, a ground, the wind, a small field and one CPU blade.
pub fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    commands.spawn((
        Name::new("camera"),
        Camera3d::default(),
        Transform::from_xyz(0.0, 6.0, 14.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn((
        Name::new("sun"),
        DirectionalLight::default(),
        Transform::from_xyz(3.0, 6.0, 2.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn((
        Name::new("ground"),
        Mesh3d(meshes.add(Plane3d::default().mesh().size(12.0, 12.0))),
        MeshMaterial3d(materials.add(Color::srgb(0.25, 0.2, 0.12))),
    ));
    commands.spawn((Name::new("meadow wind"), Wind::default()));
    commands.spawn((
        Name::new("meadow"),
        GrassField {
            spec: FieldSpec {
                half_size: Vec2::splat(5.0),
                density: 200.0,
                ..default()
            },
            ..default()
        },
    ));
    // One blade posed on the CPU: edit it in either window, and read its pose in the
    // world inspector.
    commands.spawn((
        Name::new("a blade"),
        Blade::new(0.8, 6),
        Transform::from_xyz(0.0, 0.0, 2.0),
    ));
}
