//! One field in each of the shipped styles (`assets/styles/*.style.ron`) in turn: press
//! Space for the next. A style is an asset: edit its file while this runs and the field
//! follows it (with Bevy's `file_watcher` feature).
//!
//! ```sh
//! cargo run --release --example styles
//! ```

use bevy::prelude::*;
use bevy_grass_wind::prelude::*;

/// The shipped styles, in the order Space steps through them.
pub const STYLES: [&str; 12] = [
    "meadow",
    "lawn",
    "wheat",
    "tall_prairie",
    "dry_savanna",
    "wildflowers",
    "clover_lawn",
    "alpine_meadow",
    "reeds",
    "autumn_grass",
    "moss",
    "dune_grass",
];

/// The repository's `assets` folder, where the styles are: the nearest `assets/styles`
/// above the folder this was built in.
pub fn assets() -> String {
    let built_in = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    built_in
        .ancestors()
        .map(|dir| dir.join("assets"))
        .find(|dir| dir.join("styles").is_dir())
        .map_or_else(|| "assets".into(), |dir| dir.display().to_string())
}

fn main() {
    let assets = AssetPlugin {
        file_path: assets(),
        ..default()
    };
    App::new()
        .add_plugins((DefaultPlugins.set(assets), StylesExample))
        .run();
}

/// The example, for an app that has Bevy's renderer and the styles' folder as assets.
pub struct StylesExample;

impl Plugin for StylesExample {
    fn build(&self, app: &mut App) {
        app.add_plugins(GrassWindPlugin::default())
            .insert_resource(ClearColor(Color::srgb(0.55, 0.72, 0.9)))
            .add_systems(Startup, setup)
            .add_systems(Update, next_style);
    }
}

fn style(n: usize) -> String {
    format!("styles/{}.style.ron", STYLES[n % STYLES.len()])
}

fn setup(mut commands: Commands, server: Res<AssetServer>) {
    commands.spawn((
        Camera3d::default(),
        // Ground to the horizon under a sky, fading into the distance fog.
        FieldHorizon::default(),
        Transform::from_xyz(0.0, 2.5, 9.0).looking_at(Vec3::new(0.0, 0.5, 0.0), Vec3::Y),
    ));
    commands.spawn((
        DirectionalLight::default(),
        Transform::from_xyz(4.0, 8.0, 2.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn(Wind::default().with_direction(Vec3::new(1.0, 0.0, 0.4)));
    // The style sets the blades and their look; the field keeps its size.
    commands.spawn((
        GrassField::new(Vec2::splat(16.0)),
        FieldStyleHandle(server.load(style(0))),
        FieldSoil::default(),
    ));
    info!("style: {} (Space for the next)", STYLES[0]);
}

/// Space: the next style, on every field.
fn next_style(
    keys: Res<ButtonInput<KeyCode>>,
    server: Res<AssetServer>,
    mut fields: Query<&mut FieldStyleHandle>,
    mut at: Local<usize>,
) {
    if keys.just_pressed(KeyCode::Space) {
        *at = (*at + 1) % STYLES.len();
        info!("style: {}", STYLES[*at]);
        for mut field in &mut fields {
            field.0 = server.load(style(*at));
        }
    }
}
