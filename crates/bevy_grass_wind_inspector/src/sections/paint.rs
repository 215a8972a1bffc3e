//! The Paint tool: with it on, pressing and dragging on the ground clears, mows or
//! restores a field's grass under a brush of the chosen size, as lasting edits
//! ([`GrassEdit`]); a stroke is one step of undo.

use bevy::prelude::*;
use bevy_egui::egui;
use bevy_grass_wind::field::{FieldLayout, GrassField, apply_edit};

use crate::paint_tool::{PaintAction, PaintCursor};
use crate::state::InspectorState;

/// The section: the tool's switch, brush and action.
pub(crate) fn show(ui: &mut egui::Ui, state: &mut InspectorState) {
    let tool = &mut state.paint;
    ui.checkbox(&mut tool.on, "paint on the ground")
        .on_hover_text("Press and drag on the ground to edit the grass under the brush.");
    ui.add(egui::Slider::new(&mut tool.radius, 0.1..=10.0).text("brush radius"));
    ui.add(egui::Slider::new(&mut tool.falloff, 0.0..=10.0).text("brush falloff"));
    ui.horizontal(|ui| {
        ui.radio_value(&mut tool.action, PaintAction::Clear, "clear");
        ui.radio_value(&mut tool.action, PaintAction::Mow, "mow");
        ui.radio_value(&mut tool.action, PaintAction::Restore, "restore");
    });
    if tool.action == PaintAction::Mow {
        ui.add(egui::Slider::new(&mut tool.keep, 0.0..=0.99).text("mow keeps"));
    }
}

/// One frame of painting: where the cursor presses the ground with the tool on, the
/// field whose rectangle holds the point is edited there, now, so the frame's undo step
/// holds it (ground under no field is left alone). A refused edit is said in the panel's
/// status.
pub(crate) fn paint(world: &mut World, state: &mut InspectorState) {
    let tool = state.paint;
    let Some(PaintCursor {
        ground: Some(at),
        pressed: true,
    }) = world.get_resource::<PaintCursor>().copied()
    else {
        return;
    };
    if !tool.on {
        return;
    }
    let mut q = world.query::<(Entity, &GrassField, &GlobalTransform, Option<&FieldLayout>)>();
    let fields: Vec<(Entity, bool)> = q
        .iter(world)
        .map(|(e, f, t, layout)| {
            // In the field's own frame, once it is built (a turned field's rectangle
            // turns with it).
            let d = match layout {
                Some(layout) => layout.to_local(at).xz().abs(),
                None => (Vec2::new(at.x, at.z) - t.translation().xz()).abs(),
            };
            (e, d.cmple(f.spec.half_size).all())
        })
        .collect();
    let Some(field) = fields.iter().find(|(_, under)| *under).map(|(e, _)| *e) else {
        return;
    };
    if let Err(why) = apply_edit(world, &tool.edit(field, at)) {
        state.status = Some(why.to_string());
    }
}
