//! The panel used as a person uses it, through AccessKit with egui_kittest: controls
//! found by their labels, sliders set and dragged, boxes ticked, buttons pressed, names
//! typed. After each action the test reads the ECS world, not the panel's state.

mod paint;
mod sections;
mod typed;
mod winds;

use std::path::PathBuf;

use crate::common::headless_app;
use bevy::prelude::*;
use bevy_egui::egui;
use bevy_egui::egui::accesskit;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::presets::GrassPreset;
use bevy_grass_wind::{Influence, RegionShape};
use bevy_grass_wind_inspector::{InspectorState, PickedBlade, PluginTiming, panel_ui, wind_time};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};

/// What the harness draws: a headless app and the panel's state.
pub(crate) struct Panel {
    pub(crate) app: App,
    pub(crate) state: InspectorState,
}

fn presets_copy(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("grass-wind-panel-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temp dir");
    let shipped = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/presets");
    for name in ["calm", "gusty"] {
        std::fs::copy(
            shipped.join(format!("{name}.ron")),
            dir.join(format!("{name}.ron")),
        )
        .expect("copy");
    }
    dir
}

/// A headless app with one global wind and a few blades, and the panel over it.
pub(crate) fn harness(tag: &str) -> (Harness<'static, Panel>, PathBuf) {
    let mut app = headless_app(1.0 / 60.0, GrassWindPlugin::default());
    app.init_resource::<PickedBlade>()
        .init_resource::<PluginTiming>();
    app.world_mut().spawn(Wind::default());
    for i in 0..4 {
        app.world_mut()
            .spawn((Blade::new(1.0, 8), Transform::from_xyz(i as f32, 0.0, 0.0)));
    }
    app.update();
    let dir = presets_copy(tag);
    let state = InspectorState::new(dir.clone());
    let harness = Harness::builder()
        .with_size(egui::vec2(520.0, 2400.0))
        .build_ui_state(
            |ui, panel: &mut Panel| {
                panel_ui(ui, panel.app.world_mut(), &mut panel.state);
            },
            Panel { app, state },
        );
    (harness, dir)
}

fn wind(h: &Harness<'_, Panel>) -> WindModel {
    let world = h.state().app.world();
    world
        .iter_entities()
        .find_map(|e| e.get::<Wind>().map(|w| w.0.clone()))
        .expect("a wind")
}

/// Sets a slider (found by its label) to `value` as assistive technology does.
pub(crate) fn set_slider(h: &mut Harness<'_, Panel>, label: &str, value: f64) {
    let (target_node, target_tree) = h
        .get_by_role_and_label(accesskit::Role::Slider, label)
        .accesskit_node()
        .locate();
    h.event(egui::Event::AccessKitActionRequest(
        accesskit::ActionRequest {
            target_node,
            target_tree,
            action: accesskit::Action::SetValue,
            data: Some(accesskit::ActionData::NumericValue(value)),
        },
    ));
    h.run();
}

pub(crate) fn open(h: &mut Harness<'_, Panel>, header: &str) {
    h.get_by_label(header).click();
    h.run();
}

pub(crate) fn undo(h: &mut Harness<'_, Panel>) {
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
}

pub(crate) fn redo(h: &mut Harness<'_, Panel>) {
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    h.run();
}

/// What the panel can change in the world: the winds, the blades, the virtual clock's
/// pause and speed, and the wind's time.
fn world_state(h: &Harness<'_, Panel>) -> (Vec<WindModel>, Vec<Blade>, bool, f64, f64) {
    let world = h.state().app.world();
    let winds = world
        .iter_entities()
        .filter_map(|e| e.get::<Wind>().map(|w| w.0.clone()))
        .collect();
    let blades = world
        .iter_entities()
        .filter_map(|e| e.get::<Blade>().cloned())
        .collect();
    let time = world.resource::<Time<Virtual>>();
    (
        winds,
        blades,
        time.is_paused(),
        time.relative_speed_f64(),
        wind_time(world),
    )
}

/// An egui box found in a harness, as AccessKit names it.
pub(crate) type BoxId = (accesskit::NodeId, accesskit::TreeId);

/// The number box on the row of `beside` (a slider's rail, a field's name), to its
/// right; `what` names it if there is none.
pub(crate) fn box_beside<S>(h: &Harness<'_, S>, beside: egui::Rect, what: &str) -> BoxId {
    h.get_all_by_role(accesskit::Role::SpinButton)
        .find(|n| {
            let r = n.rect();
            r.left() >= beside.right() - 1.0 && (r.center().y - beside.center().y).abs() < 4.0
        })
        .unwrap_or_else(|| panic!("no value box beside {what:?}"))
        .accesskit_node()
        .locate()
}

/// The value box beside the slider labelled `label`.
pub(crate) fn slider_box(h: &Harness<'_, Panel>, label: &str) -> BoxId {
    let rail = h
        .get_by_role_and_label(accesskit::Role::Slider, label)
        .rect();
    box_beside(h, rail, label)
}

/// Types `text` into the box `find` finds, as a person does: focus it, select all,
/// delete, type, press Enter.
pub(crate) fn type_into<S>(
    h: &mut Harness<'_, S>,
    find: impl Fn(&Harness<'_, S>) -> BoxId,
    text: &str,
) {
    let (target_node, target_tree) = find(h);
    h.event(egui::Event::AccessKitActionRequest(
        accesskit::ActionRequest {
            target_node,
            target_tree,
            action: accesskit::Action::Focus,
            data: None,
        },
    ));
    h.run();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run();
    h.key_press(egui::Key::Backspace);
    h.run();
    h.event(egui::Event::Text(text.into()));
    h.run();
    h.key_press(egui::Key::Enter);
    h.run();
}

/// Sets the Blades section to every blade, with the curve S^p.
fn every_blade_on_power_curve(h: &mut Harness<'_, Panel>) {
    for label in ["every blade", "influence", "S^p"] {
        h.get_by_label(label).click();
        h.run();
    }
}
