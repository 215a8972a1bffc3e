//! The Wind section: every wind's direction, strength, steady part, wave speed, layers
//! and region.

use bevy::prelude::*;
use bevy_egui::egui;
use bevy_grass_wind::{NoiseLayer, RegionShape, Wind, WindModel, WindRegion};

use crate::actions::{direction_degrees, set_direction_degrees};
use crate::typed;

pub(crate) fn show(ui: &mut egui::Ui, world: &mut World) {
    let mut q = world.query::<(Entity, &mut Wind, Option<&Name>)>();
    let mut winds: Vec<(Entity, Mut<Wind>, Option<&Name>)> = q.iter_mut(world).collect();
    if winds.is_empty() {
        ui.label("No Wind entity: blades stand straight.");
    }
    // A stable order (global winds first, then by spawn), whatever the query's.
    winds.sort_by_key(|(entity, wind, _)| (wind.region.is_some(), *entity));
    let mut counts = [0usize; 2];
    for (entity, wind, name) in &mut winds {
        let local = wind.region.is_some();
        counts[usize::from(local)] += 1;
        let kind = if local { "local" } else { "global" };
        let title = match name {
            Some(name) => format!("{name} ({kind})"),
            None => format!("{kind} wind {}", counts[usize::from(local)]),
        };
        ui.push_id(*entity, |ui| {
            ui.collapsing(title, |ui| {
                let mut model = wind.0.clone();
                wind_controls(ui, &mut model);
                if model != wind.0 {
                    wind.0 = model;
                }
            });
        });
    }
}

fn wind_controls(ui: &mut egui::Ui, model: &mut WindModel) {
    let mut degrees = direction_degrees(model);
    if ui
        .add(typed::slider(
            ui,
            &mut degrees,
            -180.0..=180.0,
            "direction (°)",
        ))
        .on_hover_text(
            "The wind's horizontal direction d, as a compass angle in degrees (0 is +X, 90 \
             is +Z), −180 to 180. x of the model is measured along d; negative ω bends \
             blades against it.",
        )
        .changed()
    {
        set_direction_degrees(model, degrees);
    }
    ui.add(typed::slider(
        ui,
        &mut model.strength,
        0.0..=1.0,
        "strength",
    ))
    .on_hover_text(
        "Strength s: scales the wind's value, s · clamp(m + ω(t), −1, 1). No unit, 0 to \
             1 (default 1).",
    );
    ui.add(typed::slider(
        ui,
        &mut model.mean,
        -1.0..=1.0,
        "steady part",
    ))
    .on_hover_text(
        "The steady part m, added to ω(t) before the clamp: real wind blows mostly one \
             way with gusts on top. No unit, −1 to 1 (default 0, the seed's wind).",
    );
    ui.add(typed::slider(
        ui,
        &mut model.wave_speed,
        0.0..=30.0,
        "wave speed",
    ))
    .on_hover_text(
        "Wave speed c in units per second: a blade at ground position r feels \
             ω(t − (r · d)/c), so gusts travel across the field. 0 turns it off (default); \
             the slider goes to 30.",
    );
    ui.label("layers (weight, step Δt in s)").on_hover_text(
        "ω(t) is the sum of layers, weight · F(t, Δt): smoothed noise that changes value \
         every Δt seconds. Weights whose absolute values add up to at most 1 keep |ω| ≤ 1; \
         ω is clamped to [−1, 1] in any case.",
    );
    let mut remove = None;
    egui::Grid::new("layers").striped(true).show(ui, |ui| {
        for (i, layer) in model.noise.layers.iter_mut().enumerate() {
            let (mut weight, mut step) = (layer.weight(), layer.step());
            if ui
                .add(typed::drag_value(ui, &mut weight, -1.0..=1.0, "weight").speed(0.01))
                .on_hover_text("The layer's weight: its share of ω. No unit, −1 to 1.")
                .changed()
            {
                let _ = layer.set_weight(weight);
            }
            if ui
                .add(
                    typed::drag_value(ui, &mut step, grass_wind_min_step()..=60.0, "step")
                        .speed(0.01),
                )
                .on_hover_text(format!(
                    "The layer's step Δt in seconds: how often its noise takes a new value \
                     (smaller is gustier), {} to 60.",
                    grass_wind_min_step()
                ))
                .changed()
            {
                let _ = layer.set_step(step);
            }
            if ui
                .button("remove")
                .on_hover_text("Remove this layer from ω.")
                .clicked()
            {
                remove = Some(i);
            }
            ui.end_row();
        }
    });
    if let Some(i) = remove {
        model.noise.layers.remove(i);
    }
    if ui
        .button("add layer")
        .on_hover_text("Add a layer of weight 0.1 and step 0.3 s to ω.")
        .clicked()
        && let Ok(layer) = NoiseLayer::new(0.1, 0.3)
    {
        model.noise.layers.push(layer);
    }
    let mut local = model.region.is_some();
    if ui
        .checkbox(&mut local, "local (a region around the wind)")
        .on_hover_text(
            "A local wind blows only inside a region around its entity (a fan, a blast, a \
             walker), fading out over the falloff band; a global one blows everywhere.",
        )
        .changed()
    {
        model.region = local.then(|| WindRegion::sphere(3.0, 1.0));
    }
    if let Some(region) = &mut model.region {
        let mut sphere = matches!(region.shape, RegionShape::Sphere { .. });
        ui.horizontal(|ui| {
            if ui
                .radio_value(&mut sphere, true, "sphere")
                .on_hover_text("The region is a sphere around the wind's entity.")
                .clicked()
            {
                region.shape = RegionShape::Sphere { radius: 3.0 };
            }
            if ui
                .radio_value(&mut sphere, false, "box")
                .on_hover_text("The region is a box around the wind's entity, turned with it.")
                .clicked()
            {
                region.shape = RegionShape::Box {
                    half_size: Vec3::splat(2.0),
                };
            }
        });
        match &mut region.shape {
            RegionShape::Sphere { radius } => {
                ui.add(typed::slider(ui, radius, 0.1..=30.0, "radius"))
                    .on_hover_text("The sphere's radius in units, 0.1 to 30.");
            }
            RegionShape::Box { half_size } => {
                let tip = "Half the box's size along this axis, in units, 0.1 to 30.";
                ui.add(typed::slider(ui, &mut half_size.x, 0.1..=30.0, "half x"))
                    .on_hover_text(tip);
                ui.add(typed::slider(ui, &mut half_size.y, 0.1..=30.0, "half y"))
                    .on_hover_text(tip);
                ui.add(typed::slider(ui, &mut half_size.z, 0.1..=30.0, "half z"))
                    .on_hover_text(tip);
            }
        }
        ui.add(typed::slider(
            ui,
            &mut region.falloff,
            0.0..=10.0,
            "falloff",
        ))
        .on_hover_text(
            "The band, in units, inside the region's edge over which the wind fades from \
                 full to nothing, 0 to 10 (0: a hard edge).",
        );
        ui.checkbox(&mut region.radial, "radial (away from the center)")
            .on_hover_text(
                "A radial wind blows away from the region's center, as a walker parts the \
                 grass, instead of along its direction.",
            );
    }
}

fn grass_wind_min_step() -> f64 {
    bevy_grass_wind::grass_wind::MIN_STEP
}
