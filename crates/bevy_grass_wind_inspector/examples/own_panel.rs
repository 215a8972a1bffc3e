//! The tuning panel drawn inside a game's own egui window: `panel_ui` takes any egui
//! `Ui` and the `World`, so the game decides where it goes. Here it sits in a
//! collapsible section of a "Game" window, below the game's own controls.
//!
//! ```sh
//! cargo run --release --example own_panel
//! ```

use bevy::prelude::*;
use bevy_egui::{EguiContext, EguiPlugin, EguiPrimaryContextPass, PrimaryEguiContext, egui};
use bevy_grass_wind::field::FieldSpec;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind_inspector::{InspectorState, panel_ui};

fn main() {
    App::new()
        .add_plugins((DefaultPlugins, EguiPlugin::default()))
        .add_plugins(OwnPanelExample)
        .run();
}

/// The example's plugins and systems, for an app that has Bevy's renderer and
/// bevy_egui's `EguiPlugin`.
pub struct OwnPanelExample;

impl Plugin for OwnPanelExample {
    fn build(&self, app: &mut App) {
        app.add_plugins(GrassWindPlugin::default())
            // The panel's own state: undo history, typed values, the presets folder.
            .insert_resource(InspectorState::new("assets/presets".into()))
            .init_resource::<Game>()
            .add_systems(Startup, setup)
            .add_systems(EguiPrimaryContextPass, game_window);
    }
}

/// The game's own settings, shown beside the panel.
#[derive(Resource, Default)]
pub struct Game {
    /// Whether the game shows its debug overlay.
    pub debug: bool,
    /// The player's name.
    pub player: String,
}

/// The camera, the sun, the wind and a small field.
pub fn setup(mut commands: Commands) {
    commands.spawn((
        Camera3d::default(),
        Transform::from_xyz(0.0, 5.0, 11.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn((
        DirectionalLight::default(),
        Transform::from_xyz(3.0, 8.0, 4.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn((Name::new("meadow wind"), Wind::default()));
    commands.spawn(GrassField {
        spec: FieldSpec {
            half_size: Vec2::splat(5.0),
            density: 200.0,
            ..default()
        },
        ..default()
    });
}

/// The game's window: its own controls, then the grass panel in a collapsible section.
pub fn game_window(world: &mut World) {
    let ctx = {
        let mut contexts = world.query_filtered::<&mut EguiContext, With<PrimaryEguiContext>>();
        match contexts.iter_mut(world).next() {
            Some(mut context) => context.get_mut().clone(),
            None => return,
        }
    };
    world.resource_scope(|world, mut state: Mut<InspectorState>| {
        egui::Window::new("Game")
            .default_width(400.0)
            .vscroll(true)
            .show(&ctx, |ui| {
                {
                    let mut game = world.resource_mut::<Game>();
                    ui.checkbox(&mut game.debug, "debug overlay");
                    ui.horizontal(|ui| {
                        ui.label("player");
                        ui.text_edit_singleline(&mut game.player);
                    });
                }
                ui.separator();
                egui::CollapsingHeader::new("Grass & wind")
                    .default_open(true)
                    .show(ui, |ui| panel_ui(ui, world, &mut state));
            });
    });
}
