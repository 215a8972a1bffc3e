//! The least a game needs: the plugin, one wind and one blade. Prints the blade's tip
//! once a second for five seconds, then exits. No window, no renderer.
//!
//! ```sh
//! cargo run --example minimal
//! ```

use std::time::Duration;

use bevy::app::ScheduleRunnerPlugin;
use bevy::prelude::*;
use bevy_grass_wind::prelude::*;

/// How long the example runs, in seconds of game time.
pub const RUN_FOR: f64 = 5.0;

fn main() {
    // A headless loop at 60 ticks a second. Bevy's `Time` follows the wall clock.
    App::new()
        .add_plugins(
            MinimalPlugins.set(ScheduleRunnerPlugin::run_loop(Duration::from_secs_f64(
                1.0 / 60.0,
            ))),
        )
        .add_plugins((TransformPlugin, MinimalExample))
        .run();
}

/// Everything the example adds to an app that has `Time` and transforms.
pub struct MinimalExample;

impl Plugin for MinimalExample {
    fn build(&self, app: &mut App) {
        app.add_plugins(GrassWindPlugin::default())
            .add_systems(Startup, setup)
            .add_systems(Update, (print_tip, exit_after_run));
    }
}

/// The blade the example prints.
#[derive(Component)]
pub struct Watched;

/// One wind (the model's: +X, strength 1, the seed's two layers of noise) and one blade,
/// 1 unit tall in 8 segments, standing at (2, 0, 3).
pub fn setup(mut commands: Commands) {
    commands.spawn(Wind::default());
    commands.spawn((
        Watched,
        Blade::new(1.0, 8),
        Transform::from_xyz(2.0, 0.0, 3.0),
    ));
}

/// Prints the tip when a new second of the wind's time has begun. The pose is the one
/// the plugin wrote in `PostUpdate` of the last tick.
pub fn print_tip(
    frame: Res<WindFrame>,
    blades: Query<&BladePose, With<Watched>>,
    mut last_second: Local<Option<i64>>,
) {
    let second = frame.time().floor() as i64;
    if *last_second == Some(second) {
        return;
    }
    for pose in &blades {
        if let Some(tip) = pose.tip() {
            *last_second = Some(second);
            println!("t = {:6.3} s  tip at {tip:.4}", frame.time());
        }
    }
}

/// Ends the app after [`RUN_FOR`] seconds.
pub fn exit_after_run(time: Res<Time>, mut exit: MessageWriter<AppExit>) {
    if time.elapsed_secs_f64() >= RUN_FOR {
        exit.write(AppExit::Success);
    }
}
