//! The Plots section: ω(t) with each layer's term, Influence(S), the picked blade.

use bevy::prelude::*;
use bevy_egui::egui;
use bevy_grass_wind::{BladePose, Wind};
use egui_plot::{Legend, Line, Plot, Points, VLine};

use crate::actions::wind_time;
use crate::state::{InspectorState, PickedBlade};

pub(crate) fn show(ui: &mut egui::Ui, world: &mut World, state: &InspectorState) {
    let now = wind_time(world);
    let global = {
        let mut q = world.query::<&Wind>();
        q.iter(world)
            .find(|w| w.region.is_none())
            .map(|w| w.0.clone())
    };
    if let Some(wind) = &global {
        let samples = 200;
        let from = now - state.plot_seconds;
        let ts: Vec<f64> = (0..=samples)
            .map(|k| from + state.plot_seconds * k as f64 / samples as f64)
            .collect();
        // Room above the curves (which stay in [-1, 1]) for the legend, a row an entry.
        let rows = 1 + wind.noise.layers.len();
        Plot::new("omega")
            .height(140.0 + 14.0 * rows as f32)
            .legend(Legend::default().position(egui_plot::Corner::LeftTop))
            .include_y(-1.0)
            .include_y(1.0 + 0.45 * rows as f64)
            .show(ui, |plot| {
                plot.line(Line::new(
                    "ω(t)",
                    ts.iter()
                        .map(|&t| [t, wind.noise.omega(t)])
                        .collect::<Vec<_>>(),
                ));
                for (i, layer) in wind.noise.layers.iter().enumerate() {
                    plot.line(Line::new(
                        format!("layer {i}: {:.2}·F(t, {:.2})", layer.weight(), layer.step()),
                        ts.iter().map(|&t| [t, layer.term(t)]).collect::<Vec<_>>(),
                    ));
                }
                plot.vline(VLine::new("now", now));
            });
    }
    let state_blade = &state.blade;
    Plot::new("influence")
        .height(110.0)
        .include_y(0.0)
        .include_y(1.0)
        .show(ui, |plot| {
            let influence = state_blade.influence;
            plot.line(Line::new(
                "Influence(S)",
                (0..=50)
                    .map(|k| {
                        let s = f64::from(k) / 50.0;
                        [s, influence.eval(s)]
                    })
                    .collect::<Vec<_>>(),
            ));
        });
    let picked = world.resource::<PickedBlade>().0;
    if let Some(e) = picked
        && let Some(pose) = world.get::<BladePose>(e)
        && let Some(&root) = pose.joints().first()
    {
        // The joints in the blade's bending plane: along the bend, and up.
        let bend = pose.bend();
        let across = if bend.length_squared() > 0.0 {
            bend.normalize()
        } else {
            Vec3::X
        };
        let points: Vec<[f64; 2]> = pose
            .joints()
            .iter()
            .map(|j| {
                let d = *j - root;
                [f64::from(d.dot(across)), f64::from(d.y)]
            })
            .collect();
        Plot::new("picked blade")
            .height(160.0)
            .data_aspect(1.0)
            .show(ui, |plot| {
                plot.line(Line::new("picked blade", points.clone()));
                plot.points(Points::new("joints", points).radius(3.0));
            });
    } else {
        ui.label("pick a blade to see its joints");
    }
}
