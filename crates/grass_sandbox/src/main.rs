//! `grass-sandbox`: a lit field of grass in the wind, with flowers on some tips, a fan
//! you can switch on and off, and gusts fired with a key. Every feature of the plugin
//! shows here.
//!
//! `grass-sandbox --screenshot out.png` renders a few frames and saves a PNG; with no
//! display it renders offscreen.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use bevy::app::ScheduleRunnerPlugin;
use bevy::camera::RenderTarget;
use bevy::diagnostic::{DiagnosticsStore, FrameTimeDiagnosticsPlugin};
use bevy::input::mouse::{AccumulatedMouseMotion, AccumulatedMouseScroll};
use bevy::light::CascadeShadowConfigBuilder;
use bevy::prelude::*;
use bevy::render::render_resource::{PipelineCache, TextureFormat};
use bevy::render::view::screenshot::{Screenshot, save_to_disk};
use bevy::render::{Render, RenderApp, RenderSystems};
use bevy::time::TimeUpdateStrategy;
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use bevy_egui::EguiPlugin;
use bevy_egui::input::egui_wants_any_keyboard_input;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::presets::GrassPreset;
use bevy_grass_wind::render::{BladeLook, GrassPatch, GrassRenderPlugin, Scatter};
use bevy_grass_wind_inspector::GrassWindInspectorPlugin;
use clap::Parser;

/// A field of grass in the wind.
#[derive(Debug, Parser)]
#[command(name = "grass-sandbox", version, about)]
struct Args {
    /// Number of blades in the field.
    #[arg(long, value_name = "N", default_value = "6000", value_parser = parse_blades)]
    blades: usize,
    /// The wind's time at start, in seconds (may be negative).
    #[arg(long, value_name = "T", default_value = "0", allow_hyphen_values = true,
          value_parser = parse_time)]
    start_time: f64,
    /// Start with time paused (P toggles).
    #[arg(long)]
    paused: bool,
    /// Render `--frames` frames, save a PNG here and exit. Offscreen when there is no
    /// display (or with `--offscreen`).
    #[arg(long, value_name = "PATH")]
    screenshot: Option<PathBuf>,
    /// Frames to render before the screenshot (1/60 s of wind time each).
    #[arg(long, value_name = "K", default_value = "10", value_parser = parse_frames)]
    frames: u32,
    /// With `--screenshot`, render offscreen even when a display is present.
    #[arg(long)]
    offscreen: bool,
    /// Apply this preset (RON, as in `assets/presets/`) at start.
    #[arg(long, value_name = "FILE")]
    preset: Option<PathBuf>,
    /// Start with the tuning panel closed.
    #[arg(long)]
    no_panel: bool,
}

fn parse_blades(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(n) if n <= 1_000_000 => Ok(n),
        _ => Err(format!(
            "blades = {s} is invalid: must be an integer in 0..=1000000"
        )),
    }
}

fn parse_time(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(t) if t.is_finite() => Ok(t),
        _ => Err(format!(
            "start-time = {s} is invalid: must be a finite number"
        )),
    }
}

fn parse_frames(s: &str) -> Result<u32, String> {
    match s.parse::<u32>() {
        Ok(k) if (1..=100_000).contains(&k) => Ok(k),
        _ => Err(format!(
            "frames = {s} is invalid: must be an integer in 1..=100000"
        )),
    }
}

const WIDTH: u32 = 1280;
const HEIGHT: u32 = 720;
const HELP: &str = "drag: orbit | wheel: zoom | WASD: move | G: gust | F: fan on/off | P: pause | [ ]: slower/faster | Esc: quit";

/// The presets folder: the workspace's when run from it, else `assets/presets`.
fn presets_dir() -> PathBuf {
    let here = PathBuf::from("assets/presets");
    if here.is_dir() {
        return here;
    }
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/presets")
}

fn has_display() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}

/// Whether a Vulkan driver is installed (its ICD manifest), or one is named by hand.
fn has_vulkan_driver() -> bool {
    if ["VK_ICD_FILENAMES", "VK_DRIVER_FILES"]
        .iter()
        .any(|v| std::env::var_os(v).is_some())
    {
        return true;
    }
    [
        "/usr/share/vulkan/icd.d",
        "/etc/vulkan/icd.d",
        "/usr/local/share/vulkan/icd.d",
    ]
    .iter()
    .filter_map(|d| std::fs::read_dir(d).ok())
    .flatten()
    .flatten()
    .any(|e| e.path().extension().is_some_and(|x| x == "json"))
}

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
    if !has_vulkan_driver() {
        eprintln!(
            "error: no graphics adapter: no Vulkan driver is installed. On Debian, `apt-get install mesa-vulkan-drivers libvulkan1` gives a software one (lavapipe)."
        );
        return ExitCode::from(2);
    }
    let offscreen = args.screenshot.is_some() && (args.offscreen || !has_display());
    if args.screenshot.is_none() && !has_display() {
        eprintln!(
            "error: no display (DISPLAY and WAYLAND_DISPLAY are unset): run it on a desktop, under `xvfb-run -a`, or render a picture with `grass-sandbox --screenshot out.png`."
        );
        return ExitCode::from(2);
    }
    let mut app = App::new();
    if offscreen {
        app.add_plugins(
            DefaultPlugins
                .set(WindowPlugin {
                    primary_window: None,
                    exit_condition: ExitCondition::DontExit,
                    ..default()
                })
                .disable::<WinitPlugin>(),
        )
        .add_plugins(ScheduleRunnerPlugin::run_loop(Duration::ZERO));
    } else {
        app.add_plugins(DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window {
                title: "grass-sandbox: grass in the wind".into(),
                resolution: (WIDTH, HEIGHT).into(),
                ..default()
            }),
            ..default()
        }));
    }
    app.add_plugins((
        GrassWindPlugin::default(),
        GrassRenderPlugin,
        FrameTimeDiagnosticsPlugin::default(),
    ));
    if !args.no_panel {
        app.add_plugins((
            EguiPlugin::default(),
            GrassWindInspectorPlugin {
                presets_dir: presets_dir(),
            },
        ));
    }
    if let Some(preset) = preset {
        app.add_systems(
            Startup,
            (move |world: &mut World| preset.apply(world)).after(setup),
        );
    }
    app.insert_resource(ClearColor(Color::srgb(0.53, 0.72, 0.92)))
        .insert_resource(GrassClock::Offset(args.start_time))
        .insert_resource(Sandbox {
            blades: args.blades,
            offscreen,
        })
        .init_resource::<OrbitCamera>()
        .add_systems(Startup, setup)
        .add_systems(
            Update,
            (
                (orbit_camera, keys, fire_gusts).run_if(not(egui_wants_any_keyboard_input)),
                grow_gusts,
                spin_fan,
                frame_time_readout,
            ),
        );
    if args.paused {
        app.add_systems(Startup, |mut time: ResMut<Time<Virtual>>| time.pause());
    }
    if let Some(path) = args.screenshot {
        // Screenshots step time by exactly 1/60 s a frame, so a picture shows the wind
        // at start-time + frames/60 s whatever the machine's speed. Time stands still
        // until the renderer has compiled its pipelines (slow on a software driver), so
        // the counted frames are drawn in full.
        let ready = RenderReady::default();
        app.sub_app_mut(RenderApp)
            .insert_resource(ready.clone())
            .add_systems(Render, watch_pipelines.in_set(RenderSystems::Cleanup));
        app.insert_resource(ready)
            .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
                1.0 / 60.0,
            )))
            .insert_resource(ScreenshotPlan {
                path,
                frames: args.frames,
                frame: 0,
                taken: false,
                waited: 0,
                warming: 0,
                paused: args.paused,
            })
            .add_systems(Last, take_screenshot);
    }
    match app.run() {
        AppExit::Success => ExitCode::SUCCESS,
        AppExit::Error(code) => ExitCode::from(code.get()),
    }
}

#[derive(Resource)]
struct Sandbox {
    blades: usize,
    offscreen: bool,
}

#[derive(Resource)]
struct OrbitCamera {
    focus: Vec3,
    yaw: f32,
    pitch: f32,
    distance: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            focus: Vec3::new(0.0, 0.3, 0.0),
            yaw: -0.6,
            pitch: 0.32,
            distance: 11.0,
        }
    }
}

impl OrbitCamera {
    fn transform(&self) -> Transform {
        let rotation = Quat::from_euler(EulerRot::YXZ, self.yaw, -self.pitch, 0.0);
        let eye = self.focus + rotation * Vec3::new(0.0, 0.0, self.distance);
        Transform::from_translation(eye).looking_at(self.focus, Vec3::Y)
    }
}

#[derive(Component)]
struct MainCamera;

#[derive(Component)]
struct Fan;

#[derive(Component)]
struct FanRotor;

#[derive(Component)]
struct Gust {
    age: f32,
}

#[derive(Component)]
struct FrameTimeText;

#[derive(Resource)]
struct GustLook {
    mesh: Handle<Mesh>,
    material: Handle<StandardMaterial>,
}

fn setup(
    mut commands: Commands,
    sandbox: Res<Sandbox>,
    orbit: Res<OrbitCamera>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut images: ResMut<Assets<Image>>,
) {
    // Camera: to the window, or offscreen to an image the screenshot reads.
    let mut camera = commands.spawn((Camera3d::default(), orbit.transform(), MainCamera));
    let mut offscreen = None;
    if sandbox.offscreen {
        let image = Image::new_target_texture(
            WIDTH,
            HEIGHT,
            TextureFormat::Rgba8Unorm,
            Some(TextureFormat::Rgba8UnormSrgb),
        );
        let handle = images.add(image);
        camera.insert(RenderTarget::Image(handle.clone().into()));
        offscreen = Some(handle);
    }
    let camera = camera.id();
    if let Some(handle) = offscreen {
        commands.insert_resource(OffscreenTarget(handle));
    }

    // Sun with shadows, and sky light.
    commands.spawn((
        DirectionalLight {
            illuminance: 12_000.0,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(6.0, 12.0, 4.0).looking_at(Vec3::ZERO, Vec3::Y),
        CascadeShadowConfigBuilder {
            maximum_distance: 40.0,
            first_cascade_far_bound: 8.0,
            ..default()
        }
        .build(),
    ));
    commands.insert_resource(GlobalAmbientLight {
        color: Color::srgb(0.75, 0.85, 1.0),
        brightness: 350.0,
        ..default()
    });

    // Ground.
    commands.spawn((
        Mesh3d(meshes.add(Plane3d::default().mesh().size(80.0, 80.0))),
        MeshMaterial3d(materials.add(StandardMaterial {
            base_color: Color::srgb(0.23, 0.19, 0.11),
            perceptual_roughness: 0.95,
            ..default()
        })),
    ));

    // The global wind: the model's, with gusts that travel across the field.
    commands.spawn(
        Wind::default()
            .with_direction(Vec3::new(1.0, 0.0, 0.35))
            .with_wave_speed(6.0),
    );

    // The field.
    let patch = commands.spawn(GrassPatch::default()).id();
    let side = (sandbox.blades as f32 / 120.0).sqrt().clamp(2.0, 60.0);
    let blades = Scatter {
        count: sandbox.blades,
        half_extents: Vec2::splat(side),
        seed: 7,
        look: BladeLook {
            width: 0.045,
            ..default()
        },
        ..default()
    }
    .spawn(&mut commands, patch, Vec3::ZERO);

    // Flowers on some tips.
    let petal = meshes.add(
        Sphere::new(0.035)
            .mesh()
            .ico(1)
            .unwrap_or_else(|_| Sphere::new(0.035).into()),
    );
    let colors = [
        Color::srgb(0.95, 0.85, 0.2),
        Color::srgb(0.95, 0.95, 0.95),
        Color::srgb(0.85, 0.3, 0.55),
    ];
    let flower_materials: Vec<_> = colors
        .iter()
        .map(|&c| {
            materials.add(StandardMaterial {
                base_color: c,
                ..default()
            })
        })
        .collect();
    for (k, &blade) in blades.iter().enumerate().step_by(97) {
        commands.spawn((
            BladeAttachment::tip(blade),
            Mesh3d(petal.clone()),
            MeshMaterial3d(flower_materials[k % flower_materials.len()].clone()),
        ));
    }

    // A fan at the edge of the field, blowing along +Z through a box of 3 × 8.
    let housing = materials.add(StandardMaterial {
        base_color: Color::srgb(0.3, 0.32, 0.36),
        metallic: 0.6,
        ..default()
    });
    let fan_at = Vec3::new(-side * 0.45, 0.0, -side * 0.5);
    commands
        .spawn((
            Fan,
            Wind::steady(0.85)
                .with_direction(Vec3::Z)
                .with_region(WindRegion::cuboid(Vec3::new(1.5, 3.0, 5.0), 1.0)),
            Transform::from_translation(fan_at + Vec3::new(0.0, 0.0, 5.0)),
            Visibility::default(),
        ))
        .with_children(|fan| {
            fan.spawn((
                Mesh3d(meshes.add(Cuboid::new(0.3, 1.4, 0.3))),
                MeshMaterial3d(housing.clone()),
                Transform::from_xyz(0.0, 0.7, -5.2),
            ));
            fan.spawn((
                FanRotor,
                Mesh3d(meshes.add(Cuboid::new(1.6, 0.12, 0.04))),
                MeshMaterial3d(housing.clone()),
                Transform::from_xyz(0.0, 1.2, -5.0),
            ));
        });

    commands.insert_resource(GustLook {
        mesh: meshes.add(Torus::new(0.95, 1.0)),
        material: materials.add(StandardMaterial {
            base_color: Color::srgba(1.0, 1.0, 1.0, 0.35),
            alpha_mode: AlphaMode::Blend,
            unlit: true,
            ..default()
        }),
    });

    // Help line and frame time.
    commands
        .spawn((
            Node {
                position_type: PositionType::Absolute,
                left: Val::Px(10.0),
                top: Val::Px(8.0),
                flex_direction: FlexDirection::Column,
                ..default()
            },
            UiTargetCamera(camera),
        ))
        .with_children(|ui| {
            ui.spawn((
                Text::new(HELP),
                TextFont::from_font_size(15.0),
                TextColor(Color::WHITE),
            ));
            ui.spawn((
                FrameTimeText,
                Text::new(format!("{} blades", sandbox.blades)),
                TextFont::from_font_size(15.0),
                TextColor(Color::WHITE),
            ));
        });
}

#[derive(Resource)]
struct OffscreenTarget(Handle<Image>);

fn orbit_camera(
    mut orbit: ResMut<OrbitCamera>,
    buttons: Res<ButtonInput<MouseButton>>,
    keys: Res<ButtonInput<KeyCode>>,
    motion: Res<AccumulatedMouseMotion>,
    scroll: Res<AccumulatedMouseScroll>,
    real: Res<Time<Real>>,
    mut cameras: Query<&mut Transform, With<MainCamera>>,
) {
    let dt = real.delta_secs();
    if buttons.pressed(MouseButton::Left) || buttons.pressed(MouseButton::Right) {
        orbit.yaw -= motion.delta.x * 0.005;
        orbit.pitch = (orbit.pitch + motion.delta.y * 0.005).clamp(0.05, 1.45);
    }
    orbit.distance = (orbit.distance * (1.0 - scroll.delta.y * 0.1)).clamp(1.5, 80.0);
    let forward = Vec3::new(-orbit.yaw.sin(), 0.0, -orbit.yaw.cos());
    let right = Vec3::new(-forward.z, 0.0, forward.x);
    let mut step = Vec3::ZERO;
    for (key, dir) in [
        (KeyCode::KeyW, forward),
        (KeyCode::ArrowUp, forward),
        (KeyCode::KeyS, -forward),
        (KeyCode::ArrowDown, -forward),
        (KeyCode::KeyD, right),
        (KeyCode::ArrowRight, right),
        (KeyCode::KeyA, -right),
        (KeyCode::ArrowLeft, -right),
    ] {
        if keys.pressed(key) {
            step += dir;
        }
    }
    let speed = orbit.distance * 0.6;
    orbit.focus += step.normalize_or_zero() * speed * dt;
    if keys.pressed(KeyCode::KeyQ) {
        orbit.yaw += dt;
    }
    if keys.pressed(KeyCode::KeyE) {
        orbit.yaw -= dt;
    }
    if orbit.is_changed() {
        for mut t in &mut cameras {
            *t = orbit.transform();
        }
    }
}

fn keys(
    keys: Res<ButtonInput<KeyCode>>,
    mut time: ResMut<Time<Virtual>>,
    mut fans: Query<&mut Wind, With<Fan>>,
    mut exit: MessageWriter<AppExit>,
) {
    if keys.just_pressed(KeyCode::KeyP) {
        if time.is_paused() {
            time.unpause();
        } else {
            time.pause();
        }
    }
    if keys.just_pressed(KeyCode::BracketLeft) {
        let speed = (time.relative_speed_f64() * 0.5).max(1.0 / 16.0);
        time.set_relative_speed_f64(speed);
    }
    if keys.just_pressed(KeyCode::BracketRight) {
        let speed = (time.relative_speed_f64() * 2.0).min(16.0);
        time.set_relative_speed_f64(speed);
    }
    if keys.just_pressed(KeyCode::KeyF) {
        for mut fan in &mut fans {
            fan.strength = if fan.strength > 0.0 { 0.0 } else { 1.0 };
        }
    }
    if keys.just_pressed(KeyCode::Escape) {
        exit.write(AppExit::Success);
    }
}

/// G fires a radial gust at the camera's focus: a blast that grows and fades.
fn fire_gusts(
    mut commands: Commands,
    keys: Res<ButtonInput<KeyCode>>,
    orbit: Res<OrbitCamera>,
    look: Res<GustLook>,
) {
    if keys.just_pressed(KeyCode::KeyG) {
        commands.spawn((
            Gust { age: 0.0 },
            Wind::steady(1.0).with_region(WindRegion::sphere(0.5, 0.4).radial()),
            Transform::from_translation(orbit.focus.with_y(0.0)),
            Mesh3d(look.mesh.clone()),
            MeshMaterial3d(look.material.clone()),
        ));
    }
}

fn grow_gusts(
    mut commands: Commands,
    time: Res<Time>,
    mut gusts: Query<(Entity, &mut Gust, &mut Wind, &mut Transform)>,
) {
    const LIFE: f32 = 1.6;
    for (entity, mut gust, mut wind, mut transform) in &mut gusts {
        gust.age += time.delta_secs();
        if gust.age > LIFE {
            commands.entity(entity).despawn();
            continue;
        }
        let k = gust.age / LIFE;
        let radius = 0.5 + 6.0 * k;
        wind.region = Some(WindRegion::sphere(radius, radius * 0.6).radial());
        wind.strength = f64::from(1.0 - k * k);
        transform.scale = Vec3::new(radius, 1.0, radius);
    }
}

fn spin_fan(
    time: Res<Time>,
    fans: Query<&Wind, With<Fan>>,
    mut rotors: Query<&mut Transform, With<FanRotor>>,
) {
    let on = fans.iter().any(|w| w.strength > 0.0);
    if on {
        for mut t in &mut rotors {
            t.rotate_local_z(time.delta_secs() * 14.0);
        }
    }
}

fn frame_time_readout(
    diagnostics: Res<DiagnosticsStore>,
    sandbox: Res<Sandbox>,
    time: Res<Time<Virtual>>,
    clock: Res<GrassClock>,
    mut texts: Query<&mut Text, With<FrameTimeText>>,
) {
    let ms = diagnostics
        .get(&FrameTimeDiagnosticsPlugin::FRAME_TIME)
        .and_then(|d| d.smoothed())
        .unwrap_or(0.0);
    let t = match *clock {
        GrassClock::Manual(t) => t,
        GrassClock::Offset(o) => time.elapsed_secs_f64() + o,
        GrassClock::Game => time.elapsed_secs_f64(),
    };
    let state = if time.is_paused() { " (paused)" } else { "" };
    for mut text in &mut texts {
        text.0 = format!(
            "{} blades | frame {ms:.1} ms | wind time {t:.2} s x{:.2}{state}",
            sandbox.blades,
            time.relative_speed_f64()
        );
    }
}

#[derive(Resource)]
struct ScreenshotPlan {
    path: PathBuf,
    frames: u32,
    frame: u32,
    taken: bool,
    waited: u32,
    warming: u32,
    paused: bool,
}

/// Set by the render world once no pipeline has been waiting to compile for a few
/// frames.
#[derive(Resource, Clone, Default)]
struct RenderReady(Arc<AtomicBool>);

fn watch_pipelines(cache: Res<PipelineCache>, ready: Res<RenderReady>, mut calm: Local<u32>) {
    if cache.waiting_pipelines().next().is_none() {
        *calm += 1;
    } else {
        *calm = 0;
    }
    ready.0.store(*calm >= 3, Ordering::Relaxed);
}

/// After `frames` frames, capture the camera's view and exit once it is written.
fn take_screenshot(
    mut commands: Commands,
    mut plan: ResMut<ScreenshotPlan>,
    ready: Res<RenderReady>,
    mut time: ResMut<Time<Virtual>>,
    target: Option<Res<OffscreenTarget>>,
    mut exit: MessageWriter<AppExit>,
) {
    if plan.frame == 0 && plan.warming < 1200 && !ready.0.load(Ordering::Relaxed) {
        // Still compiling pipelines: hold the wind's time.
        plan.warming += 1;
        time.pause();
        return;
    }
    if plan.frame == 0 && !plan.paused {
        time.unpause();
    }
    plan.frame += 1;
    if !plan.taken && plan.frame >= plan.frames {
        let shot = match &target {
            Some(target) => Screenshot::image(target.0.clone()),
            None => Screenshot::primary_window(),
        };
        let _ = std::fs::remove_file(&plan.path);
        commands
            .spawn(shot)
            .observe(save_to_disk(plan.path.clone()));
        plan.taken = true;
    } else if plan.taken {
        plan.waited += 1;
        if plan.path.exists() {
            // The file appears when it is written; one more frame lets the writer finish.
            if plan.waited > 2 {
                exit.write(AppExit::Success);
            }
        } else if plan.waited > 600 {
            error!("the screenshot was not written after 600 frames");
            exit.write(AppExit::from_code(3));
        }
    }
}
