//! Over a real network: a server and two clients on localhost through
//! bevy_replicon_renet (UDP, netcode), each client behind a proxy that drops one
//! datagram in eight each way. The clients still converge: once the server holds its
//! last tick, each client's map, mask and poses are the server's, bit for bit.

use std::net::{Ipv4Addr, SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant, SystemTime};

use bevy_grass_wind::net::{GrassNetPaused, GrassNetStats};
use bevy_replicon_renet::netcode::{
    ClientAuthentication, NetcodeClientTransport, NetcodeServerTransport, ServerAuthentication,
    ServerConfig,
};
use bevy_replicon_renet::renet::ConnectionConfig;
use bevy_replicon_renet::{RenetChannelsExt, RenetClient, RenetServer, RepliconRenetPlugins};

use super::*;

const PROTOCOL: u64 = 0x6772_6173_735f_6e65;

/// Forwards datagrams between a client and the server, dropping every `drop_every`-th
/// one each way, until `stop`; how many it dropped is counted in `dropped`.
struct Proxy {
    /// Where the client sends.
    front: SocketAddr,
    stop: Arc<AtomicBool>,
    dropped: Arc<AtomicUsize>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Proxy {
    fn new(server: SocketAddr, drop_every: usize) -> Self {
        let front = UdpSocket::bind((Ipv4Addr::LOCALHOST, 0)).expect("a proxy socket");
        let back = UdpSocket::bind((Ipv4Addr::LOCALHOST, 0)).expect("a proxy socket");
        front.set_nonblocking(true).expect("non-blocking");
        back.set_nonblocking(true).expect("non-blocking");
        let addr = front.local_addr().expect("its address");
        let stop = Arc::new(AtomicBool::new(false));
        let dropped = Arc::new(AtomicUsize::new(0));
        let (s, d) = (stop.clone(), dropped.clone());
        let thread = std::thread::spawn(move || {
            let mut buf = [0u8; 2048];
            let mut client = None;
            let mut count = 0usize;
            while !s.load(Ordering::Relaxed) {
                let mut idle = true;
                if let Ok((n, from)) = front.recv_from(&mut buf) {
                    client = Some(from);
                    count += 1;
                    idle = false;
                    if count.is_multiple_of(drop_every) {
                        d.fetch_add(1, Ordering::Relaxed);
                    } else {
                        let _ = back.send_to(&buf[..n], server);
                    }
                }
                if let Ok((n, _)) = back.recv_from(&mut buf) {
                    count += 1;
                    idle = false;
                    if count.is_multiple_of(drop_every) {
                        d.fetch_add(1, Ordering::Relaxed);
                    } else if let Some(c) = client {
                        let _ = front.send_to(&buf[..n], c);
                    }
                }
                if idle {
                    std::thread::sleep(Duration::from_micros(200));
                }
            }
        });
        Self {
            front: addr,
            stop,
            dropped,
            thread: Some(thread),
        }
    }
}

impl Drop for Proxy {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn config(app: &App) -> ConnectionConfig {
    let channels = app.world().resource::<RepliconChannels>();
    ConnectionConfig {
        server_channels_config: channels.server_configs(),
        client_channels_config: channels.client_configs(),
        ..Default::default()
    }
}

fn now() -> Duration {
    SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .expect("after 1970")
}

/// Real time, for renet's timers.
fn real_time(mut app: App) -> App {
    app.insert_resource(TimeUpdateStrategy::Automatic);
    app
}

#[test]
fn over_udp_with_lost_datagrams_the_clients_converge() {
    let mut server = real_time(walkers(app_plus(GrassServerPlugin, RepliconRenetPlugins)));
    let socket = UdpSocket::bind((Ipv4Addr::LOCALHOST, 0)).expect("the server's socket");
    let addr = socket.local_addr().expect("its address");
    let transport = NetcodeServerTransport::new(
        ServerConfig {
            current_time: now(),
            max_clients: 4,
            protocol_id: PROTOCOL,
            public_addresses: vec![addr],
            authentication: ServerAuthentication::Unsecure,
        },
        socket,
    )
    .expect("the server's transport");
    let renet = RenetServer::new(config(&server));
    server.insert_resource(renet).insert_resource(transport);

    let proxies = [Proxy::new(addr, 8), Proxy::new(addr, 8)];
    let mut clients: Vec<App> = proxies
        .iter()
        .enumerate()
        .map(|(n, proxy)| {
            let mut client = real_time(app_plus(GrassClientPlugin, RepliconRenetPlugins));
            let socket = UdpSocket::bind((Ipv4Addr::LOCALHOST, 0)).expect("a client's socket");
            let auth = ClientAuthentication::Unsecure {
                client_id: n as u64 + 1,
                protocol_id: PROTOCOL,
                server_addr: proxy.front,
                user_data: None,
            };
            let transport =
                NetcodeClientTransport::new(now(), auth, socket).expect("a client's transport");
            let renet = RenetClient::new(config(&client));
            client.insert_resource(renet).insert_resource(transport);
            client
        })
        .collect();

    let start = Instant::now();
    let step = |server: &mut App, clients: &mut Vec<App>, tick: Option<u32>| {
        match tick {
            Some(t) => server_tick(server, t),
            None => server.update(),
        }
        for c in clients.iter_mut() {
            c.update();
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    // Connect.
    while clients
        .iter()
        .any(|c| c.world().resource::<GrassReplica>().tick.is_none())
    {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "the clients did not connect"
        );
        step(&mut server, &mut clients, None);
    }
    // 200 ticks of walking, trampling, cutting and editing.
    for tick in 1..=200 {
        step(&mut server, &mut clients, Some(tick));
    }
    // The server holds its last tick; the clients catch up through the losses.
    server.insert_resource(GrassNetPaused(true));
    let last = server.world().resource::<GrassNetStats>().tick;
    let caught = Instant::now();
    while clients.iter().any(|c| {
        let r = c.world().resource::<GrassReplica>();
        r.tick != Some(last) || !r.complete
    }) {
        assert!(
            caught.elapsed() < Duration::from_secs(30),
            "the clients did not catch up with tick {last}"
        );
        step(&mut server, &mut clients, None);
    }
    for (n, c) in clients.iter_mut().enumerate() {
        same(&mut server, c, last, &format!("client {n} over UDP"));
    }
    let dropped: usize = proxies
        .iter()
        .map(|p| p.dropped.load(Ordering::Relaxed))
        .sum();
    assert!(dropped > 20, "only {dropped} datagrams were dropped");
    assert!(server.world().resource::<TrampleMap>().len() > 50);
    println!("over UDP: {dropped} datagrams dropped, both clients at tick {last}");
}
