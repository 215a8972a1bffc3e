//! The panel used as a person uses it, through AccessKit with egui_kittest: controls
//! found by their labels, sliders set and dragged, boxes ticked, buttons pressed, names
//! typed. After each action the test reads the ECS world, not the panel's state.

use std::path::PathBuf;

use bevy::prelude::*;
use bevy_egui::egui;
use bevy_egui::egui::accesskit;
use bevy_grass_wind::RegionShape;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::presets::GrassPreset;
use bevy_grass_wind_inspector::{InspectorState, PickedBlade, PluginTiming, panel_ui, wind_time};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use grass_wind_tests::headless_app;

/// What the harness draws: a headless app and the panel's state.
struct Panel {
    app: App,
    state: InspectorState,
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
fn harness(tag: &str) -> (Harness<'static, Panel>, PathBuf) {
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
fn set_slider(h: &mut Harness<'_, Panel>, label: &str, value: f64) {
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

fn open(h: &mut Harness<'_, Panel>, header: &str) {
    h.get_by_label(header).click();
    h.run();
}

fn undo(h: &mut Harness<'_, Panel>) {
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
}

fn redo(h: &mut Harness<'_, Panel>) {
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    h.run();
}

#[test]
fn wind_sliders_change_the_world_and_undo_and_redo_step_back_and_forth() {
    let (mut h, _) = harness("wind");
    h.run();
    open(&mut h, "global wind 1");
    set_slider(&mut h, "strength", 0.4);
    assert_eq!(wind(&h).strength, 0.4);
    set_slider(&mut h, "steady part", 0.25);
    assert_eq!(wind(&h).mean, 0.25);
    set_slider(&mut h, "wave speed", 7.0);
    assert_eq!(wind(&h).wave_speed, 7.0);
    set_slider(&mut h, "direction (°)", 90.0);
    let d = wind(&h).direction;
    assert!((d - Vec3::Z).length() < 1e-5, "direction {d}");

    // Ctrl+Z undoes one edit at a time, Ctrl+Shift+Z redoes it.
    undo(&mut h);
    assert!((wind(&h).direction - Vec3::X).length() < 1e-5);
    assert_eq!(wind(&h).wave_speed, 7.0);
    undo(&mut h);
    assert_eq!(wind(&h).wave_speed, 0.0);
    redo(&mut h);
    assert_eq!(wind(&h).wave_speed, 7.0);
    // The buttons do the same.
    h.get_by_label("undo").click();
    h.run();
    h.get_by_label("undo").click();
    h.run();
    assert_eq!((wind(&h).mean, wind(&h).wave_speed), (0.0, 0.0));
    h.get_by_label("redo").click();
    h.run();
    assert_eq!(wind(&h).mean, 0.25);
}

#[test]
fn a_slider_dragged_over_many_frames_is_one_undo_step() {
    let (mut h, _) = harness("drag");
    h.run();
    open(&mut h, "global wind 1");
    let rect = h
        .get_by_role_and_label(accesskit::Role::Slider, "strength")
        .rect();
    let (y, from, to) = (
        rect.center().y,
        rect.left() + 2.0,
        rect.left() + rect.width() * 0.3,
    );
    h.hover_at(egui::pos2(from, y));
    h.run();
    h.drag_at(egui::pos2(from, y));
    h.run();
    for k in 1..=10 {
        h.hover_at(egui::pos2(from + (to - from) * k as f32 / 10.0, y));
        h.run();
    }
    let dragged = wind(&h).strength;
    h.drop_at(egui::pos2(to, y));
    h.run();
    assert!(dragged < 0.9, "the drag moved strength to {dragged}");
    assert_eq!(
        h.state().state.history.undo_len(),
        1,
        "one step for the whole drag"
    );
    undo(&mut h);
    assert_eq!(wind(&h).strength, 1.0);
    redo(&mut h);
    assert_eq!(wind(&h).strength, dragged);
}

#[test]
fn layers_and_regions_are_edited_through_the_panel() {
    let (mut h, _) = harness("layers");
    h.run();
    open(&mut h, "global wind 1");
    let layers = wind(&h).noise.layers.len();
    h.get_by_label("add layer").click();
    h.run();
    assert_eq!(wind(&h).noise.layers.len(), layers + 1);
    h.get_all_by_label("remove")
        .next()
        .expect("a remove button")
        .click();
    h.run();
    assert_eq!(wind(&h).noise.layers.len(), layers);
    h.get_by_label("local (a region around the wind)").click();
    h.run();
    assert!(wind(&h).region.is_some(), "made local");
    // The wind is local now, so it is listed under another title.
    open(&mut h, "local wind 1");
    set_slider(&mut h, "radius", 6.0);
    assert!(matches!(
        wind(&h).region.map(|r| r.shape),
        Some(RegionShape::Sphere { radius }) if radius == 6.0
    ));
    h.get_by_label("radial (away from the centre)").click();
    h.run();
    assert!(wind(&h).region.is_some_and(|r| r.radial));
    undo(&mut h);
    assert!(wind(&h).region.is_some_and(|r| !r.radial));
}

#[test]
fn blades_time_and_presets_through_the_panel() {
    let (mut h, dir) = harness("rest");
    h.run();
    // Blades: every blade takes the slider's segments.
    open(&mut h, "Blades");
    set_slider(&mut h, "segments", 5.0);
    let segments = |h: &Harness<'_, Panel>| {
        let world = h.state().app.world();
        world
            .iter_entities()
            .filter_map(|e| e.get::<Blade>().map(|b| b.segments))
            .collect::<Vec<_>>()
    };
    assert_eq!(segments(&h), vec![5; 4]);
    undo(&mut h);
    assert_eq!(segments(&h), vec![8; 4], "undo puts the blades back");

    // Time: pause, step.
    h.get_by_label("paused").click();
    h.run();
    assert!(
        h.state()
            .app
            .world()
            .resource::<Time<Virtual>>()
            .is_paused()
    );
    let t0 = wind_time(h.state().app.world());
    h.get_by_label("step one frame").click();
    h.run();
    let t1 = wind_time(h.state().app.world());
    assert!((t1 - t0 - 1.0 / 60.0).abs() < 1e-9, "{t0} then {t1}");
    undo(&mut h);
    undo(&mut h);
    assert!(
        !h.state()
            .app
            .world()
            .resource::<Time<Virtual>>()
            .is_paused()
    );

    // Presets: load, undo the load, save as with a bad and a good name.
    open(&mut h, "Presets");
    h.get_by_label("load gusty").click();
    h.run();
    let gusty = GrassPreset::load_file(dir.join("gusty.ron")).expect("gusty");
    assert_eq!(wind(&h), gusty.winds[0]);
    undo(&mut h);
    assert_eq!(wind(&h), WindModel::default(), "the load undone");
    let name = h.get_by_role(accesskit::Role::TextInput);
    name.focus();
    h.run();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run();
    h.get_by_role(accesskit::Role::TextInput)
        .type_text("../evil");
    h.run();
    h.get_by_label("save as").click();
    h.run();
    assert!(
        h.query_by_label_contains("cannot save a preset as")
            .is_some(),
        "the refusal is shown"
    );
    assert!(!dir.join("../evil.ron").exists());
    let name = h.get_by_role(accesskit::Role::TextInput);
    name.focus();
    h.run();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run();
    h.get_by_role(accesskit::Role::TextInput).type_text("mine");
    h.run();
    h.get_by_label("save as").click();
    h.run();
    assert!(dir.join("mine.ron").exists(), "saved");
    assert!(h.query_by_label_contains("saved").is_some());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn stats_and_plots_show_what_the_world_holds() {
    let (mut h, _) = harness("stats");
    h.run();
    // Plots are open at start; Stats counts the world's blades.
    assert!(h.query_by_label("Plots").is_some());
    open(&mut h, "Stats");
    assert!(
        h.query_by_label("blades: 4 on the CPU, 0 on the GPU")
            .is_some(),
        "the stats name the world's blades"
    );
    assert!(h.query_by_label("segments: 32").is_some());
}

#[test]
fn typed_nonsense_in_a_layer_is_refused_with_a_message_and_changes_nothing() {
    let (mut h, _) = harness("typed");
    h.run();
    open(&mut h, "global wind 1");
    let before = wind(&h);
    let weight = |h: &Harness<'_, Panel>| {
        let (target_node, target_tree) = h
            .get_all_by_role(accesskit::Role::SpinButton)
            .find(|n| n.value().is_some_and(|v| v.starts_with("0.9")))
            .expect("the first layer's weight")
            .accesskit_node()
            .locate();
        (target_node, target_tree)
    };
    for typed in ["abc", "NaN", "inf", "7"] {
        let (target_node, target_tree) = weight(&h);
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
        h.event(egui::Event::Text(typed.into()));
        h.run();
        h.key_press(egui::Key::Enter);
        h.run();
        assert_eq!(wind(&h), before, "typing {typed:?} changed the wind");
        assert!(
            h.query_by_label_contains(&format!("weight {typed:?} refused"))
                .is_some(),
            "no message for {typed:?}"
        );
    }
}
