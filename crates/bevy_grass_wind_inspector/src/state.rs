//! The panel's resources: its own state, the picked blade, the grass systems' timing.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use bevy::prelude::*;
use bevy_grass_wind::Blade;
use bevy_grass_wind::presets::GrassPreset;

use crate::actions::BladeTarget;
use crate::paint_tool::PaintTool;
use crate::undo::UndoHistory;

/// The blade the user clicked in the scene.
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq)]
pub struct PickedBlade(pub Option<Entity>);

/// The wall time the plugin's systems took on the last tick.
#[derive(Resource, Debug, Clone, Default)]
pub struct PluginTiming {
    /// The last tick.
    pub last: Duration,
    /// An exponential average, in seconds.
    pub smoothed: f64,
    started: Option<Instant>,
}

pub(crate) fn start_timing(mut timing: ResMut<PluginTiming>) {
    timing.started = Some(Instant::now());
}

pub(crate) fn stop_timing(mut timing: ResMut<PluginTiming>) {
    if let Some(start) = timing.started.take() {
        let last = start.elapsed();
        timing.last = last;
        timing.smoothed = if timing.smoothed == 0.0 {
            last.as_secs_f64()
        } else {
            0.9 * timing.smoothed + 0.1 * last.as_secs_f64()
        };
    }
}

/// The panel's own state.
#[derive(Resource, Debug, Clone)]
pub struct InspectorState {
    /// The presets folder.
    pub presets_dir: PathBuf,
    /// Which blades the Blades section changes.
    pub target: BladeTarget,
    /// The values the Blades section applies.
    pub blade: Blade,
    /// The name "save as" writes (`NAME.ron` in the presets folder).
    pub save_name: String,
    /// The last preset action's result, shown in the panel.
    pub status: Option<String>,
    /// What "revert" goes back to: the settings before the last preset was loaded
    /// (see [`load_preset`](crate::load_preset)).
    pub baseline: Option<GrassPreset>,
    /// Seconds of ω shown in the plot.
    pub plot_seconds: f64,
    /// The presets folder's `.ron` files, as last listed (when the panel opened, after a
    /// save, and on "refresh"); `None` until the first listing.
    pub preset_files: Option<Vec<PathBuf>>,
    /// The edits that can be undone and redone.
    pub history: UndoHistory,
    /// The Paint tool's settings.
    pub paint: PaintTool,
    /// The field styles folder the Field section lists (`styles` beside the presets
    /// folder).
    pub styles_dir: PathBuf,
    /// The field the Field section shows, when the world has several.
    pub field: Option<Entity>,
    /// The last style button's result, shown in the Field section.
    pub style_status: Option<String>,
}

impl InspectorState {
    /// The panel's state at start, its presets in `presets_dir`.
    pub fn new(presets_dir: PathBuf) -> Self {
        let styles_dir = presets_dir
            .parent()
            .map_or_else(|| PathBuf::from("styles"), |p| p.join("styles"));
        Self {
            styles_dir,
            field: None,
            style_status: None,
            presets_dir,
            target: BladeTarget::All,
            blade: Blade::new(0.7, 6),
            save_name: "my-preset".into(),
            status: None,
            baseline: None,
            plot_seconds: 8.0,
            preset_files: None,
            history: UndoHistory::default(),
            paint: PaintTool::default(),
        }
    }
}
