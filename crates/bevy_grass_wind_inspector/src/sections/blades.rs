//! The Blades section: height, segments, influence and stiffness, for every blade, the
//! picked blade's patch, or the picked blade.

use bevy::prelude::*;
use bevy_egui::egui;
use bevy_grass_wind::Influence;

use crate::actions::{BladeTarget, apply_blade_settings};
use crate::state::{InspectorState, PickedBlade};

pub(crate) fn show(ui: &mut egui::Ui, world: &mut World, state: &mut InspectorState) {
    let picked = world.resource::<PickedBlade>().0;
    ui.horizontal(|ui| {
        ui.radio_value(&mut state.target, BladeTarget::All, "every blade");
        ui.radio_value(&mut state.target, BladeTarget::Field, "picked field");
        ui.radio_value(&mut state.target, BladeTarget::Picked, "picked blade");
    });
    match picked {
        Some(e) => ui.label(format!(
            "picked: {e} (click a blade's root to pick another)"
        )),
        None => ui.label("click a blade's root in the scene to pick it"),
    };
    let before = state.blade.clone();
    ui.add(egui::Slider::new(&mut state.blade.height, 0.05..=3.0).text("height"));
    ui.add(egui::Slider::new(&mut state.blade.segments, 1..=32).text("segments"));
    influence_controls(ui, &mut state.blade.influence);
    ui.add(egui::Slider::new(&mut state.blade.stiffness, 0.05..=1.0).text("stiffness"));
    let apply_now = ui.button("apply").clicked() || state.blade != before;
    if apply_now {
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
        });
    if let Influence::Power(p) | Influence::PowerPlusLinear(p) = influence {
        ui.add(egui::Slider::new(p, 0.1..=6.0).text("p"));
    }
}
