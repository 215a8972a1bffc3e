//! The Presets section: the presets folder's files (listed on demand), load, save as,
//! revert.

use bevy::prelude::*;
use bevy_egui::egui;
use bevy_grass_wind::presets::BladeSettings;

use crate::actions::{load_preset, preset_files, save_preset};
use crate::state::InspectorState;

pub(crate) fn show(ui: &mut egui::Ui, world: &mut World, state: &mut InspectorState) {
    ui.horizontal(|ui| {
        ui.label(format!("folder: {}", state.presets_dir.display()));
        if ui.button("refresh").clicked() {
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
        if ui.button(format!("load {name}")).clicked() {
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
        ui.text_edit_singleline(&mut state.save_name);
        if ui.button("save as").clicked() {
            let name = state.save_name.trim().trim_end_matches(".ron");
            if name.is_empty() || name.contains(['/', '\\']) {
                state.status = Some(format!("cannot save as {name:?}: give a plain file name"));
            } else {
                let path = state.presets_dir.join(format!("{name}.ron"));
                state.status = Some(
                    match save_preset(world, &path, panel_blade_settings(state)) {
                        Ok(()) => format!("saved {}", path.display()),
                        Err(e) => format!("not saved: {e}"),
                    },
                );
                state.preset_files = None;
            }
        }
    });
    if ui.button("revert").clicked() {
        state.status = Some(match state.baseline.clone() {
            Some(preset) => {
                preset.apply(world);
                "reverted to the settings before the last load".into()
            }
            None => "nothing to revert".into(),
        });
    }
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
