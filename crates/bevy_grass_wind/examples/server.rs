//! A headless game server: the plugin without its renderer or presets, no window, no
//! blade entities. Gameplay asks the wind and a blade's pose wherever it needs them, with
//! the numbers every client draws (give clients the same clock: see `network_clock`).
//!
//! A server depends on the crate with its default features off:
//!
//! ```toml
//! bevy_grass_wind = { git = "…", default-features = false }
//! ```
//!
//! and this example builds that way too (`-p`: in the workspace, the sandbox would turn
//! the features back on):
//!
//! ```sh
//! cargo run --release -p bevy_grass_wind --example server --no-default-features
//! ```

use std::time::Duration;

use bevy::app::ScheduleRunnerPlugin;
use bevy::prelude::*;
use bevy_grass_wind::prelude::*;

/// Seconds the example runs.
pub const RUN_FOR: f64 = 5.0;

fn main() {
    App::new()
        .add_plugins(
            MinimalPlugins.set(ScheduleRunnerPlugin::run_loop(Duration::from_secs_f64(
                1.0 / 30.0,
            ))),
        )
        .add_plugins((TransformPlugin, ServerExample))
        .run();
}

/// Everything the example adds to an app that has `Time` and transforms.
pub struct ServerExample;

impl Plugin for ServerExample {
    fn build(&self, app: &mut App) {
        app.add_plugins(GrassWindPlugin::default())
            // A server ticks at its own rate and hands its time to every client.
            .insert_resource(GrassClock::Game)
            .init_resource::<Report>()
            .add_systems(Startup, setup)
            // After the plugin has built this tick's wind frame, so the answers are this
            // tick's (in `Update` they would be the last tick's).
            .add_systems(PostUpdate, gameplay.after(GrassWindSystems::Winds))
            .add_systems(Update, exit_after_run);
    }
}

/// A player walking through the field.
#[derive(Component)]
pub struct Player;

/// The tall grass a player hides in: blades this tall, in this many segments.
pub const TALL_GRASS: (f32, u32) = (1.4, 6);

/// What gameplay saw at its last question: the wind at the player and the tip of the
/// tall grass beside them.
#[derive(Resource, Default, Debug)]
pub struct Report {
    /// Ticks asked.
    pub ticks: u32,
    /// The wind's time of the question.
    pub time: f64,
    /// The wind vector at the player (horizontal, length at most 1).
    pub wind: Vec3,
    /// The tip of a tall blade rooted at the player's feet.
    pub tip: Vec3,
}

/// The weather (gusts that cross the map at 6 m/s) and a rotor's downwash around a
/// helicopter pad: the winds the clients also spawn.
pub fn setup(mut commands: Commands) {
    commands.spawn(Wind::default().with_wave_speed(6.0));
    commands.spawn((
        Wind::steady(0.9)
            .with_region(WindRegion::sphere(6.0, 2.0).with_radial(true))
            .with_strength(0.8),
        Transform::from_xyz(20.0, 0.0, 0.0),
    ));
    commands.spawn((Player, Transform::from_xyz(0.0, 0.0, 0.0)));
}

/// Walks the player toward the pad and asks where the grass beside them bends.
pub fn gameplay(
    time: Res<Time>,
    frame: Res<WindFrame>,
    mut players: Query<&mut Transform, With<Player>>,
    mut report: ResMut<Report>,
) {
    let t = frame.time();
    for mut player in &mut players {
        player.translation.x = (3.5 * time.elapsed_secs()).min(30.0);
        let feet = player.translation;
        let wind = frame.wind_at(feet, t);
        // A blade that exists only as a question: no entity, no pose stored.
        let blade = Blade::new(TALL_GRASS.0, TALL_GRASS.1);
        let pose = frame.pose_at(&blade, &GlobalTransform::from(*player), t);
        let tip = pose.tip().unwrap_or(feet);
        let lean = Vec2::new(tip.x - feet.x, tip.z - feet.z).length();
        if report.ticks.is_multiple_of(30) {
            println!(
                "t = {t:5.2} s  player at x = {:5.1}  wind ({:+.3}, {:+.3})  \
                 tall grass leans {lean:.3} m{}",
                feet.x,
                wind.x,
                wind.z,
                if lean > 0.5 { ": the player shows" } else { "" },
            );
        }
        report.ticks += 1;
        report.time = t;
        report.wind = wind;
        report.tip = tip;
    }
}

/// Ends the app after [`RUN_FOR`] seconds.
pub fn exit_after_run(time: Res<Time>, mut exit: MessageWriter<AppExit>) {
    if time.elapsed_secs_f64() >= RUN_FOR {
        exit.write(AppExit::Success);
    }
}
