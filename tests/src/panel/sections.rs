//! The panel's other sections: blades (every one or the picked one, the influence
//! curve), a box region, time, presets (load, save, revert), stats and plots.

use super::*;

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
            half_size: Vec3::new(4.0, 5.0, 6.0)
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
