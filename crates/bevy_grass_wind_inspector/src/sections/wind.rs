//! The Wind section: every wind's direction, strength, steady part, wave speed, layers
//! and region.

use bevy::prelude::*;
use bevy_egui::egui;
use bevy_grass_wind::{NoiseLayer, RegionShape, Wind, WindModel, WindRegion};

use crate::actions::{direction_degrees, set_direction_degrees};

pub(crate) fn show(ui: &mut egui::Ui, world: &mut World) {
    let mut q = world.query::<(Entity, &mut Wind)>();
    let mut winds: Vec<(Entity, Mut<Wind>)> = q.iter_mut(world).collect();
    if winds.is_empty() {
        ui.label("No Wind entity: blades stand straight.");
    }
    for (entity, wind) in &mut winds {
        let kind = if wind.region.is_some() {
            "local"
        } else {
            "global"
        };
        ui.push_id(*entity, |ui| {
            ui.collapsing(format!("{kind} wind {entity}"), |ui| {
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
        .add(egui::Slider::new(&mut degrees, -180.0..=180.0).text("direction (°)"))
        .changed()
    {
        set_direction_degrees(model, degrees);
    }
    ui.add(egui::Slider::new(&mut model.strength, 0.0..=1.0).text("strength"));
    ui.add(egui::Slider::new(&mut model.mean, -1.0..=1.0).text("steady part"));
    ui.add(egui::Slider::new(&mut model.wave_speed, 0.0..=30.0).text("wave speed"));
    ui.label("layers (weight, step Δt in s)");
    let mut remove = None;
    egui::Grid::new("layers").striped(true).show(ui, |ui| {
        for (i, layer) in model.noise.layers.iter_mut().enumerate() {
            let (mut weight, mut step) = (layer.weight(), layer.step());
            if ui
                .add(
                    egui::DragValue::new(&mut weight)
                        .speed(0.01)
                        .range(-1.0..=1.0),
                )
                .changed()
            {
                let _ = layer.set_weight(weight);
            }
            if ui
                .add(
                    egui::DragValue::new(&mut step)
                        .speed(0.01)
                        .range(grass_wind_min_step()..=60.0),
                )
                .changed()
            {
                let _ = layer.set_step(step);
            }
            if ui.button("remove").clicked() {
                remove = Some(i);
            }
            ui.end_row();
        }
    });
    if let Some(i) = remove {
        model.noise.layers.remove(i);
    }
    if ui.button("add layer").clicked()
        && let Ok(layer) = NoiseLayer::new(0.1, 0.3)
    {
        model.noise.layers.push(layer);
    }
    let mut local = model.region.is_some();
    if ui
        .checkbox(&mut local, "local (a region around the wind)")
        .changed()
    {
        model.region = local.then(|| WindRegion::sphere(3.0, 1.0));
    }
    if let Some(region) = &mut model.region {
        let mut sphere = matches!(region.shape, RegionShape::Sphere { .. });
        ui.horizontal(|ui| {
            if ui.radio_value(&mut sphere, true, "sphere").clicked() {
                region.shape = RegionShape::Sphere { radius: 3.0 };
            }
            if ui.radio_value(&mut sphere, false, "box").clicked() {
                region.shape = RegionShape::Box {
                    half_extents: Vec3::splat(2.0),
                };
            }
        });
        match &mut region.shape {
            RegionShape::Sphere { radius } => {
                ui.add(egui::Slider::new(radius, 0.1..=30.0).text("radius"));
            }
            RegionShape::Box { half_extents } => {
                ui.add(egui::Slider::new(&mut half_extents.x, 0.1..=30.0).text("half x"));
                ui.add(egui::Slider::new(&mut half_extents.y, 0.1..=30.0).text("half y"));
                ui.add(egui::Slider::new(&mut half_extents.z, 0.1..=30.0).text("half z"));
            }
        }
        ui.add(egui::Slider::new(&mut region.falloff, 0.0..=10.0).text("falloff"));
        ui.checkbox(&mut region.radial, "radial (away from the centre)");
    }
}

fn grass_wind_min_step() -> f64 {
    bevy_grass_wind::grass_wind::MIN_STEP
}
