//! One meadow for every player, over UDP (bevy_replicon with bevy_replicon_renet): the
//! server is the authority for the grass clock, the winds and the trample map; each
//! client sends only where its walker goes, and every window shows every trail.
//!
//! ```sh
//! cargo run --release --example multiplayer --features replicon -- server
//! cargo run --release --example multiplayer --features replicon -- client
//! ```
//! In the window, W A S D (or the arrows) walk your walker through the grass.
//!
//! Without a window, `--headless --ticks N --port P`: the server's walkers move by
//! themselves; the server stops its simulation at tick N, keeps serving for 3 s more
//! and exits; a client exits once it has taken tick N. Each prints last
//! `tick N map <16 hex digits>`: the 64-bit FNV-1a hash of `TrampleMap::save()` at tick N,
//! the same on the server and on every client.

use std::net::{Ipv4Addr, SocketAddr, UdpSocket};
use std::time::{Duration, Instant, SystemTime};

use bevy::app::ScheduleRunnerPlugin;
use bevy::prelude::*;
use bevy::state::app::StatesPlugin;
use bevy_grass_wind::net::{
    GrassClientFocus, GrassClientPlugin, GrassNetPaused, GrassNetStats, GrassReplica,
    GrassServerPlugin,
};
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::trample::{GrassTrampler, TrampleMap};
use bevy_replicon::prelude::*;
use bevy_replicon_renet::netcode::{
    ClientAuthentication, NetcodeClientTransport, NetcodeServerTransport, ServerAuthentication,
    ServerConfig,
};
use bevy_replicon_renet::renet::ConnectionConfig;
use bevy_replicon_renet::{RenetChannelsExt, RenetClient, RenetServer, RepliconRenetPlugins};
use serde::{Deserialize, Serialize};

/// Ticks a second without a window.
pub const TICK_RATE: f64 = 30.0;
/// The netcode protocol's id (both sides must agree).
pub const PROTOCOL: u64 = 0x6d65_6164_6f77;
/// Seconds a headless server keeps serving after its last tick.
pub const LINGER: f32 = 3.0;
/// Half the side of the meadow.
pub const HALF: f32 = 12.0;

const USAGE: &str = "usage: multiplayer (server | client) [--headless] [--ticks N] [--port P]";

/// The command line.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Args {
    /// Whether this is the server.
    pub server: bool,
    /// Without a window.
    pub headless: bool,
    /// The tick to stop at (headless).
    pub ticks: Option<u32>,
    /// The server's UDP port on localhost.
    pub port: u16,
}

impl Args {
    /// Reads `args` (the program's, without its name).
    pub fn parse(args: impl IntoIterator<Item = String>) -> Result<Self, String> {
        let mut args = args.into_iter();
        let server = match args.next().as_deref() {
            Some("server") => true,
            Some("client") => false,
            other => {
                return Err(format!(
                    "the first argument must be server or client, not {other:?}"
                ));
            }
        };
        let mut out = Self {
            server,
            headless: false,
            ticks: None,
            port: 5000,
        };
        while let Some(arg) = args.next() {
            let mut value = |name: &str| args.next().ok_or_else(|| format!("{name} needs a value"));
            match arg.as_str() {
                "--headless" => out.headless = true,
                "--ticks" => {
                    let v = value("--ticks")?;
                    out.ticks = Some(
                        v.parse()
                            .map_err(|_| format!("--ticks {v}: not a tick count"))?,
                    );
                }
                "--port" => {
                    let v = value("--port")?;
                    out.port = v.parse().map_err(|_| format!("--port {v}: not a port"))?;
                }
                other => return Err(format!("unknown argument {other:?}")),
            }
        }
        if out.headless && out.ticks.is_none() {
            return Err("--headless needs --ticks N".into());
        }
        Ok(out)
    }
}

fn main() {
    let args = match Args::parse(std::env::args().skip(1)) {
        Ok(args) => args,
        Err(e) => {
            eprintln!("{e}\n{USAGE}");
            std::process::exit(2);
        }
    };
    let mut app = App::new();
    if args.headless {
        app.add_plugins((
            MinimalPlugins.set(ScheduleRunnerPlugin::run_loop(Duration::from_secs_f64(
                1.0 / TICK_RATE,
            ))),
            StatesPlugin,
            TransformPlugin,
            bevy::log::LogPlugin::default(),
        ));
    } else {
        app.add_plugins(DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window {
                title: format!(
                    "multiplayer {}",
                    if args.server { "server" } else { "client" }
                ),
                ..default()
            }),
            ..default()
        }));
    }
    app.add_plugins(Multiplayer(args));
    if app.run() != AppExit::Success {
        std::process::exit(1);
    }
}

/// The example, for an app that has Bevy's minimal or default plugins.
pub struct Multiplayer(pub Args);

/// A walker's place, replicated so that every window draws every walker.
#[derive(Component, Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct WalkerAt(pub [f32; 3]);

/// Where a client steers its walker: the only thing a client sends.
#[derive(Message, Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct Steer(pub [f32; 2]);

/// A walker on the server: a client's (steered, or walking by itself headless) or the
/// server's own.
#[derive(Component, Clone, Copy, Debug)]
pub struct Walker {
    /// The client it belongs to, if any.
    pub of: Option<Entity>,
    /// Its lap (center X, Z, radius, phase) when it walks by itself.
    pub lap: Vec4,
}

/// The line a headless side prints last, once it has it.
#[derive(Resource, Default, Debug, Clone, PartialEq)]
pub struct LastLine(pub Option<String>);

impl Plugin for Multiplayer {
    fn build(&self, app: &mut App) {
        let args = self.0;
        app.add_plugins(RepliconPlugins.set(ServerPlugin::new(PostUpdate)))
            .add_plugins(RepliconRenetPlugins)
            .add_plugins(GrassWindPlugin::default())
            .insert_resource(args)
            .init_resource::<LastLine>()
            .replicate::<WalkerAt>()
            .add_client_message::<Steer>(Channel::Unreliable);
        if args.server {
            app.add_plugins(GrassServerPlugin)
                .add_observer(client_joined)
                .add_observer(client_left)
                .add_systems(Startup, (start_server, server_scene))
                .add_systems(Update, (steer_walkers, walk_walkers))
                .add_systems(Last, stop_at_last_tick);
        } else {
            app.add_plugins(GrassClientPlugin)
                .add_systems(Startup, start_client)
                .add_systems(Update, (steer, place_walkers, exit_at_last_tick));
        }
        if !args.headless {
            app.add_systems(Startup, window_scene)
                .add_systems(Update, show_walkers);
        }
    }
}

fn connection(channels: &RepliconChannels) -> ConnectionConfig {
    ConnectionConfig {
        server_channels_config: channels.server_configs(),
        client_channels_config: channels.client_configs(),
        ..default()
    }
}

fn since_1970() -> Duration {
    SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .unwrap_or_default()
}

fn start_server(
    mut commands: Commands,
    args: Res<Args>,
    channels: Res<RepliconChannels>,
    mut exit: MessageWriter<AppExit>,
) {
    let socket = match UdpSocket::bind((Ipv4Addr::LOCALHOST, args.port)) {
        Ok(socket) => socket,
        Err(e) => {
            error!("the server cannot listen on port {}: {e}", args.port);
            exit.write(AppExit::error());
            return;
        }
    };
    let config = ServerConfig {
        current_time: since_1970(),
        max_clients: 16,
        protocol_id: PROTOCOL,
        public_addresses: vec![SocketAddr::new(Ipv4Addr::LOCALHOST.into(), args.port)],
        authentication: ServerAuthentication::Unsecure,
    };
    match NetcodeServerTransport::new(config, socket) {
        Ok(transport) => {
            commands.insert_resource(RenetServer::new(connection(&channels)));
            commands.insert_resource(transport);
            info!("serving the meadow on 127.0.0.1:{}", args.port);
        }
        Err(e) => {
            error!("the server's transport: {e}");
            exit.write(AppExit::error());
        }
    }
}

fn start_client(
    mut commands: Commands,
    args: Res<Args>,
    channels: Res<RepliconChannels>,
    mut exit: MessageWriter<AppExit>,
) {
    let now = since_1970();
    let auth = ClientAuthentication::Unsecure {
        client_id: now.as_nanos() as u64 ^ u64::from(std::process::id()),
        protocol_id: PROTOCOL,
        server_addr: SocketAddr::new(Ipv4Addr::LOCALHOST.into(), args.port),
        user_data: None,
    };
    let transport = UdpSocket::bind((Ipv4Addr::LOCALHOST, 0))
        .map_err(|e| e.to_string())
        .and_then(|s| NetcodeClientTransport::new(now, auth, s).map_err(|e| e.to_string()));
    match transport {
        Ok(transport) => {
            commands.insert_resource(RenetClient::new(connection(&channels)));
            commands.insert_resource(transport);
        }
        Err(e) => {
            error!("the client's transport: {e}");
            exit.write(AppExit::error());
        }
    }
}

/// The server's own walkers and its wind.
fn server_scene(mut commands: Commands) {
    commands.spawn(Wind::default().with_wave_speed(4.0).with_strength(0.7));
    for n in 0..2 {
        let lap = Vec4::new(-3.0 + 6.0 * n as f32, 0.0, 3.0 + n as f32, n as f32);
        commands.spawn(walker(None, lap));
    }
}

fn walker(of: Option<Entity>, lap: Vec4) -> impl Bundle {
    (
        Walker { of, lap },
        GrassTrampler {
            radius: 0.35,
            strength: 1.0,
        },
        Replicated,
        WalkerAt([lap.x + lap.z, 0.0, lap.y]),
        Transform::from_xyz(lap.x + lap.z, 0.0, lap.y),
    )
}

/// A client that joins gets a walker of its own, whose cells it gets first.
fn client_joined(
    joined: On<Add, AuthorizedClient>,
    mut commands: Commands,
    walkers: Query<&Walker>,
) {
    let n = walkers.iter().count() as f32;
    let lap = Vec4::new(0.0, -4.0 + 2.0 * (n % 4.0), 2.0 + 0.5 * (n % 5.0), n);
    commands.spawn((
        walker(Some(joined.entity), lap),
        GrassClientFocus(joined.entity),
    ));
}

/// A client that leaves takes its walker with it.
fn client_left(
    left: On<Remove, ConnectedClient>,
    mut commands: Commands,
    walkers: Query<(Entity, &Walker)>,
) {
    for (entity, walker) in &walkers {
        if walker.of == Some(left.entity) {
            commands.entity(entity).despawn();
        }
    }
}

/// A client's walker goes where it steers, at most 0.5 m a tick, within the meadow.
fn steer_walkers(
    mut steers: MessageReader<FromClient<Steer>>,
    mut walkers: Query<(&Walker, &mut Transform)>,
) {
    for steer in steers.read() {
        let to = Vec2::from(steer.message.0);
        if !to.is_finite() {
            continue;
        }
        for (walker, mut at) in &mut walkers {
            if walker.of.is_some() && walker.of == steer.client_id.entity() {
                let from = at.translation.xz();
                let to = (from + (to - from).clamp_length_max(0.5))
                    .clamp(Vec2::splat(-HALF), Vec2::splat(HALF));
                at.translation = Vec3::new(to.x, 0.0, to.y);
            }
        }
    }
}

/// Headless, every walker laps by itself; with a window, the server's own do.
fn walk_walkers(
    args: Res<Args>,
    stats: Res<GrassNetStats>,
    paused: Res<GrassNetPaused>,
    mut walkers: Query<(&Walker, &mut Transform, &mut WalkerAt)>,
) {
    let tick = stats.tick + 1;
    for (walker, mut at, mut shown) in &mut walkers {
        if !paused.0 && (args.headless || walker.of.is_none()) {
            let l = walker.lap;
            let a = l.w + tick as f32 * 1.4 / TICK_RATE as f32 / l.z;
            at.translation = Vec3::new(l.x + l.z * a.cos(), 0.0, l.y + l.z * a.sin());
        }
        let now = WalkerAt(at.translation.to_array());
        if *shown != now {
            *shown = now;
        }
    }
}

/// The 64-bit FNV-1a hash of `bytes`.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The line a side prints at tick `tick`.
pub fn last_line(tick: u32, map: &TrampleMap) -> String {
    format!("tick {tick} map {:016x}", fnv1a(&map.save()))
}

/// Headless, the server stops at its last tick, serves late joiners for [`LINGER`] s, and
/// exits.
fn stop_at_last_tick(
    args: Res<Args>,
    stats: Res<GrassNetStats>,
    map: Res<TrampleMap>,
    mut paused: ResMut<GrassNetPaused>,
    mut line: ResMut<LastLine>,
    mut since: Local<Option<Instant>>,
    mut exit: MessageWriter<AppExit>,
) {
    let Some(last) = args.ticks else { return };
    if !paused.0 && stats.tick >= last {
        paused.0 = true;
        line.0 = Some(last_line(stats.tick, &map));
        *since = Some(Instant::now());
    }
    if let Some(at) = *since
        && at.elapsed().as_secs_f32() >= LINGER
    {
        if let Some(line) = &line.0 {
            println!("{line}");
        }
        exit.write(AppExit::Success);
        *since = None;
    }
}

/// Headless, a client exits once it has taken the last tick whole.
fn exit_at_last_tick(
    args: Res<Args>,
    replica: Res<GrassReplica>,
    map: Res<TrampleMap>,
    mut line: ResMut<LastLine>,
    mut started: Local<Option<Instant>>,
    mut exit: MessageWriter<AppExit>,
) {
    let Some(last) = args.ticks else { return };
    // A client that cannot reach tick N (no server) gives up, saying so.
    let limit = f64::from(last) / TICK_RATE + 30.0;
    if started
        .get_or_insert_with(Instant::now)
        .elapsed()
        .as_secs_f64()
        > limit
        && line.0.is_none()
    {
        error!(
            "no tick {last} from the server on 127.0.0.1:{} within {limit:.0} s",
            args.port
        );
        exit.write(AppExit::error());
        line.0 = Some(String::new());
        return;
    }
    if line.0.is_none() && replica.complete && replica.tick == Some(last) {
        let said = last_line(last, &map);
        println!("{said}");
        line.0 = Some(said);
        exit.write(AppExit::Success);
    }
}

/// Your walker: where the keys take it, sent to the server each frame it moves.
fn steer(
    args: Res<Args>,
    keys: Option<Res<ButtonInput<KeyCode>>>,
    time: Res<Time>,
    mut me: Local<Option<Vec2>>,
    mut out: MessageWriter<Steer>,
) {
    let Some(keys) = keys.filter(|_| !args.headless) else {
        return;
    };
    let at = me.get_or_insert(Vec2::ZERO);
    let mut dir = Vec2::ZERO;
    for (k, d) in [
        (KeyCode::KeyW, -Vec2::Y),
        (KeyCode::ArrowUp, -Vec2::Y),
        (KeyCode::KeyS, Vec2::Y),
        (KeyCode::ArrowDown, Vec2::Y),
        (KeyCode::KeyA, -Vec2::X),
        (KeyCode::ArrowLeft, -Vec2::X),
        (KeyCode::KeyD, Vec2::X),
        (KeyCode::ArrowRight, Vec2::X),
    ] {
        if keys.pressed(k) {
            dir += d;
        }
    }
    if dir != Vec2::ZERO {
        *at = (*at + dir.normalize() * 3.0 * time.delta_secs())
            .clamp(Vec2::splat(-HALF), Vec2::splat(HALF));
        out.write(Steer(at.to_array()));
    }
}

/// The meadow, a camera and a light (with a window).
fn window_scene(mut commands: Commands) {
    commands.spawn((
        Camera3d::default(),
        Transform::from_xyz(0.0, 14.0, 18.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn((
        DirectionalLight {
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(4.0, 10.0, 6.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn((
        // The full side: the walkers roam ±HALF.
        GrassField::new(Vec2::splat(2.0 * HALF)).with_density(120.0),
        FieldSoil::default(),
    ));
}

/// A walker that is drawn.
#[derive(Component)]
struct Shown;

/// Every walker drawn: a capsule standing on it.
fn show_walkers(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    walkers: Query<Entity, (With<WalkerAt>, Without<Shown>)>,
) {
    for entity in &walkers {
        commands
            .entity(entity)
            .insert((Shown, Visibility::default()))
            .with_child((
                Mesh3d(meshes.add(Capsule3d::new(0.3, 0.6))),
                MeshMaterial3d(materials.add(Color::srgb(0.8, 0.35, 0.2))),
                Transform::from_xyz(0.0, 0.6, 0.0),
            ));
    }
}

/// On a client, a walker stands where the server says.
fn place_walkers(mut commands: Commands, walkers: Query<(Entity, &WalkerAt), Changed<WalkerAt>>) {
    for (entity, at) in &walkers {
        commands
            .entity(entity)
            .insert(Transform::from_translation(Vec3::from(at.0)));
    }
}
