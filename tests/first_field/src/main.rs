use bevy::prelude::*;
use bevy_grass_wind::prelude::*;

fn main() {
    App::new()
        // With Bevy's renderer in the app, GrassWindPlugin adds the fields' plugin.
        .add_plugins((DefaultPlugins, GrassWindPlugin::default()))
        .add_systems(Startup, setup)
        .run();
}

fn setup(mut commands: Commands) {
    commands.spawn((
        Camera3d::default(),
        Transform::from_xyz(0.0, 4.0, 12.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    // A sun from above, to one side: without a Transform it shines along -Z, edge-on to
    // the ground.
    commands.spawn((
        DirectionalLight::default(),
        Transform::from_xyz(4.0, 8.0, 2.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn(Wind::default()); // the model's wind, exactly
    commands.spawn((GrassField::new(Vec2::splat(20.0)), FieldSoil::default()));
}
