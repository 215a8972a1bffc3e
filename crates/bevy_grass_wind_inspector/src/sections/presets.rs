//! The Presets section: the presets folder's files (listed on demand), load, save as,
//! revert.

use bevy::prelude::*;
use bevy_egui::egui;
use bevy_grass_wind::presets::BladeSettings;

use crate::actions::{load_preset, preset_files, ron_text, rust_code, save_preset};
use crate::state::InspectorState;

pub(crate) fn show(ui: &mut egui::Ui, world: &mut World, state: &mut InspectorState) {
    ui.horizontal(|ui| {
        ui.label(format!("folder: {}", state.presets_dir.display()));
        if ui
            .button("refresh")
            .on_hover_text("List the folder's .ron files again.")
            .clicked()
        {
            state.preset_files = None;
        }
    });
    // Listed when the section first shows, after a save and on "refresh", not every frame.
    let files = state
        .preset_files
        .get_or_insert_with(|| preset_files(&state.presets_dir))
        .clone();
    for path in files {
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        if ui
            .button(format!("load {name}"))
            .on_hover_text(format!(
                "Apply {}: its global winds replace the world's, its blade settings go to \
                 every blade. A broken file changes nothing.",
                path.display()
            ))
            .clicked()
        {
            state.history.note_blades(world);
            match load_preset(world, &path) {
                Ok(before) => {
                    state.baseline = Some(before);
                    state.status = Some(format!("loaded {}", path.display()));
                }
                Err(e) => {
                    warn!("preset not loaded, settings kept: {e}");
                    state.status = Some(format!("not loaded, settings kept: {e}"));
                }
            }
        }
    }
    ui.horizontal(|ui| {
        ui.text_edit_singleline(&mut state.save_name)
            .on_hover_text("The name to save as: a plain file name, saved as NAME.ron here.");
        if ui
            .button("save as")
            .on_hover_text(
                "Save the world's global winds and the Blades section's values as NAME.ron in \
                 the presets folder (written whole or not at all).",
            )
            .clicked()
        {
            let blades = panel_blade_settings(state);
            state.status = Some(
                match save_preset(world, &state.presets_dir, &state.save_name, blades) {
                    Ok(path) => format!("saved {}", path.display()),
                    Err(e) => format!("not saved: {e}"),
                },
            );
            state.preset_files = None;
        }
    });
    if ui
        .button("revert")
        .on_hover_text("Go back to the settings in use before the last preset was loaded.")
        .clicked()
    {
        state.history.note_blades(world);
        state.status = Some(match state.baseline.clone() {
            Some(preset) => {
                preset.apply(world);
                "reverted to the settings before the last load".into()
            }
            None => "nothing to revert".into(),
        });
    }
    ui.horizontal(|ui| {
        if ui
            .button("copy as Rust")
            .on_hover_text(
                "Put on the clipboard the Rust that spawns these winds and makes a blade of \
                 the Blades section's values, with this crate's API.",
            )
            .clicked()
        {
            ui.ctx().copy_text(rust_code(world, &state.blade));
            state.status = Some("copied the winds and blade as Rust".into());
        }
        if ui
            .button("copy as RON")
            .on_hover_text("Put on the clipboard this preset's RON text (global winds, blades).")
            .clicked()
        {
            ui.ctx()
                .copy_text(ron_text(world, panel_blade_settings(state)));
            state.status = Some("copied the preset as RON".into());
        }
    });
    if let Some(status) = &state.status {
        ui.label(status);
    }
}

/// The blade settings a preset saved from the panel holds: the Blades section's values.
fn panel_blade_settings(state: &InspectorState) -> BladeSettings {
    BladeSettings {
        height: None,
        segments: Some(state.blade.segments),
        influence: Some(state.blade.influence),
        stiffness: Some(state.blade.stiffness),
    }
}
