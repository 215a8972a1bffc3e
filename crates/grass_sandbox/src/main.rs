//! `grass-sandbox`: a lit field of grass in the wind, dressed in a field style, with a
//! fan you can switch on and off, and gusts fired with a key. Every feature of the
//! plugin shows here.
//!
//! `grass-sandbox --screenshot out.png` renders a few frames and saves a PNG;
//! `--record DIR` saves them all and an animated GIF; with no display both render
//! offscreen.
//!
//! The app is built of small plugins, one a concern: [`args`] (the command line),
//! [`camera`], [`scene`], [`gusts`] (the fan and the gusts), [`hud`] (text and time keys),
//! [`screenshot`], [`record`] and [`grid`] (`--style-grid`, every style in one picture).

mod args;
mod camera;
mod grid;
mod gusts;
mod hud;
mod record;
mod rgba;
mod scene;
mod screenshot;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use bevy::app::ScheduleRunnerPlugin;
use bevy::asset::io::AssetSourceBuilder;
use bevy::prelude::*;
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use bevy_egui::EguiPlugin;
use bevy_grass_wind::field::{FieldStyle, GrassFieldPlugin};
use bevy_grass_wind::patch::GrassPatchPlugin;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::presets::{ActivePreset, GrassPreset};
use bevy_grass_wind_inspector::GrassWindInspectorPlugin;
use clap::Parser;

use args::{Args, has_display, has_vulkan_driver, presets_dir, style_names, styles_dir};
use camera::CameraPlugin;
use gusts::GustsPlugin;
use hud::HudPlugin;
use scene::ScenePlugin;
use screenshot::ScreenshotPlugin;

fn main() -> ExitCode {
    let args = match Args::try_parse() {
        Ok(args) => args,
        Err(e) if !e.use_stderr() => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            let text = e.render().to_string();
            eprintln!("{}", text.lines().next().unwrap_or("error"));
            return ExitCode::from(2);
        }
    };
    let preset = match args.preset.as_ref().map(GrassPreset::load_file).transpose() {
        Ok(preset) => preset,
        Err(e) => {
            eprintln!("error: {}", e.to_string().replace('\n', " "));
            return ExitCode::from(2);
        }
    };
    let style = match args.style.as_deref().map(load_style).transpose() {
        Ok(style) => style,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    if !has_vulkan_driver() {
        eprintln!(
            "error: no graphics adapter: no Vulkan driver is installed. On Debian, `apt-get install mesa-vulkan-drivers libvulkan1` gives a software one (lavapipe)."
        );
        return ExitCode::from(2);
    }
    if let Some(out) = &args.style_grid {
        return grid::style_grid(out, &args);
    }
    if let Some(Err(e)) = args.screenshot.as_deref().map(screenshot::check_path) {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    // The recording's folder is checked before anything renders.
    let recorder = match args
        .record
        .as_deref()
        .map(|dir| record::Recorder::new(dir, args.force))
    {
        Some(Err(e)) => {
            eprintln!("error: --record {e}");
            return ExitCode::from(2);
        }
        recorder => recorder.and_then(Result::ok),
    };
    let capture = args.screenshot.is_some() || args.record.is_some();
    let offscreen = capture && (args.offscreen || !has_display());
    if !capture && !has_display() {
        eprintln!(
            "error: no display (DISPLAY and WAYLAND_DISPLAY are unset): run it on a desktop, under `xvfb-run -a`, or render a picture with `grass-sandbox --screenshot out.png`."
        );
        return ExitCode::from(2);
    }
    // Presets follow their file on disk: the asset folder is the preset's own (or the
    // presets folder), watched for changes.
    let preset_dir = args
        .preset
        .as_ref()
        .and_then(|p| std::fs::canonicalize(p).ok())
        .and_then(|p| p.parent().map(PathBuf::from))
        .unwrap_or_else(presets_dir);
    let assets = AssetPlugin {
        file_path: preset_dir.display().to_string(),
        watch_for_changes_override: Some(true),
        ..default()
    };
    let mut app = App::new();
    // Styles follow their files on disk too, from their own folder.
    app.register_asset_source(
        bevy_grass_wind_inspector::STYLES_SOURCE,
        AssetSourceBuilder::platform_default(&styles_dir().display().to_string(), None),
    );
    if offscreen {
        app.add_plugins(
            DefaultPlugins
                .set(assets)
                .set(WindowPlugin {
                    primary_window: None,
                    exit_condition: ExitCondition::DontExit,
                    ..default()
                })
                .disable::<WinitPlugin>(),
        )
        .add_plugins(ScheduleRunnerPlugin::run_loop(Duration::ZERO));
    } else {
        app.add_plugins(DefaultPlugins.set(assets).set(WindowPlugin {
            primary_window: Some(Window {
                title: "grass-sandbox: grass in the wind".into(),
                resolution: args.resolution.into(),
                ..default()
            }),
            ..default()
        }));
    }
    app.add_plugins((
        GrassWindPlugin::default(),
        GrassPatchPlugin,
        GrassFieldPlugin,
    ));
    if !args.no_panel {
        app.add_plugins((
            EguiPlugin::default(),
            GrassWindInspectorPlugin {
                presets_dir: presets_dir(),
            },
        ));
    }
    app.insert_resource(GrassClock::Offset(args.start_time))
        .add_plugins((
            CameraPlugin {
                offscreen,
                walk: args.walk,
                minimap: args.minimap,
                size: args.resolution,
                msaa: args.msaa,
            },
            scene_size(&args, style),
            GustsPlugin,
            HudPlugin,
        ));
    if let Some(preset) = preset {
        app.add_systems(
            Startup,
            (move |world: &mut World| preset.apply(world)).after(scene::setup_scene),
        );
        // And again whenever the file changes (a broken change is reported and the
        // settings kept).
        let file = args
            .preset
            .as_ref()
            .and_then(|p| p.file_name())
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        app.add_systems(
            Startup,
            move |server: Res<AssetServer>, mut active: ResMut<ActivePreset>| {
                active.handle = Some(server.load(file.clone()));
            },
        );
    }
    if args.paused {
        app.add_systems(Startup, |mut time: ResMut<Time<Virtual>>| time.pause());
    }
    if let Some(path) = args.screenshot {
        if args.gpu_times || args.stats {
            app.add_plugins(bevy::render::diagnostic::RenderDiagnosticsPlugin);
        }
        if args.stats {
            app.insert_resource(bevy_grass_wind::field::FieldFrameStats::default());
        }
        app.add_plugins(ScreenshotPlugin {
            path,
            frames: args.frames,
            paused: args.paused,
            gpu_times: args.gpu_times,
            stats: args.stats,
        });
    }
    if let Some(recorder) = recorder {
        app.add_plugins(record::RecordPlugin {
            recorder: std::sync::Mutex::new(Some(recorder)),
            frames: args.frames,
            paused: args.paused,
        });
    }
    match app.run() {
        AppExit::Success => ExitCode::SUCCESS,
        AppExit::Error(code) => ExitCode::from(code.get()),
    }
}

/// The meadow's blade count and half side: from `--field-size` where given, else from
/// `--blades` at the meadow's density.
fn scene_size(args: &Args, style: Option<(String, FieldStyle)>) -> ScenePlugin {
    let density = style
        .as_ref()
        .and_then(|(_, s)| s.density)
        .unwrap_or(scene::MEADOW_DENSITY);
    match args.field_size {
        Some(side) => ScenePlugin {
            blades: (f64::from(density) * f64::from(side).powi(2)).round() as u64,
            half: side * 0.5,
            style,
            quality: args.quality,
        },
        None => ScenePlugin {
            blades: args.blades as u64,
            half: scene::field_half_extent(args.blades, density),
            style,
            quality: args.quality,
        },
    }
}

/// The style named `name` in the styles folder, read and checked, or why not (naming
/// the styles there when there is no such file).
fn load_style(name: &str) -> Result<(String, FieldStyle), String> {
    let path = styles_dir().join(format!("{name}.style.ron"));
    if !path.is_file() {
        return Err(format!(
            "no style {name:?} in {}: the styles are {}",
            styles_dir().display(),
            style_names().join(", ")
        ));
    }
    FieldStyle::load_file(&path)
        .map(|style| (name.to_owned(), style))
        .map_err(|e| e.to_string().replace('\n', " "))
}
