//! The Trample section: the trample map's settings, a plot of the recovery R(Δ), the
//! cells in use, and a button that clears the trails.

use bevy::prelude::*;
use bevy_egui::egui;
use bevy_grass_wind::grass_wind::trample::recovery;
use bevy_grass_wind::trample::{TrampleMap, TrampleSettings};
use egui_plot::{Line, Plot};

use crate::typed;

pub(crate) fn show(ui: &mut egui::Ui, world: &mut World) {
    let Some(mut settings) = world.get_resource::<TrampleSettings>().copied() else {
        ui.label("no trample map (GrassWindPlugin adds one)");
        return;
    };
    let before = settings;
    ui.add(typed::slider(
        ui,
        &mut settings.cell_size,
        0.05..=2.0,
        "cell size (m)",
    ))
    .on_hover_text(
        "The side h of the map's square cells, in metres (0.05 to 2). A new size \
             starts an empty map.",
    );
    ui.add(typed::slider(
        ui,
        &mut settings.recovery,
        0.1..=60.0,
        "recovery (s)",
    ))
    .on_hover_text(
        "T_r: seconds a trampled blade takes to stand again, R(Δ) = 1 − Smooth(Δ / T_r) \
             (0.1 to 60).",
    );
    ui.add(typed::slider(
        ui,
        &mut settings.flatten,
        0.0..=1.0,
        "flatten",
    ))
    .on_hover_text(
        "λ: how far a fully trampled blade lies down, as a share of π/2 (0 upright, 1 \
             flat).",
    );
    ui.add(typed::slider(
        ui,
        &mut settings.regrow,
        0.1..=600.0,
        "regrow (s)",
    ))
    .on_hover_text("T_g: seconds cut grass takes to grow back to its height (0.1 to 600).");
    if settings != before {
        world.insert_resource(settings);
    }
    let period = f64::from(settings.recovery);
    Plot::new("recovery")
        .height(90.0)
        .include_y(0.0)
        .include_y(1.0)
        .include_x(0.0)
        .show(ui, |plot| {
            plot.line(Line::new(
                "R(Δ)",
                (0..=60)
                    .map(|k| {
                        let delta = period * 1.2 * f64::from(k) / 60.0;
                        [delta, recovery(delta, period)]
                    })
                    .collect::<Vec<_>>(),
            ));
        });
    let cells = world
        .get_resource::<TrampleMap>()
        .map_or(0, TrampleMap::len);
    ui.horizontal(|ui| {
        ui.label(format!("cells in use: {cells}"));
        if ui
            .button("clear trails")
            .on_hover_text("Forgets every trail and cut: the grass stands as if untouched.")
            .clicked()
            && let Some(mut map) = world.get_resource_mut::<TrampleMap>()
        {
            map.clear();
        }
    });
}
