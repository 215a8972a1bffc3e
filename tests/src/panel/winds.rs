//! The wind's section through the panel: its sliders, undo and redo, a drag that is one
//! undo step, layers added and removed, and a local region.

use super::*;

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
    h.get_by_label("radial (away from the center)").click();
    h.run();
    assert!(wind(&h).region.is_some_and(|r| r.radial));
    undo(&mut h);
    assert!(wind(&h).region.is_some_and(|r| !r.radial));
}
