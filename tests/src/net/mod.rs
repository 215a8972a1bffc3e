//! One meadow for every player: a server and its clients through bevy_replicon's
//! in-process test transport. At every tick a client has taken, its trample map's bytes,
//! its fields' masks and 100 blades' poses equal the server's, bit for bit; a late
//! joiner converges with its first snapshot; a bad update is refused whole; past the
//! budget the nearest cells come first and the map converges once the traffic calms.

mod bytes;
mod refused;
mod udp;

use std::time::Duration;

use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_grass_wind::field::{EditAction, GrassBrush, GrassEdit, GrassField, GrassFieldEdits};
use bevy_grass_wind::grass_wind::scatter::FieldSpec;
use bevy_grass_wind::net::{GrassClientPlugin, GrassNetId, GrassReplica, GrassServerPlugin};
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::trample::{GrassCutter, GrassTrampler, TrampleMap};
use bevy_replicon::prelude::*;
use bevy_replicon::test_app::ServerTestAppExt;

use crate::field::windless_app_before;

/// Names a sampled blade the same way in every app.
#[derive(Component, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
pub(crate) struct Sample(pub u32);

/// Moves by itself on the server: a circle of `radius` around `center`, a lap in
/// `period` ticks.
#[derive(Component, Clone, Copy, Debug)]
pub(crate) struct Walk {
    pub center: Vec2,
    pub radius: f32,
    pub period: f32,
    pub phase: f32,
}

impl Walk {
    pub(crate) fn at(&self, tick: u32) -> Vec3 {
        let a = self.phase + std::f32::consts::TAU * tick as f32 / self.period;
        let p = self.center + self.radius * Vec2::new(a.cos(), a.sin());
        Vec3::new(p.x, 0.0, p.y)
    }
}

/// The server's clock at `tick`: 20 ticks a second from 1000 s.
pub(crate) fn clock(tick: u32) -> f64 {
    1_000.0 + f64::from(tick) / 20.0
}

/// An app of the grass plugins and replicon (ticking each update), with `side` (the
/// server's or the client's grass plugin).
pub(crate) fn app(side: impl Plugin) -> App {
    app_plus(side, ())
}

/// [`app`] with more plugins after the grass side's (a transport).
pub(crate) fn app_plus<M>(side: impl Plugin, more: impl bevy::app::Plugins<M>) -> App {
    let mut app = windless_app_before(
        0.0,
        (
            RepliconPlugins.set(ServerPlugin::new(PostUpdate)),
            side,
            more,
        ),
        AssetPlugin::default(),
        |_| {},
    );
    app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(
        50,
    )));
    scene(app.world_mut());
    app
}

/// What every side spawns alike: a field named 1, and 100 blades to compare.
fn scene(world: &mut World) {
    let field = GrassField {
        spec: FieldSpec {
            half_size: Vec2::new(6.0, 6.0),
            density: 20.0,
            chunk_size: 4.0,
            segments: 4,
            ..FieldSpec::default()
        },
        ..GrassField::default()
    };
    world.spawn((field, GrassNetId(1), Transform::from_xyz(0.5, 0.0, -0.25)));
    for n in 0..100u32 {
        let (x, z) = ((n % 10) as f32 * 0.6 - 3.0, (n / 10) as f32 * 0.6 - 3.0);
        world.spawn((
            Sample(n),
            Blade::new(0.4 + 0.005 * n as f32, 3 + n % 4),
            Transform::from_xyz(x, 0.0, z),
        ));
    }
}

/// A server: the walkers, a cutter and a wind with waves, all its own.
pub(crate) fn server() -> App {
    walkers(app(GrassServerPlugin))
}

/// `app` given the server's walkers, cutter and wind.
pub(crate) fn walkers(mut app: App) -> App {
    let world = app.world_mut();
    world.spawn(Wind::default().with_wave_speed(5.0));
    for (n, r) in [(0u32, 2.0f32), (1, 1.2), (2, 2.6)] {
        let walk = Walk {
            center: Vec2::new(0.5 * n as f32 - 0.5, 0.2),
            radius: r,
            period: 160.0 + 40.0 * n as f32,
            phase: n as f32,
        };
        world.spawn((
            walk,
            GrassTrampler::default(),
            Transform::from_translation(walk.at(0)),
        ));
    }
    let mower = Walk {
        center: Vec2::new(-1.0, 1.0),
        radius: 1.5,
        period: 300.0,
        phase: 0.5,
    };
    world.spawn((
        mower,
        GrassCutter::default(),
        Transform::from_translation(mower.at(0)),
    ));
    app
}

/// Runs the server's tick `tick`: its clock, its walkers, the scripted gust, wind
/// change and edits, then its update.
pub(crate) fn server_tick(server: &mut App, tick: u32) {
    let world = server.world_mut();
    world.insert_resource(GrassClock::Manual(clock(tick)));
    let mut walkers = world.query::<(&Walk, &mut Transform)>();
    for (walk, mut transform) in walkers.iter_mut(world) {
        transform.translation = walk.at(tick);
    }
    match tick {
        150 => {
            world.spawn((
                Gust,
                Wind::steady(0.9)
                    .with_region(WindRegion::sphere(3.0, 1.0))
                    .with_direction(Vec3::Z),
                Transform::from_xyz(1.0, 0.0, 1.0),
            ));
        }
        250 => {
            let mut gusts = world.query_filtered::<Entity, With<Gust>>();
            let gusts: Vec<Entity> = gusts.iter(world).collect();
            for g in gusts {
                world.despawn(g);
            }
        }
        400 => {
            let mut winds = world.query::<&mut Wind>();
            for mut w in winds.iter_mut(world) {
                w.strength = 0.6;
                w.direction = Vec3::new(1.0, 0.0, 1.0);
            }
        }
        _ => {}
    }
    let edit = |brush, action| (brush, action);
    let edits = match tick {
        100 => vec![edit(
            GrassBrush::Circle {
                center: Vec3::new(-2.0, 0.0, 1.0),
                radius: 2.0,
                falloff: 0.5,
            },
            EditAction::Clear,
        )],
        350 => vec![
            edit(
                GrassBrush::Rect {
                    center: Vec3::new(2.0, 0.0, -2.0),
                    half_size: Vec2::new(1.5, 1.0),
                    yaw: 0.4,
                },
                EditAction::Mow { keep: 0.3 },
            ),
            edit(
                GrassBrush::Circle {
                    center: Vec3::new(-1.5, 0.0, 1.0),
                    radius: 0.8,
                    falloff: 0.0,
                },
                EditAction::Restore,
            ),
        ],
        _ => Vec::new(),
    };
    let field = field_of(server.world_mut());
    for (brush, action) in edits {
        server.world_mut().write_message(GrassEdit {
            field,
            brush,
            action,
        });
    }
    server.update();
}

/// A gust the server starts and stops.
#[derive(Component)]
struct Gust;

/// The field named 1.
pub(crate) fn field_of(world: &mut World) -> Entity {
    let mut q = world.query_filtered::<(Entity, &GrassNetId), With<GrassField>>();
    q.iter(world)
        .find_map(|(e, id)| (id.0 == 1).then_some(e))
        .expect("the field named 1")
}

/// The sampled blades' joints, as bits, by sample.
pub(crate) fn poses(app: &mut App) -> Vec<(Sample, Vec<[u32; 3]>)> {
    let world = app.world_mut();
    let mut q = world.query::<(&Sample, &BladePose)>();
    let mut poses: Vec<_> = q
        .iter(world)
        .map(|(s, p)| {
            (
                *s,
                p.joints()
                    .iter()
                    .map(|j| j.to_array().map(f32::to_bits))
                    .collect(),
            )
        })
        .collect();
    poses.sort_by_key(|(s, _)| *s);
    poses
}

/// The trample map's bytes and the field's mask's, of `app`.
pub(crate) fn state(app: &mut App) -> (Vec<u8>, Vec<u8>) {
    let field = field_of(app.world_mut());
    let world = app.world();
    let mask = world.get::<GrassFieldEdits>(field).expect("edits").save();
    (world.resource::<TrampleMap>().save(), mask)
}

/// Holds `client` to `server` at `tick`: the update taken and complete, the same map,
/// mask and poses.
pub(crate) fn same(server: &mut App, client: &mut App, tick: u32, who: &str) {
    let replica = client.world().resource::<GrassReplica>().clone();
    assert_eq!(replica.tick, Some(tick), "{who}: the tick taken");
    assert!(replica.complete, "{who} at tick {tick}: incomplete");
    let (map, mask) = state(server);
    let (cmap, cmask) = state(client);
    assert_eq!(
        cmap, map,
        "{who} at tick {tick}: the trample map's bytes differ"
    );
    assert_eq!(cmask, mask, "{who} at tick {tick}: the mask's bytes differ");
    let (p, cp) = (poses(server), poses(client));
    assert_eq!(p.len(), 100);
    assert_eq!(cp, p, "{who} at tick {tick}: a pose differs");
}

/// A server and two clients for 600 ticks (walkers, a cutter, a gust, a wind change,
/// edits): at every tick each client has taken, it is the server's. A third client joins
/// at tick 300 and is the server's from its first update on.
#[test]
fn a_server_and_its_clients_share_one_meadow_tick_by_tick() {
    let mut server = server();
    let mut clients = [app(GrassClientPlugin), app(GrassClientPlugin)];
    for c in &mut clients {
        server.connect_client(c);
    }
    let mut late = app(GrassClientPlugin);
    let mut trampled = 0;
    for step in 1..=600u32 {
        if step == 300 {
            server.connect_client(&mut late);
        }
        server_tick(&mut server, step);
        let tick = server
            .world()
            .resource::<bevy_grass_wind::net::GrassNetStats>()
            .tick;
        for (n, c) in clients.iter_mut().enumerate() {
            server.exchange_with_client(c);
            c.update();
            same(&mut server, c, tick, &format!("client {n}"));
        }
        if step >= 300 {
            server.exchange_with_client(&mut late);
            late.update();
            same(&mut server, &mut late, tick, "the late client");
        }
        trampled = trampled.max(server.world().resource::<TrampleMap>().len());
    }
    // The scene did what it says: trails, a cut, edits.
    assert!(trampled > 100, "only {trampled} cells trampled");
    let (_, mask) = state(&mut server);
    assert_ne!(
        mask,
        GrassFieldEdits::default().save(),
        "the edits left no mask"
    );
    // The clients' winds are the server's: one once the gust has gone.
    let mut winds = clients[0].world_mut().query::<&Wind>();
    assert_eq!(winds.iter(clients[0].world()).count(), 1);
}
