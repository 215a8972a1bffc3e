//! The Field section: a GPU field's style, picked from the styles folder's files, and
//! its look tuned (each change builds the field again).

use bevy::prelude::*;
use bevy_egui::egui;
use bevy_grass_wind::field::{FieldHues, FieldQuality, FieldStyle, FieldStyleHandle, GrassField};
use bevy_grass_wind::grass_wind::scatter::FieldClumps;

use crate::actions::{apply_field_style, style_files};
use crate::state::InspectorState;
use crate::typed;

pub(crate) fn show(ui: &mut egui::Ui, world: &mut World, state: &mut InspectorState) {
    let mut q = world.query_filtered::<Entity, With<GrassField>>();
    let mut fields: Vec<Entity> = q.iter(world).collect();
    fields.sort();
    let Some(&first) = fields.first() else {
        ui.label("no grass field (spawn a GrassField)");
        return;
    };
    let entity = state.field.filter(|e| fields.contains(e)).unwrap_or(first);
    if fields.len() > 1 {
        ui.horizontal(|ui| {
            ui.label("field:");
            for &e in &fields {
                if ui.selectable_label(e == entity, format!("{e}")).clicked() {
                    state.field = Some(e);
                }
            }
        });
    }
    // The style's file where it has one, else its name.
    let styled = world.get::<FieldStyleHandle>(entity).and_then(|s| {
        s.0.path().map(|p| p.to_string()).or_else(|| {
            let styles = world.get_resource::<Assets<FieldStyle>>()?;
            Some(styles.get(s.id())?.name.clone())
        })
    });
    ui.label(format!(
        "style: {}",
        styled.as_deref().unwrap_or("none (its own values)")
    ));
    // The field's quality tier: its own values are its High one.
    let quality = world
        .get::<FieldQuality>(entity)
        .copied()
        .unwrap_or_default();
    ui.horizontal(|ui| {
        ui.label("quality:");
        for tier in FieldQuality::ALL {
            let t = tier.tier();
            let hover = format!(
                "FieldQuality::{tier:?}: {:.0}% of the blades, {:.0}% of the segments, the \
                 distances ×{}, shadows {:?} at most",
                t.density * 100.0,
                t.segments * 100.0,
                t.distance,
                t.shadows
            );
            if ui
                .selectable_label(tier == quality, format!("quality {}", tier.name()))
                .on_hover_text(hover)
                .clicked()
                && tier != quality
            {
                world.entity_mut(entity).insert(tier);
            }
        }
    });
    ui.horizontal_wrapped(|ui| {
        for path in style_files(&state.styles_dir) {
            let name = path
                .file_name()
                .map(|s| {
                    s.to_string_lossy()
                        .trim_end_matches(".style.ron")
                        .to_owned()
                })
                .unwrap_or_default();
            if ui
                .button(format!("style {name}"))
                .on_hover_text(format!(
                    "Dress the field in {}: its shapes, colours, variation, plants and \
                     light (the rectangle, seed, segments and ground stay). A broken file \
                     changes nothing.",
                    path.display()
                ))
                .clicked()
            {
                state.style_status = Some(match apply_field_style(world, entity, &path) {
                    Ok(()) => format!("field dressed in {}", path.display()),
                    Err(e) => {
                        warn!("field style not applied, the field kept: {e}");
                        format!("style not applied, the field kept: {e}")
                    }
                });
            }
        }
    });
    if let Some(status) = &state.style_status {
        ui.label(status);
    }
    let Some(field) = world.get::<GrassField>(entity) else {
        return;
    };
    let mut look = field.clone();
    tune(ui, &mut look);
    if look != *field
        && look.validate_look().is_ok()
        && let Some(mut field) = world.get_mut::<GrassField>(entity)
    {
        *field = look;
    }
}

/// The look's controls, each within the range the field accepts.
fn tune(ui: &mut egui::Ui, field: &mut GrassField) {
    use core::f32::consts::PI;
    ui.add(typed::slider(ui, &mut field.twist, 0.0..=PI, "twist (rad)"))
        .on_hover_text(
            "How far a blade may turn about its spine from root to tip, in radians (0 to \
             π): each blade draws its own turn.",
        );
    let mut clumped = field.spec.clumps.is_some();
    ui.checkbox(&mut clumped, "clumps")
        .on_hover_text("Gather the blades into tufts around centers drawn from the seed.");
    match (clumped, field.spec.clumps) {
        (true, None) => field.spec.clumps = Some(FieldClumps::default()),
        (false, Some(_)) => field.spec.clumps = None,
        _ => {}
    }
    if let Some(clumps) = &mut field.spec.clumps {
        ui.add(typed::slider(
            ui,
            &mut clumps.pull,
            0.0..=0.95,
            "clump pull",
        ))
        .on_hover_text(
            "The share of its distance each blade is drawn towards its clump's center \
                 (0 to 0.95).",
        );
    }
    let plants = &mut field.plants;
    ui.add(typed::slider(ui, &mut plants.flowers, 0.0..=1.0, "flowers"))
        .on_hover_text("The share of blades that are flowers (0 to 1).");
    ui.add(typed::slider(
        ui,
        &mut plants.seed_heads,
        0.0..=1.0,
        "seed heads",
    ))
    .on_hover_text(
        "The share of blades that are seed heads (0 to 1; with the flowers, at most 1).",
    );
    plants.seed_heads = plants.seed_heads.min(1.0 - plants.flowers);
    let mut hued = field.hues.is_some();
    ui.checkbox(&mut hued, "colour patches")
        .on_hover_text("Patches of the field whose tips turn towards another colour.");
    match (hued, field.hues) {
        (true, None) => field.hues = Some(FieldHues::default()),
        (false, Some(_)) => field.hues = None,
        _ => {}
    }
    if let Some(hues) = &mut field.hues {
        ui.add(typed::slider(
            ui,
            &mut hues.amount,
            0.0..=1.0,
            "patch colour",
        ))
        .on_hover_text("The most a tip turns to the patches' colour (0 to 1).");
    }
    let dry = &mut field.dryness;
    ui.add(typed::slider(ui, &mut dry.tips, 0.0..=1.0, "dry tips"))
        .on_hover_text("The share of each living blade's length, from its tip, gone dry (0 to 1).");
    ui.add(typed::slider(ui, &mut dry.dead, 0.0..=1.0, "dead"))
        .on_hover_text("The share of blades that are dead, dry from root to tip (0 to 1).");
    let light = &mut field.light;
    ui.add(typed::slider(
        ui,
        &mut light.rounding,
        0.0..=1.2,
        "rounding (rad)",
    ))
    .on_hover_text(
        "How far the normal turns out towards a blade's edges (0 to 1.2 rad): a blade \
             shades as a curved leaf.",
    );
    ui.add(typed::slider(
        ui,
        &mut light.translucency,
        0.0..=1.0,
        "translucency",
    ))
    .on_hover_text("The share of light let through a blade (0 to 1): lit from behind, it glows.");
    ui.add(typed::slider(
        ui,
        &mut light.root_ambient,
        0.0..=1.0,
        "root ambient",
    ))
    .on_hover_text("The ambient light at the root, as a share of the tip's (0 to 1).");
}
