//! The panel used as a person uses it, through AccessKit with egui_kittest: controls
//! found by their labels, sliders set and dragged, boxes ticked, buttons pressed, names
//! typed. After each action the test reads the ECS world, not the panel's state.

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
        h.query_by_label("blades: 4 on the CPU, 0 GPU draws in 0 chunks")
            .is_some(),
        "the stats name the world's blades"
    );
    assert!(h.query_by_label("segments: 32").is_some());
    // The Plots draw ω(t) and each of the wind's layers, as their legend names them,
    // with the weight and step the wind has; a changed layer shows its new values.
    let legend = |h: &Harness<'_, Panel>, label: &str| h.query_by_label(label).is_some();
    assert!(legend(&h, "ω(t)"), "the ω(t) line");
    let layers = wind(&h).noise.layers;
    assert_eq!(layers.len(), 2, "the seed's two layers");
    for (i, layer) in layers.iter().enumerate() {
        let label = format!("layer {i}: {:.2}·F(t, {:.2})", layer.weight(), layer.step());
        assert!(legend(&h, &label), "the plot of {label}");
    }
    {
        let world = h.state_mut().app.world_mut();
        let mut winds = world.query::<&mut Wind>();
        let mut w = winds.single_mut(world).expect("one wind");
        w.noise.layers[1] = NoiseLayer::new(0.35, 0.6).expect("a layer");
    }
    h.run();
    assert!(
        legend(&h, "layer 1: 0.35·F(t, 0.60)"),
        "the changed layer plotted"
    );
    let old = format!(
        "layer 1: {:.2}·F(t, {:.2})",
        layers[1].weight(),
        layers[1].step()
    );
    assert!(!legend(&h, &old), "{old} is no longer plotted");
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

/// Types nonsense (text, NaN, ∞, out of range, nothing) into each slider box of
/// `labels` and checks it is refused with a message and changes nothing.
fn refused_everywhere(h: &mut Harness<'_, Panel>, labels: &[&str]) {
    for &label in labels {
        for typed in ["abc", "NaN", "inf", "-1e9", "1e9", ""] {
            let before = world_state(h);
            type_into(h, |h| slider_box(h, label), typed);
            assert_eq!(world_state(h), before, "typing {typed:?} into {label:?}");
            assert!(
                h.query_by_label_contains(&format!("{label} {typed:?} refused"))
                    .is_some(),
                "no message for {typed:?} in {label:?}"
            );
        }
    }
}

/// Sets the Blades section to every blade, with the curve S^p.
fn every_blade_on_power_curve(h: &mut Harness<'_, Panel>) {
    for label in ["every blade", "influence", "S^p"] {
        h.get_by_label(label).click();
        h.run();
    }
}

#[test]
fn typed_nonsense_in_any_box_is_refused_with_a_message_and_changes_nothing() {
    let (mut h, _) = harness("typed");
    h.run();
    open(&mut h, "global wind 1");
    open(&mut h, "Blades");
    let sliders = [
        "strength",
        "steady part",
        "wave speed",
        "direction (°)",
        "height",
        "segments",
        "stiffness",
        "speed",
        "wind time (s)",
    ];
    refused_everywhere(&mut h, &sliders);
    // A count takes whole numbers only.
    let before = world_state(&h);
    type_into(&mut h, |h| slider_box(h, "segments"), "2.5");
    assert_eq!(world_state(&h), before);
    assert!(
        h.query_by_label_contains("must be a whole number from 1 to 32")
            .is_some()
    );
    // The message can be dismissed, and a good value is taken.
    h.get_by_label("ok").click();
    h.run();
    assert!(h.query_by_label_contains("refused").is_none());
    type_into(&mut h, |h| slider_box(h, "strength"), "0.5");
    assert_eq!(wind(&h).strength, 0.5);
    // egui writes negative numbers with a minus sign (−); typed back, it is a minus.
    type_into(&mut h, |h| slider_box(h, "steady part"), "−0.25");
    assert_eq!(wind(&h).mean, -0.25);
    type_into(&mut h, |h| slider_box(h, "segments"), "12");
    assert!(world_state(&h).1.iter().all(|b| b.segments == 12));
    assert!(h.query_by_label_contains("refused").is_none());

    // A layer's weight and step, typed: the boxes of the first layer's row, the
    // first number boxes that are not a slider's.
    let layer_box = |h: &Harness<'_, Panel>, column: usize| {
        let rails: Vec<egui::Rect> = h
            .get_all_by_role(accesskit::Role::Slider)
            .map(|n| n.rect())
            .collect();
        h.get_all_by_role(accesskit::Role::SpinButton)
            .filter(|n| {
                let r = n.rect();
                !rails
                    .iter()
                    .any(|rail| (r.center().y - rail.center().y).abs() < 4.0)
            })
            .nth(column)
            .expect("the first layer's boxes")
            .accesskit_node()
            .locate()
    };
    let layer = wind(&h).noise.layers[0];
    for typed in ["abc", "NaN", "inf", "7"] {
        let before = world_state(&h);
        type_into(&mut h, |h| layer_box(h, 0), typed);
        assert_eq!(world_state(&h), before, "typing {typed:?} as a weight");
        assert!(
            h.query_by_label_contains(&format!("weight {typed:?} refused"))
                .is_some(),
            "no message for {typed:?}"
        );
    }
    type_into(&mut h, |h| layer_box(h, 0), "0.5");
    assert_eq!(wind(&h).noise.layers[0].weight(), 0.5);
    type_into(&mut h, |h| layer_box(h, 1), "0");
    assert_eq!(
        wind(&h).noise.layers[0].step(),
        layer.step(),
        "a step of 0 refused"
    );
    type_into(&mut h, |h| layer_box(h, 1), "0.7");
    assert_eq!(wind(&h).noise.layers[0].step(), 0.7);

    // The boxes only a local wind or a curve with an exponent shows: a sphere's radius
    // and falloff, a box's half sizes, the curve's p.
    h.get_by_label("local (a region around the wind)").click();
    h.run();
    open(&mut h, "local wind 1");
    refused_everywhere(&mut h, &["radius", "falloff"]);
    h.get_by_label("box").click();
    h.run();
    refused_everywhere(&mut h, &["half x", "half y", "half z"]);
    every_blade_on_power_curve(&mut h);
    refused_everywhere(&mut h, &["p"]);
}

#[test]
fn time_speed_and_scrub_through_the_panel() {
    let (mut h, _) = harness("time");
    h.run();
    set_slider(&mut h, "speed", 2.0);
    assert_eq!(world_state(&h).3, 2.0);
    set_slider(&mut h, "wind time (s)", 12.5);
    assert!((wind_time(h.state().app.world()) - 12.5).abs() < 1e-9);
    undo(&mut h);
    assert!(
        wind_time(h.state().app.world()).abs() < 1e-9,
        "the scrub undone"
    );
    undo(&mut h);
    assert_eq!(world_state(&h).3, 1.0, "the speed undone");
}

#[test]
fn one_blade_a_box_region_and_the_influence_curve_through_the_panel() {
    let (mut h, _) = harness("one");
    h.run();
    // One blade: the picked one.
    let blades: Vec<Entity> = {
        let world = h.state().app.world();
        world
            .iter_entities()
            .filter(|e| e.contains::<Blade>())
            .map(|e| e.id())
            .collect()
    };
    h.state_mut()
        .app
        .world_mut()
        .resource_mut::<PickedBlade>()
        .0 = Some(blades[2]);
    open(&mut h, "Blades");
    h.get_by_label("picked blade").click();
    h.run();
    set_slider(&mut h, "height", 2.0);
    let heights: Vec<f32> = blades
        .iter()
        .map(|&e| {
            h.state()
                .app
                .world()
                .get::<Blade>(e)
                .expect("a blade")
                .height
        })
        .collect();
    assert_eq!(heights, vec![1.0, 1.0, 2.0, 1.0]);
    // The influence curve, for every blade.
    every_blade_on_power_curve(&mut h);
    set_slider(&mut h, "p", 3.0);
    assert!(
        world_state(&h)
            .1
            .iter()
            .all(|b| b.influence == Influence::Power(3.0)),
        "{:?}",
        world_state(&h).1
    );

    // A box region, its sizes and falloff.
    open(&mut h, "global wind 1");
    h.get_by_label("local (a region around the wind)").click();
    h.run();
    open(&mut h, "local wind 1");
    h.get_by_label("box").click();
    h.run();
    set_slider(&mut h, "half x", 4.0);
    set_slider(&mut h, "half y", 5.0);
    set_slider(&mut h, "half z", 6.0);
    set_slider(&mut h, "falloff", 2.5);
    let region = wind(&h).region.expect("a local wind");
    assert_eq!(
        region.shape,
        RegionShape::Box {
            half_extents: Vec3::new(4.0, 5.0, 6.0)
        }
    );
    assert_eq!(region.falloff, 2.5);
    undo(&mut h);
    assert_eq!(wind(&h).region.expect("local").falloff, 1.0);
}

#[test]
fn revert_goes_back_to_before_the_last_load() {
    let (mut h, dir) = harness("revert");
    h.run();
    open(&mut h, "Presets");
    h.get_by_label("revert").click();
    h.run();
    assert!(h.query_by_label("nothing to revert").is_some());
    open(&mut h, "global wind 1");
    set_slider(&mut h, "strength", 0.7);
    let mine = wind(&h);
    h.get_by_label("load gusty").click();
    h.run();
    let gusty = GrassPreset::load_file(dir.join("gusty.ron")).expect("gusty");
    assert_eq!(wind(&h), gusty.winds[0]);
    h.get_by_label("revert").click();
    h.run();
    assert_eq!(wind(&h), mine, "reverted to the wind before the load");
    assert!(
        h.query_by_label("reverted to the settings before the last load")
            .is_some()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
