//! Two clients of one game server, in one process: each runs its own Bevy app at its own
//! frame rate, spawns the same grass in another order, and takes the wind's time from
//! the server (`GrassClock::Manual`) instead of its own `Time`. Every blade's pose is
//! then the same in both, bit for bit, so a player hiding in bent grass is hidden on
//! every screen.
//!
//! ```sh
//! cargo run --example network_clock
//! ```

use std::time::Duration;

use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_grass_wind::prelude::*;

/// Server ticks the example runs (20 a second).
pub const SERVER_TICKS: u32 = 100;

fn main() {
    match run(SERVER_TICKS) {
        Ok(compared) => println!(
            "{SERVER_TICKS} server ticks: {compared} blade poses compared, every one \
             identical in both clients"
        ),
        Err(difference) => {
            eprintln!("{difference}");
            std::process::exit(1);
        }
    }
}

/// Names a blade the same way on every machine (entity ids differ between apps).
#[derive(Component, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
pub struct BladeId(pub u32);

/// A client: its own app, its own frame time, the same winds and blades as every
/// client, spawned in reverse order when `reverse` is set.
pub fn client(frame_time: Duration, reverse: bool) -> App {
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, TransformPlugin, GrassWindPlugin::default()))
        .insert_resource(TimeUpdateStrategy::ManualDuration(frame_time))
        .insert_resource(GrassClock::Manual(0.0));
    let world = app.world_mut();
    // Gusts that cross the map, and a local fan.
    world.spawn(Wind::default().with_wave_speed(5.0));
    world.spawn((
        Wind::steady(0.7)
            .with_region(WindRegion::cuboid(Vec3::new(4.0, 4.0, 2.0), 0.5))
            .with_direction(Vec3::Z),
        Transform::from_xyz(3.0, 0.0, 3.0),
    ));
    let mut ids: Vec<u32> = (0..64).collect();
    if reverse {
        ids.reverse();
    }
    for id in ids {
        let (x, z) = ((id % 8) as f32 * 0.9, (id / 8) as f32 * 0.9);
        world.spawn((
            BladeId(id),
            Blade::new(0.5 + 0.01 * id as f32, 3 + id % 6),
            Transform::from_xyz(x, 0.0, z),
        ));
    }
    app
}

/// Every blade's joints, by [`BladeId`].
pub fn poses(app: &mut App) -> Vec<(BladeId, Vec<Vec3>)> {
    let world = app.world_mut();
    let mut poses: Vec<_> = world
        .query::<(&BladeId, &BladePose)>()
        .iter(world)
        .map(|(id, pose)| (*id, pose.joints().to_vec()))
        .collect();
    poses.sort_by_key(|(id, _)| *id);
    poses
}

/// Runs two clients for `ticks` server ticks; the number of blade poses compared, or
/// the first that differs.
pub fn run(ticks: u32) -> Result<usize, String> {
    // One client at 60 frames a second, one at 45: their own `Time`s drift apart.
    let mut clients = [
        client(Duration::from_secs_f64(1.0 / 60.0), false),
        client(Duration::from_secs_f64(1.0 / 45.0), true),
    ];
    let mut compared = 0;
    for tick in 0..ticks {
        // The server's clock, as it arrives over the network: seconds since the match
        // began (`f64`, so precision holds for months of play).
        let server_time = 1_000.0 + f64::from(tick) / 20.0;
        let mut seen = Vec::new();
        for client in &mut clients {
            client.insert_resource(GrassClock::Manual(server_time));
            client.update();
            seen.push(poses(client));
        }
        let (a, b) = (&seen[0], &seen[1]);
        if a.len() != b.len() {
            return Err(format!(
                "tick {tick}: {} blades against {}",
                a.len(),
                b.len()
            ));
        }
        for ((id, ja), (_, jb)) in a.iter().zip(b) {
            let bits = |j: &[Vec3]| {
                j.iter()
                    .map(|v| v.to_array().map(f32::to_bits))
                    .collect::<Vec<_>>()
            };
            if ja.is_empty() || bits(ja) != bits(jb) {
                return Err(format!(
                    "tick {tick} (t = {server_time} s): blade {id:?} differs: {ja:?} against {jb:?}"
                ));
            }
            compared += 1;
        }
        if tick.is_multiple_of(20) {
            println!(
                "t = {server_time:.2} s  blade 0's tip at {:.5} on both clients",
                a[0].1.last().copied().unwrap_or_default()
            );
        }
    }
    Ok(compared)
}
