//! An egui panel to tune grass and wind while the game runs: every [`Wind`], the
//! blades, time, plots of ω(t) and the influence curve, stats, and presets.
//!
//! Built on bevy_egui 0.40, so a game that also uses bevy-inspector-egui 0.37 has one
//! egui, not two.
//!
//! ```no_run
//! use bevy::prelude::*;
//! use bevy_egui::EguiPlugin;
//! use bevy_grass_wind::prelude::*;
//! use bevy_grass_wind_inspector::GrassWindInspectorPlugin;
//!
//! App::new()
//!     .add_plugins((DefaultPlugins, EguiPlugin::default()))
//!     .add_plugins((GrassWindPlugin::default(), GrassWindInspectorPlugin::default()))
//!     .run();
//! ```
//!
//! | section | what it changes |
//! |---|---|
//! | Wind | each wind's direction, strength, steady part, wave speed, layers (add, remove), and a local wind's region, size, falloff and radial flag |
//! | Blades | height, segments, influence curve and p, stiffness: for every blade, the picked blade's field, or the picked blade (click a blade in the scene) |
//! | Time | pause, speed, a slider that scrubs the wind's time, one step |
//! | Plots | ω(t) over the last seconds with each layer's term, Influence(S), the picked blade in its bending plane |
//! | Stats | blades, segments, the plugin's time per tick, segments per second, frame time |
//! | Presets | the files of the presets folder: load, save as, revert |
//!
//! Everything applies to the running world at once. The functions behind the controls
//! ([`apply_blade_settings`], [`set_direction_degrees`], [`scrub_to`], [`step_time`],
//! [`load_preset`], [`save_preset`]) are public, so they can be tested or scripted
//! without a panel.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use bevy::prelude::*;
use bevy::window::PrimaryWindow;
use bevy_egui::{EguiContext, EguiPlugin, EguiPrimaryContextPass, PrimaryEguiContext, egui};
use bevy_grass_wind::presets::{BladeSettings, GrassPreset, PresetError};
use bevy_grass_wind::render::InPatch;
use bevy_grass_wind::{
    Blade, BladePose, GrassClock, GrassWindSystems, Influence, NoiseLayer, RegionShape, Wind,
    WindFrame, WindModel, WindRegion,
};
use egui_plot::{Legend, Line, Plot, Points, VLine};

/// Adds the panel. Needs bevy_egui's `EguiPlugin` and [`bevy_grass_wind::GrassWindPlugin`].
#[derive(Debug, Clone)]
pub struct GrassWindInspectorPlugin {
    /// The folder whose `.ron` files the Presets section lists (and where it saves).
    pub presets_dir: PathBuf,
}

impl Default for GrassWindInspectorPlugin {
    fn default() -> Self {
        Self {
            presets_dir: PathBuf::from("assets/presets"),
        }
    }
}

impl Plugin for GrassWindInspectorPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(InspectorState::new(self.presets_dir.clone()))
            .init_resource::<PickedBlade>()
            .init_resource::<PluginTiming>()
            .add_systems(PostUpdate, start_timing.before(GrassWindSystems::Winds))
            .add_systems(PostUpdate, stop_timing.after(GrassWindSystems::Attachments))
            .add_systems(Update, pick_blade)
            .add_systems(EguiPrimaryContextPass, panel);
    }

    fn finish(&self, app: &mut App) {
        check_plugins(app);
    }
}

/// Fails at start-up, saying what to add, when a plugin the panel needs is missing.
fn check_plugins(app: &App) {
    if !app.is_plugin_added::<EguiPlugin>() {
        panic!(
            "GrassWindInspectorPlugin needs bevy_egui's EguiPlugin: add `app.add_plugins(bevy_egui::EguiPlugin::default())`"
        );
    }
    if !app.is_plugin_added::<bevy_grass_wind::GrassWindPlugin>() {
        panic!(
            "GrassWindInspectorPlugin needs GrassWindPlugin: add `app.add_plugins(bevy_grass_wind::GrassWindPlugin::default())`"
        );
    }
}

/// Which blades the Blades section changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BladeTarget {
    /// Every blade.
    #[default]
    All,
    /// The blades drawn in the same patch as the picked blade.
    Field,
    /// The picked blade alone.
    Picked,
}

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

fn start_timing(mut timing: ResMut<PluginTiming>) {
    timing.started = Some(Instant::now());
}

fn stop_timing(mut timing: ResMut<PluginTiming>) {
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
    /// (see [`load_preset`]).
    pub baseline: Option<GrassPreset>,
    /// Seconds of ω shown in the plot.
    pub plot_seconds: f64,
}

impl InspectorState {
    fn new(presets_dir: PathBuf) -> Self {
        Self {
            presets_dir,
            target: BladeTarget::All,
            blade: Blade::new(0.7, 6),
            save_name: "my-preset".into(),
            status: None,
            baseline: None,
            plot_seconds: 8.0,
        }
    }
}

/// The wind's direction as a compass angle in degrees: 0 along +X, 90 along +Z.
pub fn direction_degrees(wind: &WindModel) -> f64 {
    f64::from(wind.direction.z.atan2(wind.direction.x).to_degrees())
}

/// Points the wind at `degrees` (0 along +X, 90 along +Z), keeping it horizontal.
pub fn set_direction_degrees(wind: &mut WindModel, degrees: f64) {
    let r = degrees.to_radians() as f32;
    wind.direction = Vec3::new(r.cos(), 0.0, r.sin());
}

/// Gives `blade`'s height, segments, influence and stiffness to the blades `target`
/// names (`picked`: the picked blade, for `Field` and `Picked`). Returns how many
/// blades changed.
pub fn apply_blade_settings(
    world: &mut World,
    target: BladeTarget,
    picked: Option<Entity>,
    blade: &Blade,
) -> usize {
    let field = picked.and_then(|p| world.get::<InPatch>(p).map(|i| i.0));
    let mut q = world.query::<(Entity, &mut Blade, Option<&InPatch>)>();
    let mut changed = 0;
    for (entity, mut b, patch) in q.iter_mut(world) {
        let chosen = match target {
            BladeTarget::All => true,
            BladeTarget::Field => field.is_some() && patch.map(|p| p.0) == field,
            BladeTarget::Picked => Some(entity) == picked,
        };
        if chosen && *b != *blade {
            *b = blade.clone();
            changed += 1;
        }
    }
    changed
}

/// The wind's time now, as the plugin computes it from its clock.
pub fn wind_time(world: &World) -> f64 {
    let elapsed = world.resource::<Time<Virtual>>().elapsed_secs_f64();
    match *world.resource::<GrassClock>() {
        GrassClock::Game => elapsed,
        GrassClock::Offset(o) => elapsed + o,
        GrassClock::Manual(t) => t,
    }
}

/// Moves the wind's time to `t` (pause and speed still apply from there).
pub fn scrub_to(world: &mut World, t: f64) {
    let elapsed = world.resource::<Time<Virtual>>().elapsed_secs_f64();
    let mut clock = world.resource_mut::<GrassClock>();
    *clock = match *clock {
        GrassClock::Manual(_) => GrassClock::Manual(t),
        _ => GrassClock::Offset(t - elapsed),
    };
}

/// Moves the wind's time on by `dt` seconds: one step while paused.
pub fn step_time(world: &mut World, dt: f64) {
    let t = wind_time(world);
    scrub_to(world, t + dt);
}

/// The `.ron` files of `dir`, sorted.
pub fn preset_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    files.sort();
    files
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

/// Loads the preset file at `path` and applies it; on error nothing changes. Returns
/// the settings in use before it, which applied again revert the load.
pub fn load_preset(world: &mut World, path: &Path) -> Result<GrassPreset, PresetError> {
    let preset = GrassPreset::load_file(path)?;
    let before = GrassPreset::capture(world, BladeSettings::default());
    preset.apply(world);
    Ok(before)
}

/// Writes the world's global winds and `blades` to `path`.
pub fn save_preset(
    world: &mut World,
    path: &Path,
    blades: BladeSettings,
) -> Result<(), PresetError> {
    GrassPreset::capture(world, blades).save_file(path)
}

/// Picks the blade whose root is nearest to where a left click hits the ground
/// (within half a unit), unless egui has the pointer.
fn pick_blade(
    buttons: Res<ButtonInput<MouseButton>>,
    windows: Query<&Window, With<PrimaryWindow>>,
    cameras: Query<(&Camera, &GlobalTransform)>,
    mut egui: Query<&mut EguiContext, With<PrimaryEguiContext>>,
    blades: Query<(Entity, &GlobalTransform), With<Blade>>,
    mut picked: ResMut<PickedBlade>,
) {
    if !buttons.just_pressed(MouseButton::Left) {
        return;
    }
    if egui
        .iter_mut()
        .any(|mut c| c.get_mut().egui_wants_pointer_input())
    {
        return;
    }
    let Some(cursor) = windows.iter().find_map(Window::cursor_position) else {
        return;
    };
    let Some(ray) = cameras
        .iter()
        .find_map(|(camera, transform)| camera.viewport_to_world(transform, cursor).ok())
    else {
        return;
    };
    let Some(distance) = ray.intersect_plane(Vec3::ZERO, InfinitePlane3d::new(Vec3::Y)) else {
        return;
    };
    let hit = ray.get_point(distance);
    picked.0 = blades
        .iter()
        .map(|(e, t)| (e, t.translation().distance_squared(hit)))
        .filter(|&(_, d)| d < 0.25)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(e, _)| e);
}

fn panel(world: &mut World) {
    let ctx = {
        let mut q = world.query_filtered::<&mut EguiContext, With<PrimaryEguiContext>>();
        match q.iter_mut(world).next() {
            Some(mut c) => c.get_mut().clone(),
            None => return,
        }
    };
    let Some(mut state) = world.remove_resource::<InspectorState>() else {
        return;
    };
    egui::Window::new("Grass & wind")
        .default_width(380.0)
        .default_pos([10.0, 60.0])
        .vscroll(true)
        .show(&ctx, |ui| {
            egui::CollapsingHeader::new("Wind")
                .default_open(true)
                .show(ui, |ui| wind_section(ui, world));
            egui::CollapsingHeader::new("Blades")
                .show(ui, |ui| blades_section(ui, world, &mut state));
            egui::CollapsingHeader::new("Time")
                .default_open(true)
                .show(ui, |ui| time_section(ui, world));
            egui::CollapsingHeader::new("Plots")
                .default_open(true)
                .show(ui, |ui| plots_section(ui, world, &state));
            egui::CollapsingHeader::new("Stats").show(ui, |ui| stats_section(ui, world));
            egui::CollapsingHeader::new("Presets")
                .show(ui, |ui| presets_section(ui, world, &mut state));
        });
    world.insert_resource(state);
}

fn wind_section(ui: &mut egui::Ui, world: &mut World) {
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

fn influence_controls(ui: &mut egui::Ui, influence: &mut Influence) {
    let p = match *influence {
        Influence::Linear => 2.0,
        Influence::Power(p) | Influence::PowerPlusLinear(p) => p,
    };
    egui::ComboBox::from_label("influence")
        .selected_text(match influence {
            Influence::Linear => "S",
            Influence::Power(_) => "S^p",
            Influence::PowerPlusLinear(_) => "S^p + S",
        })
        .show_ui(ui, |ui| {
            ui.selectable_value(influence, Influence::Linear, "S");
            ui.selectable_value(influence, Influence::Power(p), "S^p");
            ui.selectable_value(influence, Influence::PowerPlusLinear(p), "S^p + S");
        });
    if let Influence::Power(p) | Influence::PowerPlusLinear(p) = influence {
        ui.add(egui::Slider::new(p, 0.1..=6.0).text("p"));
    }
}

fn blades_section(ui: &mut egui::Ui, world: &mut World, state: &mut InspectorState) {
    let picked = world.resource::<PickedBlade>().0;
    ui.horizontal(|ui| {
        ui.radio_value(&mut state.target, BladeTarget::All, "every blade");
        ui.radio_value(&mut state.target, BladeTarget::Field, "picked field");
        ui.radio_value(&mut state.target, BladeTarget::Picked, "picked blade");
    });
    match picked {
        Some(e) => ui.label(format!(
            "picked: {e} (click a blade's root to pick another)"
        )),
        None => ui.label("click a blade's root in the scene to pick it"),
    };
    let before = state.blade.clone();
    ui.add(egui::Slider::new(&mut state.blade.height, 0.05..=3.0).text("height"));
    ui.add(egui::Slider::new(&mut state.blade.segments, 1..=32).text("segments"));
    influence_controls(ui, &mut state.blade.influence);
    ui.add(egui::Slider::new(&mut state.blade.stiffness, 0.05..=1.0).text("stiffness"));
    let apply_now = ui.button("apply").clicked() || state.blade != before;
    if apply_now {
        let n = apply_blade_settings(world, state.target, picked, &state.blade);
        ui.label(format!("{n} blades changed"));
    }
}

fn time_section(ui: &mut egui::Ui, world: &mut World) {
    let mut time = world.resource_mut::<Time<Virtual>>();
    let mut paused = time.is_paused();
    let mut speed = time.relative_speed_f64();
    ui.horizontal(|ui| {
        if ui.checkbox(&mut paused, "paused").changed() {
            if paused {
                time.pause();
            } else {
                time.unpause();
            }
        }
        if ui
            .add(egui::Slider::new(&mut speed, 0.0..=4.0).text("speed"))
            .changed()
        {
            time.set_relative_speed_f64(speed);
        }
    });
    let mut t = wind_time(world);
    let lo = (t - 30.0).min(0.0);
    let hi = t.max(60.0) + 30.0;
    if ui
        .add(egui::Slider::new(&mut t, lo..=hi).text("wind time (s)"))
        .changed()
    {
        scrub_to(world, t);
    }
    if ui.button("step one frame").clicked() {
        step_time(world, 1.0 / 60.0);
    }
}

fn plots_section(ui: &mut egui::Ui, world: &mut World, state: &InspectorState) {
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
        Plot::new("omega")
            .height(140.0)
            .legend(Legend::default())
            .include_y(-1.0)
            .include_y(1.0)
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

fn stats_section(ui: &mut egui::Ui, world: &mut World) {
    let mut q = world.query::<&BladePose>();
    let (blades, segments) = q
        .iter(world)
        .fold((0usize, 0usize), |(b, s), p| (b + 1, s + p.segment_count()));
    let timing = world.resource::<PluginTiming>().smoothed;
    let frame = world.resource::<Time<Real>>().delta_secs_f64();
    let winds = world.resource::<WindFrame>().winds().len();
    ui.label(format!("blades: {blades} on the CPU, 0 on the GPU"));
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

fn presets_section(ui: &mut egui::Ui, world: &mut World, state: &mut InspectorState) {
    ui.label(format!("folder: {}", state.presets_dir.display()));
    for path in preset_files(&state.presets_dir) {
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
