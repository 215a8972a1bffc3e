//! The Paint tool driven as a person would: switched on and its brush set through the
//! panel, then a stroke pressed and dragged on the ground (the cursor the panel's plugin
//! keeps from the window, set here as it would be) clears the field's grass under the
//! brush, as one step: undo puts every blade back, redo clears them again.

use super::*;
use bevy_grass_wind::field::{FieldLayout, GrassField, GrassFieldEdits};
use bevy_grass_wind::grass_wind::scatter::FieldSpec;
use bevy_grass_wind_inspector::PaintCursor;

/// A field 8 × 8 at the origin, built, under the panel.
fn paint_harness() -> Harness<'static, Panel> {
    let mut app = crate::field::windless_app(1.0, ());
    app.init_resource::<PickedBlade>()
        .init_resource::<PluginTiming>();
    app.world_mut().spawn(Wind::default());
    app.world_mut().spawn(GrassField {
        spec: FieldSpec {
            half_size: Vec2::splat(4.0),
            density: 40.0,
            chunk_size: 4.0,
            ..FieldSpec::default()
        },
        ..GrassField::default()
    });
    app.update();
    let state = InspectorState::new(std::env::temp_dir().join("grass-wind-paint-presets"));
    Harness::builder()
        .with_size(egui::vec2(520.0, 2400.0))
        .build_ui_state(
            |ui, panel: &mut Panel| {
                panel_ui(ui, panel.app.world_mut(), &mut panel.state);
            },
            Panel { app, state },
        )
}

/// The field's standing blades' roots, once the plugin has run.
fn roots(h: &mut Harness<'_, Panel>) -> Vec<Vec3> {
    let app = &mut h.state_mut().app;
    app.update();
    let world = app.world_mut();
    let mut q = world.query::<&FieldLayout>();
    let layout = q.single(world).expect("one field");
    layout.blades().into_iter().map(|(_, b)| b.root).collect()
}

fn set_cursor(h: &mut Harness<'_, Panel>, ground: Vec3, pressed: bool) {
    *h.state_mut().app.world_mut().resource_mut::<PaintCursor>() = PaintCursor {
        ground: Some(ground),
        pressed,
    };
    h.run();
}

/// A root's distance from the stroke, the segment from (−2, 0) to (2, 0).
fn from_stroke(root: Vec3) -> f32 {
    Vec2::new(root.x - root.x.clamp(-2.0, 2.0), root.z).length()
}

#[test]
fn a_paint_stroke_clears_the_grass_under_it_as_one_undo_step() {
    let mut h = paint_harness();
    let all = roots(&mut h);
    open(&mut h, "Paint");
    h.get_by_label("paint on the ground").click();
    h.run();
    set_slider(&mut h, "brush radius", 1.5);
    set_slider(&mut h, "brush falloff", 0.0);
    assert_eq!(h.state().state.history.undo_len(), 0, "no edit yet");
    // Pressed at (−2, 0), dragged to (2, 0), released.
    for i in 0..=8 {
        set_cursor(&mut h, Vec3::new(-2.0 + 0.5 * i as f32, 0.0, 0.0), true);
    }
    set_cursor(&mut h, Vec3::new(2.0, 0.0, 0.0), false);
    assert_eq!(
        h.state().state.history.undo_len(),
        1,
        "the stroke is one step"
    );
    let painted = roots(&mut h);
    // A root's cell is cleared when the cell's center is under one of the dabs, 0.5
    // apart: surely so within 1.3 of the stroke (half a cell's diagonal, and the dabs'
    // spacing, short of 1.5), surely not past 1.5 and half a diagonal.
    let margin = 0.25 * std::f32::consts::FRAC_1_SQRT_2;
    let near = |r: &&Vec3| from_stroke(**r) < 1.3;
    let far = |r: &&Vec3| from_stroke(**r) > 1.5 + margin;
    assert!(all.iter().filter(near).count() > 200);
    assert_eq!(
        painted.iter().filter(near).count(),
        0,
        "cleared under the stroke"
    );
    assert_eq!(
        painted.iter().filter(far).count(),
        all.iter().filter(far).count(),
        "untouched beyond it"
    );
    undo(&mut h);
    assert_eq!(roots(&mut h), all, "undone: every blade back");
    let world = h.state_mut().app.world_mut();
    let mut q = world.query::<&GrassFieldEdits>();
    assert!(q.single(world).expect("edits").is_empty());
    redo(&mut h);
    assert_eq!(roots(&mut h), painted, "redone");
}
