//! The Stats section: blades, segments, winds, the plugin's time per tick, frame time.

use bevy::prelude::*;
use bevy_egui::egui;
use bevy_grass_wind::field::FieldStats;
use bevy_grass_wind::{BladePose, WindFrame};

use crate::state::PluginTiming;

pub(crate) fn show(ui: &mut egui::Ui, world: &mut World) {
    let mut q = world.query::<&BladePose>();
    let (blades, segments) = q
        .iter(world)
        .fold((0usize, 0usize), |(b, s), p| (b + 1, s + p.segment_count()));
    let timing = world.resource::<PluginTiming>().smoothed;
    let frame = world.resource::<Time<Real>>().delta_secs_f64();
    let winds = world.resource::<WindFrame>().winds().len();
    let fields = world
        .get_resource::<FieldStats>()
        .cloned()
        .unwrap_or_default();
    ui.label(format!(
        "blades: {blades} on the CPU, {} GPU draws in {} chunks",
        fields.blade_draws, fields.chunks
    ));
    if fields.fields > 0 {
        ui.label(format!(
            "GPU fields: {}, {:.1} MB, and {:.1} MB of poses",
            fields.fields,
            fields.gpu_bytes as f64 / 1e6,
            fields.instance_bytes as f64 / 1e6
        ));
        ui.label(format!(
            "posed by the field pass: {} blades",
            fields.posed_blades
        ));
        ui.label(format!(
            "drawn, over every view: {} blades ({:.1} MB kept)",
            fields.drawn_blades,
            fields.drawn_bytes as f64 / 1e6
        ));
        if fields.undrawn_blades > 0 {
            ui.label(format!(
                "{} blades kept and not drawn (no room in their view)",
                fields.undrawn_blades
            ));
        }
        if fields.unposed_chunks > 0 {
            ui.label(format!(
                "{} chunks in view not drawn (no slot left)",
                fields.unposed_chunks
            ));
        }
    }
    ui.label(format!("segments: {segments}"));
    ui.label(format!("winds in use: {winds}"));
    ui.label(format!("plugin systems: {:.3} ms per tick", timing * 1e3));
    if timing > 0.0 {
        ui.label(format!(
            "{:.1} M segments per second",
            segments as f64 / timing / 1e6
        ));
    }
    ui.label(format!("frame: {:.1} ms", frame * 1e3));
}
