//! The Time section: pause, speed, scrub the wind's time, step one frame.

use bevy::prelude::*;
use bevy_egui::egui;

use crate::actions::{scrub_to, step_time, wind_time};
use crate::typed;

pub(crate) fn show(ui: &mut egui::Ui, world: &mut World) {
    let mut time = world.resource_mut::<Time<Virtual>>();
    let mut paused = time.is_paused();
    let mut speed = time.relative_speed_f64();
    ui.horizontal(|ui| {
        if ui
            .checkbox(&mut paused, "paused")
            .on_hover_text("Stops the game's virtual clock, and with it the wind's time.")
            .changed()
        {
            if paused {
                time.pause();
            } else {
                time.unpause();
            }
        }
        if ui
            .add(typed::slider(ui, &mut speed, 0.0..=4.0, "speed"))
            .on_hover_text("How fast the virtual clock runs: 1 is real time, 0 to 4.")
            .changed()
        {
            time.set_relative_speed_f64(speed);
        }
    });
    let mut t = wind_time(world);
    let lo = (t - 30.0).min(0.0);
    let hi = t.max(60.0) + 30.0;
    if ui
        .add(typed::slider(ui, &mut t, lo..=hi, "wind time (s)"))
        .on_hover_text(
            "The time t in seconds the wind is evaluated at, ω(t): drag to scrub back and \
             forth (30 s either side of now).",
        )
        .changed()
    {
        scrub_to(world, t);
    }
    if ui
        .button("step one frame")
        .on_hover_text("Moves the wind's time on by 1/60 s (useful while paused).")
        .clicked()
    {
        step_time(world, 1.0 / 60.0);
    }
}
