//! The Blades section: height, segments, influence and stiffness, for every blade, the
//! picked blade's patch, or the picked blade.

use bevy::prelude::*;
use bevy_egui::egui;
use bevy_grass_wind::Influence;

use crate::actions::{BladeTarget, apply_blade_settings};
use crate::state::{InspectorState, PickedBlade};
use crate::typed;

pub(crate) fn show(ui: &mut egui::Ui, world: &mut World, state: &mut InspectorState) {
    let picked = world.resource::<PickedBlade>().0;
    ui.horizontal(|ui| {
        ui.radio_value(&mut state.target, BladeTarget::All, "every blade")
            .on_hover_text("The values below go to every Blade in the world.");
        ui.radio_value(&mut state.target, BladeTarget::FieldPatch, "picked patch")
            .on_hover_text("The values below go to the blades of the picked blade's patch.");
        ui.radio_value(&mut state.target, BladeTarget::Picked, "picked blade")
            .on_hover_text("The values below go to the picked blade only.");
    });
    match picked {
        Some(e) => ui.label(format!(
            "picked: {e} (click a blade's root to pick another)"
        )),
        None => ui.label("click a blade's root in the scene to pick it"),
    };
    let before = state.blade.clone();
    ui.add(typed::slider(
        ui,
        &mut state.blade.height,
        0.05..=3.0,
        "height",
    ))
    .on_hover_text("The blade's height H in units (finite, > 0; the slider 0.05 to 3).");
    ui.add(typed::slider(
        ui,
        &mut state.blade.segments,
        1..=32,
        "segments",
    ))
    .on_hover_text(
        "The number of segments N, each H / N long (N ≥ 1; the slider 1 to 32). More \
             segments bend more smoothly.",
    );
    influence_controls(ui, &mut state.blade.influence);
    ui.add(typed::slider(
        ui,
        &mut state.blade.stiffness,
        0.05..=1.0,
        "stiffness",
    ))
    .on_hover_text(
        "Stiffness k scales every segment's angle α: 1 bends as the model, smaller is \
             stiffer. No unit, in (0, 1].",
    );
    let apply_now = ui
        .button("apply")
        .on_hover_text("Give these values to the blades chosen above again.")
        .clicked()
        || state.blade != before;
    if apply_now {
        state.history.note_blades(world);
        let n = apply_blade_settings(world, state.target, picked, &state.blade);
        ui.label(format!("{n} blades changed"));
    }
}

fn influence_controls(ui: &mut egui::Ui, influence: &mut Influence) {
    let p = match *influence {
        Influence::Linear => 2.0,
        Influence::Power(p) | Influence::PowerPlusLinear(p) => p,
    };
    egui::ComboBox::from_label("influence")
        .selected_text(match influence {
            Influence::Linear => "S",
            Influence::Power(_) => "S^p",
            Influence::PowerPlusLinear(_) => "S^p + S",
        })
        .show_ui(ui, |ui| {
            ui.selectable_value(influence, Influence::Linear, "S");
            ui.selectable_value(influence, Influence::Power(p), "S^p");
            ui.selectable_value(influence, Influence::PowerPlusLinear(p), "S^p + S");
        })
        .response
        .on_hover_text(
            "Influence(S): how much of the bend segment i gets, S = i / N from the root \
             (0) to the tip (1): α = (π/2) · Influence(S) · ω, clamped to ±π/2.",
        );
    if let Influence::Power(p) | Influence::PowerPlusLinear(p) = influence {
        ui.add(typed::slider(ui, p, 0.1..=6.0, "p")).on_hover_text(
            "The exponent p of the influence curve: larger keeps the base \
                 straighter and bends the tip more. No unit, > 0 (the slider 0.1 to 6).",
        );
    }
}
