//! The Time section: pause, speed, scrub the wind's time, step one frame.

use bevy::prelude::*;
use bevy_egui::egui;

use crate::actions::{scrub_to, step_time, wind_time};

pub(crate) fn show(ui: &mut egui::Ui, world: &mut World) {
    let mut time = world.resource_mut::<Time<Virtual>>();
    let mut paused = time.is_paused();
    let mut speed = time.relative_speed_f64();
    ui.horizontal(|ui| {
        if ui.checkbox(&mut paused, "paused").changed() {
            if paused {
                time.pause();
            } else {
                time.unpause();
            }
        }
        if ui
            .add(egui::Slider::new(&mut speed, 0.0..=4.0).text("speed"))
            .changed()
        {
            time.set_relative_speed_f64(speed);
        }
    });
    let mut t = wind_time(world);
    let lo = (t - 30.0).min(0.0);
    let hi = t.max(60.0) + 30.0;
    if ui
        .add(egui::Slider::new(&mut t, lo..=hi).text("wind time (s)"))
        .changed()
    {
        scrub_to(world, t);
    }
    if ui.button("step one frame").clicked() {
        step_time(world, 1.0 / 60.0);
    }
}
