//! Presets: the shipped files load and round-trip, broken files name their line and
//! change nothing, and applying a preset sets the winds and blades it names.

mod apply;
mod fuzz;
mod parse;
mod save;

use std::path::PathBuf;

use crate::common::{headless_app, init_pools};
use bevy::prelude::*;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::presets::{ActivePreset, GrassPreset, PresetError};

fn presets_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/presets")
}

const SHIPPED: [&str; 4] = ["calm", "breeze", "gusty", "storm"];

/// An app whose assets are in `dir` (watched as `watch` says, or Bevy's default), with
/// the preset plugin, one global wind (returned) and `file` as the active preset.
fn preset_app(dir: &std::path::Path, watch: Option<bool>, file: &str) -> (App, Entity) {
    init_pools();
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        TransformPlugin,
        AssetPlugin {
            file_path: dir.to_string_lossy().into_owned(),
            watch_for_changes_override: watch,
            ..default()
        },
        GrassWindPlugin::default(),
    ));
    app.finish();
    app.cleanup();
    let wind = app.world_mut().spawn(Wind::default()).id();
    let handle = app
        .world()
        .resource::<AssetServer>()
        .load::<GrassPreset>(file.to_owned());
    app.world_mut().resource_mut::<ActivePreset>().handle = Some(handle);
    (app, wind)
}
