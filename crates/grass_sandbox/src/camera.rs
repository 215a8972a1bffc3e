//! The camera: an orbit around a focus (drag, wheel, WASD, Q/E), to the window or, for
//! screenshots without a display, to an image.

use bevy::camera::RenderTarget;
use bevy::input::mouse::{AccumulatedMouseMotion, AccumulatedMouseScroll};
use bevy::prelude::*;
use bevy::render::render_resource::TextureFormat;
use bevy_egui::input::EguiWantsInput;

/// Spawns the orbiting camera; `offscreen` renders it to an image ([`OffscreenTarget`]);
/// `walk` (m/s) moves its focus on by itself, the way it faces; `minimap` adds a
/// [`Minimap`] in the top right corner.
pub struct CameraPlugin {
    pub offscreen: bool,
    pub walk: f32,
    pub minimap: bool,
    /// The offscreen image's size (`--resolution`).
    pub size: (u32, u32),
    /// The main camera's samples (`--msaa`: 1, 2, 4 or 8).
    pub msaa: u32,
}

impl Plugin for CameraPlugin {
    fn build(&self, app: &mut App) {
        let (offscreen, minimap, size, msaa) = (self.offscreen, self.minimap, self.size, self.msaa);
        app.init_resource::<OrbitCamera>()
            .add_systems(
                Startup,
                move |mut commands: Commands,
                      orbit: Res<OrbitCamera>,
                      images: ResMut<Assets<Image>>,
                      windows: Query<&Window>| {
                    let target =
                        spawn_camera(&mut commands, &orbit, images, (offscreen, size, msaa));
                    if minimap {
                        let width = windows
                            .iter()
                            .next()
                            .map_or(size.0, |w| w.resolution.physical_width());
                        spawn_minimap(&mut commands, &orbit, target, width);
                    }
                },
            )
            .add_systems(
                Update,
                (orbit_camera.run_if(keyboard_is_free), follow_minimap).chain(),
            );
        let walk = self.walk;
        if walk > 0.0 {
            app.add_systems(
                Update,
                (move |mut orbit: ResMut<OrbitCamera>, time: Res<Time>| {
                    let forward = Vec3::new(-orbit.yaw.sin(), 0.0, -orbit.yaw.cos());
                    orbit.focus += forward * walk * time.delta_secs();
                })
                .before(orbit_camera),
            );
        }
    }
}

/// Whether the keys are the scene's: the panel (if there is one) is not typing.
pub fn keyboard_is_free(egui: Option<Res<EguiWantsInput>>) -> bool {
    egui.is_none_or(|e| !e.wants_any_keyboard_input())
}

/// The image the camera renders to when offscreen.
#[derive(Resource)]
pub struct OffscreenTarget(pub Handle<Image>);

#[derive(Resource)]
pub struct OrbitCamera {
    pub focus: Vec3,
    pub yaw: f32,
    pub pitch: f32,
    pub distance: f32,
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
    pub fn transform(&self) -> Transform {
        let rotation = Quat::from_euler(EulerRot::YXZ, self.yaw, -self.pitch, 0.0);
        let eye = self.focus + rotation * Vec3::new(0.0, 0.0, self.distance);
        Transform::from_translation(eye).looking_at(self.focus, Vec3::Y)
    }
}

#[derive(Component)]
pub struct MainCamera;

/// The main camera with `msaa` samples; the image of `size` it renders to, when
/// offscreen.
fn spawn_camera(
    commands: &mut Commands,
    orbit: &OrbitCamera,
    mut images: ResMut<Assets<Image>>,
    (offscreen, size, msaa): (bool, (u32, u32), u32),
) -> Option<Handle<Image>> {
    let samples = match msaa {
        1 => Msaa::Off,
        2 => Msaa::Sample2,
        8 => Msaa::Sample8,
        _ => Msaa::Sample4,
    };
    let mut camera = commands.spawn((Camera3d::default(), orbit.transform(), MainCamera, samples));
    if offscreen {
        let image = Image::new_target_texture(
            size.0,
            size.1,
            TextureFormat::Rgba8Unorm,
            Some(TextureFormat::Rgba8UnormSrgb),
        );
        let handle = images.add(image);
        camera.insert(RenderTarget::Image(handle.clone().into()));
        commands.insert_resource(OffscreenTarget(handle.clone()));
        return Some(handle);
    }
    None
}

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

/// A second camera, `MINIMAP` pixels square in the top right corner of the main
/// camera's target, `MINIMAP_HEIGHT` above the walker, looking down: it draws the fields
/// at half their detail (every distance of their levels of detail, fade and shadows
/// halved for it), so the grass under it costs less than the main view's.
#[derive(Component)]
pub struct Minimap;

/// The minimap's side, in pixels.
pub const MINIMAP: u32 = 280;
/// How high above the walker the minimap looks down from.
pub const MINIMAP_HEIGHT: f32 = 30.0;

fn minimap_transform(orbit: &OrbitCamera) -> Transform {
    let forward = Vec3::new(-orbit.yaw.sin(), 0.0, -orbit.yaw.cos());
    Transform::from_translation(orbit.focus + Vec3::Y * MINIMAP_HEIGHT)
        .looking_at(orbit.focus, forward)
}

/// The minimap, on the main camera's `target` (the window where `None`) of `width`
/// pixels.
fn spawn_minimap(
    commands: &mut Commands,
    orbit: &OrbitCamera,
    target: Option<Handle<Image>>,
    width: u32,
) {
    use bevy::camera::Viewport;
    let mut camera = commands.spawn((
        Camera3d::default(),
        Camera {
            order: 1,
            viewport: Some(Viewport {
                physical_position: UVec2::new(width.saturating_sub(MINIMAP + 16), 60),
                physical_size: UVec2::splat(MINIMAP),
                ..default()
            }),
            ..default()
        },
        bevy_grass_wind::field::FieldCamera { detail: 0.5 },
        minimap_transform(orbit),
        Minimap,
    ));
    if let Some(target) = target {
        camera.insert(RenderTarget::Image(target.into()));
    }
}

fn follow_minimap(orbit: Res<OrbitCamera>, mut minimap: Query<&mut Transform, With<Minimap>>) {
    if orbit.is_changed() {
        for mut t in &mut minimap {
            *t = minimap_transform(&orbit);
        }
    }
}
