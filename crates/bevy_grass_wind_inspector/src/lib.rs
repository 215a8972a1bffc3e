//! An egui panel to tune grass and wind while the game runs: every [`Wind`](bevy_grass_wind::Wind), the
//! blades, time, plots of ω(t) and the influence curve, stats, and presets.
//!
//! Built on bevy_egui 0.40, so a game that also uses bevy-inspector-egui 0.37 has one
//! egui, not two: add both with one `EguiPlugin` (the sandbox's `beside_world_inspector`
//! example does). The grass components (`Wind`, `Blade`, `GrassField`, …) are
//! `Reflect`, so that world inspector edits them too.
//!
//! ```no_run
//! use bevy::prelude::*;
//! use bevy_egui::EguiPlugin;
//! use bevy_grass_wind::prelude::*;
//! use bevy_grass_wind_inspector::GrassWindInspectorPlugin;
//!
//! App::new()
//!     .add_plugins((DefaultPlugins, EguiPlugin::default()))
//!     .add_plugins((GrassWindPlugin::default(), GrassWindInspectorPlugin::default()))
//!     .run();
//! ```
//!
//! | section | what it changes |
//! |---|---|
//! | Wind | each wind's direction, strength, steady part, wave speed, layers (add, remove), and a local wind's region, size, falloff and radial flag |
//! | Blades | height, segments, influence curve and p, stiffness: for every blade, the picked blade's field, or the picked blade (click a blade in the scene) |
//! | Time | pause, speed, a slider that scrubs the wind's time, one step |
//! | Plots | ω(t) over the last seconds with each layer's term, Influence(S), the picked blade in its bending plane |
//! | Field | a GPU field's style, picked from the styles folder's files, and its look tuned: twist, clumps, flowers, seed heads, colour patches, dryness, light |
//! | Trample | the trample map's cell size, recovery, flatten and regrowth, a plot of R(Δ), the cells in use, clear |
//! | Stats | blades, segments, the plugin's time per tick, segments per second, frame time |
//! | Presets | the files of the presets folder: load, save as, revert; copy the winds and blade settings as Rust ([`rust_code`]) or as preset RON ([`ron_text`]) |
//!
//! Every control says, on hover, what its value means in the model, its unit and its
//! range. A value typed into a control's box is taken on Enter, and only when it is a
//! number in that range; text, NaN, ∞ or a value out of range is refused with a message
//! at the top of the panel, and nothing changes.
//!
//! Everything applies to the running world at once. The panel is this crate's root; the
//! actions behind the controls are in one module and each section in its own. The
//! functions behind the controls
//! ([`apply_blade_settings`], [`set_direction_degrees`], [`scrub_to`], [`step_time`],
//! [`load_preset`], [`save_preset`], [`apply_field_style`]) are public, so they can be tested or scripted
//! without a panel.

use std::path::PathBuf;

use bevy::prelude::*;
use bevy::window::PrimaryWindow;
use bevy_egui::{EguiContext, EguiPlugin, EguiPrimaryContextPass, PrimaryEguiContext, egui};
use bevy_grass_wind::{Blade, GrassWindSchedule, GrassWindSystems};

mod actions;
mod paint_tool;
mod sections;
mod state;
mod typed;
mod undo;

pub use paint_tool::{PaintAction, PaintCursor, PaintTool};
pub use state::{InspectorState, PickedBlade, PluginTiming};
use state::{start_timing, stop_timing};
pub use undo::{MAX_UNDO, Snapshot, UndoHistory};

pub use actions::{
    BladeTarget, STYLES_SOURCE, apply_blade_settings, apply_field_style, direction_degrees,
    load_preset, preset_files, ron_text, rust_code, save_preset, scrub_to, set_direction_degrees,
    step_time, style_files, wind_time,
};

/// Adds the panel. Needs bevy_egui's `EguiPlugin` and [`bevy_grass_wind::GrassWindPlugin`].
#[derive(Debug, Clone)]
pub struct GrassWindInspectorPlugin {
    /// The folder whose `.ron` files the Presets section lists (and where it saves).
    pub presets_dir: PathBuf,
}

impl Default for GrassWindInspectorPlugin {
    fn default() -> Self {
        Self {
            presets_dir: PathBuf::from("assets/presets"),
        }
    }
}

impl Plugin for GrassWindInspectorPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(InspectorState::new(self.presets_dir.clone()))
            .init_resource::<PickedBlade>()
            .init_resource::<PluginTiming>()
            .init_resource::<PaintCursor>()
            .add_systems(Update, (pick_blade, track_paint_cursor))
            .add_systems(EguiPrimaryContextPass, panel);
    }

    fn finish(&self, app: &mut App) {
        check_plugins(app);
        // Timed around the grass systems, in the schedule they run in.
        let schedule = GrassWindSchedule::of(app);
        app.add_systems(schedule, start_timing.before(GrassWindSystems::Winds))
            .add_systems(schedule, stop_timing.after(GrassWindSystems::Attachments));
    }
}

/// Fails at start-up, saying what to add, when a plugin the panel needs is missing.
fn check_plugins(app: &App) {
    if !app.is_plugin_added::<EguiPlugin>() {
        panic!(
            "GrassWindInspectorPlugin needs bevy_egui's EguiPlugin: add `app.add_plugins(bevy_egui::EguiPlugin::default())`"
        );
    }
    if !app.is_plugin_added::<bevy_grass_wind::GrassWindPlugin>() {
        panic!(
            "GrassWindInspectorPlugin needs GrassWindPlugin: add `app.add_plugins(bevy_grass_wind::GrassWindPlugin::default())`"
        );
    }
}

/// Picks the blade whose root is nearest to where a left click hits the ground
/// (within half a unit), unless egui has the pointer.
fn pick_blade(
    buttons: Res<ButtonInput<MouseButton>>,
    windows: Query<&Window, With<PrimaryWindow>>,
    cameras: Query<(&Camera, &GlobalTransform)>,
    mut egui: Query<&mut EguiContext, With<PrimaryEguiContext>>,
    blades: Query<(Entity, &GlobalTransform), With<Blade>>,
    mut picked: ResMut<PickedBlade>,
) {
    if !buttons.just_pressed(MouseButton::Left) {
        return;
    }
    if egui
        .iter_mut()
        .any(|mut c| c.get_mut().egui_wants_pointer_input())
    {
        return;
    }
    let Some(cursor) = windows.iter().find_map(Window::cursor_position) else {
        return;
    };
    // The frontmost camera under the cursor (a minimap's, over the main view).
    let Some(ray) = cameras
        .iter()
        .filter(|(camera, _)| {
            camera.is_active
                && camera
                    .logical_viewport_rect()
                    .is_some_and(|r| r.contains(cursor))
        })
        .max_by_key(|(camera, _)| camera.order)
        .and_then(|(camera, transform)| camera.viewport_to_world(transform, cursor).ok())
    else {
        return;
    };
    let Some(distance) = ray.intersect_plane(Vec3::ZERO, InfinitePlane3d::new(Vec3::Y)) else {
        return;
    };
    let hit = ray.get_point(distance);
    picked.0 = blades
        .iter()
        .map(|(e, t)| (e, t.translation().distance_squared(hit)))
        .filter(|&(_, d)| d < 0.25)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(e, _)| e);
}

/// Keeps [`PaintCursor`]: the ground point under the cursor (the frontmost camera's ray
/// meeting the plane y = 0), pressed while the left button is held and egui does not
/// have the pointer.
fn track_paint_cursor(
    buttons: Res<ButtonInput<MouseButton>>,
    windows: Query<&Window, With<PrimaryWindow>>,
    cameras: Query<(&Camera, &GlobalTransform)>,
    mut egui: Query<&mut EguiContext, With<PrimaryEguiContext>>,
    mut cursor: ResMut<PaintCursor>,
) {
    let egui_has_it = egui
        .iter_mut()
        .any(|mut c| c.get_mut().egui_wants_pointer_input());
    let ground = windows
        .iter()
        .find_map(Window::cursor_position)
        .and_then(|at| {
            let (camera, transform) = cameras
                .iter()
                .filter(|(camera, _)| {
                    camera.is_active
                        && camera
                            .logical_viewport_rect()
                            .is_some_and(|r| r.contains(at))
                })
                .max_by_key(|(camera, _)| camera.order)?;
            let ray = camera.viewport_to_world(transform, at).ok()?;
            let distance = ray.intersect_plane(Vec3::ZERO, InfinitePlane3d::new(Vec3::Y))?;
            Some(ray.get_point(distance))
        });
    let now = PaintCursor {
        ground,
        pressed: ground.is_some() && buttons.pressed(MouseButton::Left) && !egui_has_it,
    };
    if *cursor != now {
        *cursor = now;
    }
}

fn panel(world: &mut World) {
    let ctx = {
        let mut q = world.query_filtered::<&mut EguiContext, With<PrimaryEguiContext>>();
        match q.iter_mut(world).next() {
            Some(mut c) => c.get_mut().clone(),
            None => return,
        }
    };
    if !world.contains_resource::<InspectorState>() {
        return;
    }
    world.resource_scope(|world, mut state: Mut<InspectorState>| {
        show_panel(&ctx, world, &mut state);
    });
}

/// The panel's window and its sections.
fn show_panel(ctx: &egui::Context, world: &mut World, state: &mut InspectorState) {
    egui::Window::new("Grass & wind")
        .default_width(380.0)
        .default_pos([10.0, 60.0])
        .vscroll(true)
        .show(ctx, |ui| panel_ui(ui, world, state));
}

/// The panel's contents in `ui`: undo and redo, then every section, reading and writing
/// `world`. The plugin draws it in a window each frame; a test or a game's own window
/// can draw it anywhere.
///
/// Every edit made here is one step of [`InspectorState::history`]: **undo** and
/// **redo** (or Ctrl+Z and Ctrl+Shift+Z) go back and forth, a slider drag being one
/// step.
///
/// Drawn without [`GrassWindInspectorPlugin`], it adds the resources it reads
/// ([`PickedBlade`], [`PluginTiming`]) when they are missing; the Stats section then
/// shows no plugin time.
pub fn panel_ui(ui: &mut egui::Ui, world: &mut World, state: &mut InspectorState) {
    world.init_resource::<PickedBlade>();
    world.init_resource::<PluginTiming>();
    world.init_resource::<PaintCursor>();
    let (undo_key, redo_key) = ui.ctx().input_mut(|i| {
        let shift = egui::Modifiers::COMMAND | egui::Modifiers::SHIFT;
        let redo = i.consume_shortcut(&egui::KeyboardShortcut::new(shift, egui::Key::Z));
        let undo = i.consume_shortcut(&egui::KeyboardShortcut::new(
            egui::Modifiers::COMMAND,
            egui::Key::Z,
        ));
        (undo, redo)
    });
    let history = &mut state.history;
    let panel_blade = &mut state.blade;
    ui.horizontal(|ui| {
        let undo = ui
            .add_enabled(history.undo_len() > 0, egui::Button::new("undo"))
            .on_hover_text("Undo the last edit made in this panel (Ctrl+Z).")
            .clicked();
        let redo = ui
            .add_enabled(history.redo_len() > 0, egui::Button::new("redo"))
            .on_hover_text("Redo the last edit undone (Ctrl+Shift+Z).")
            .clicked();
        if undo || undo_key {
            history.undo(world, panel_blade);
        }
        if redo || redo_key {
            history.redo(world, panel_blade);
        }
    });
    // A typed value the last frame refused, said here, above the sections.
    typed::show_refusal(ui);
    let before = Snapshot::take(world, &state.blade);
    egui::CollapsingHeader::new("Wind")
        .default_open(true)
        .show(ui, |ui| sections::wind::show(ui, world));
    egui::CollapsingHeader::new("Blades").show(ui, |ui| sections::blades::show(ui, world, state));
    egui::CollapsingHeader::new("Time")
        .default_open(true)
        .show(ui, |ui| sections::time::show(ui, world));
    egui::CollapsingHeader::new("Plots")
        .default_open(true)
        .show(ui, |ui| sections::plots::show(ui, world, state));
    egui::CollapsingHeader::new("Field").show(ui, |ui| sections::field::show(ui, world, state));
    egui::CollapsingHeader::new("Trample").show(ui, |ui| sections::trample::show(ui, world));
    egui::CollapsingHeader::new("Paint").show(ui, |ui| sections::paint::show(ui, state));
    // The ground pressed with the Paint tool on: edited now, in this step.
    sections::paint::paint(world, state);
    egui::CollapsingHeader::new("Stats").show(ui, |ui| sections::stats::show(ui, world));
    egui::CollapsingHeader::new("Presets").show(ui, |ui| sections::presets::show(ui, world, state));
    let after = Snapshot::take(world, &state.blade);
    // A stroke on the ground is one step, as a slider's drag is.
    let pointer_down = ui.ctx().input(|i| i.pointer.any_down())
        || world
            .get_resource::<PaintCursor>()
            .is_some_and(|c| c.pressed);
    state.history.record(before, &after, pointer_down);
}
