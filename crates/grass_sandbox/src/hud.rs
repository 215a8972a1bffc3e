//! The help line and the frame-time readout over the scene, and the keys for time
//! (P, [ and ]) and for quitting (Esc).

use bevy::diagnostic::{DiagnosticsStore, FrameTimeDiagnosticsPlugin};
use bevy::prelude::*;
use bevy_grass_wind::WindFrame;

use crate::camera::{MainCamera, keyboard_is_free};
use crate::scene::Sandbox;

const HELP: &str = "drag: orbit | wheel: zoom | WASD: move | G: gust | F: fan on/off | M (held): mow | P: pause | [ ]: slower/faster | Esc: quit";

/// The text over the scene and the keys for time.
pub struct HudPlugin;

impl Plugin for HudPlugin {
    fn build(&self, app: &mut App) {
        app.add_plugins(FrameTimeDiagnosticsPlugin::default())
            .add_systems(PostStartup, spawn_hud)
            .add_systems(
                Update,
                (time_keys.run_if(keyboard_is_free), frame_time_readout),
            );
    }
}

#[derive(Component)]
struct FrameTimeText;

/// The help line and the readout, drawn over the main camera's view.
fn spawn_hud(
    mut commands: Commands,
    sandbox: Res<Sandbox>,
    camera: Single<Entity, With<MainCamera>>,
) {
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
            UiTargetCamera(*camera),
        ))
        .with_children(|ui| {
            ui.spawn((
                Text::new(HELP),
                TextFont::from_font_size(15.0),
                TextColor(Color::WHITE),
            ));
            ui.spawn((
                FrameTimeText,
                Text::new(format!("{} blades on the GPU", grouped(sandbox.blades))),
                TextFont::from_font_size(15.0),
                TextColor(Color::WHITE),
            ));
        });
}
/// P pauses, [ and ] halve and double the speed of time, Esc quits.
fn time_keys(
    keys: Res<ButtonInput<KeyCode>>,
    mut time: ResMut<Time<Virtual>>,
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
    if keys.just_pressed(KeyCode::Escape) {
        exit.write(AppExit::Success);
    }
}

/// The wall clock's time between frames, smoothed: what a frame really took, also when
/// the app's clock is stepped by hand (screenshots step it by 1/60 s a frame, so Bevy's
/// frame-time diagnostic reads 16.7 ms there whatever a frame took).
#[derive(Default)]
struct WallClock {
    last: Option<std::time::Instant>,
    smoothed_ms: Option<f64>,
}

impl WallClock {
    fn tick(&mut self) -> Option<f64> {
        let now = std::time::Instant::now();
        if let Some(last) = self.last.replace(now) {
            let ms = now.duration_since(last).as_secs_f64() * 1e3;
            self.smoothed_ms = Some(match self.smoothed_ms {
                Some(old) => old + (ms - old) * 0.1,
                None => ms,
            });
        }
        self.smoothed_ms
    }
}

/// `n` with its thousands apart: 4,000,000,000.
fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

fn frame_time_readout(
    diagnostics: Res<DiagnosticsStore>,
    sandbox: Res<Sandbox>,
    time: Res<Time<Virtual>>,
    frame: Res<WindFrame>,
    mut texts: Query<&mut Text, With<FrameTimeText>>,
    mut wall: Local<WallClock>,
) {
    let ms = wall.tick().unwrap_or_else(|| {
        diagnostics
            .get(&FrameTimeDiagnosticsPlugin::FRAME_TIME)
            .and_then(|d| d.smoothed())
            .unwrap_or(0.0)
    });
    let t = frame.time();
    let state = if time.is_paused() { " (paused)" } else { "" };
    let style = sandbox
        .style
        .as_ref()
        .map(|(name, _)| format!("style {name} | "))
        .unwrap_or_default();
    for mut text in &mut texts {
        text.0 = format!(
            "{style}{} blades on the GPU, {} on the CPU | frame {ms:.1} ms | wind time {t:.2} s x{:.2}{state}",
            grouped(sandbox.blades),
            crate::scene::CPU_BLADES,
            time.relative_speed_f64()
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn big_counts_read_in_thousands() {
        assert_eq!(grouped(0), "0");
        assert_eq!(grouped(999), "999");
        assert_eq!(grouped(1_000), "1,000");
        assert_eq!(grouped(300_000), "300,000");
        assert_eq!(grouped(4_000_000_000), "4,000,000,000");
    }

    #[test]
    fn the_wall_clock_measures_the_time_between_frames() {
        let mut wall = WallClock::default();
        assert_eq!(wall.tick(), None, "one frame has no time between");
        std::thread::sleep(std::time::Duration::from_millis(30));
        let ms = wall.tick().expect("a time");
        assert!(ms >= 30.0, "{ms} ms");
    }
}
