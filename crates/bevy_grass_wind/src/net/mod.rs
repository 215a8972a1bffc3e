//! One meadow for every player (feature `replicon`): a server's grass shared with its
//! clients through `bevy_replicon`, so that every pose is the same on every machine.
//!
//! The server is the authority. Each tick (each run of the grass systems) it sends every
//! client one [`GrassUpdate`], an ordered and reliable server message, with:
//! - the tick's time on the grass clock, which the client poses at
//!   (`GrassClock::Manual`);
//! - the winds, whenever one changes, comes or goes (a gust that starts, a wind that
//!   turns), in the server's order;
//! - the trample cells that changed that tick, as their new values (the map's change
//!   log), nearest the client's [`GrassClientFocus`] first and within
//!   [`GrassNetBudget`]; past the budget the rest follow in later ticks;
//! - the edits (`GrassEdit`) of fields named by a [`GrassNetId`], in the order the
//!   server applied them.
//!
//! A client that joins (or whose server cleared or loaded its map) first gets a snapshot:
//! the settings, the winds, every cell and each networked field's mask. A client applies
//! each update whole and in tick order: its map then equals the server's, bit for bit, at
//! every tick whose update says [`complete`](GrassUpdate::complete). A client sends no
//! grass state: its own tramplers and edits are not applied, and told of once. An update
//! that is malformed, out of order or not after a snapshot is refused whole, with one
//! warning, and the client's grass is left as it was.
//!
//! ```
//! use bevy::prelude::*;
//! use bevy::state::app::StatesPlugin;
//! use bevy_grass_wind::net::{GrassClientPlugin, GrassServerPlugin};
//! use bevy_grass_wind::prelude::*;
//! use bevy_replicon::prelude::*;
//!
//! let mut server = App::new();
//! server.add_plugins((MinimalPlugins, StatesPlugin, TransformPlugin))
//!     .add_plugins(RepliconPlugins.set(ServerPlugin::new(PostUpdate)))
//!     .add_plugins((GrassWindPlugin::default(), GrassServerPlugin));
//! let mut client = App::new();
//! client.add_plugins((MinimalPlugins, StatesPlugin, TransformPlugin))
//!     .add_plugins(RepliconPlugins.set(ServerPlugin::new(PostUpdate)))
//!     .add_plugins((GrassWindPlugin::default(), GrassClientPlugin));
//! ```
//! Add the grass plugins after `RepliconPlugins`, in the same order on both sides (the
//! protocol is checked), and give a transport (`bevy_replicon_renet`, say).

mod client;
#[cfg(feature = "render")]
mod fields;
mod server;
pub mod wire;

use bevy::prelude::*;
use bevy_replicon::prelude::*;

pub use client::GrassReplica;
#[cfg(feature = "render")]
pub use fields::MAX_PENDING_EDITS;
pub use server::GrassNetStats;
pub use wire::{
    CellValue, GrassUpdate, NET_CELL_BYTES, NetAction, NetBrush, NetCell, NetEdit, NetMask,
    NetSettings, NetWind,
};

use crate::schedule::{GrassWindSchedule, GrassWindSystems};

/// Names a field the same way on the server and on every client (entities differ
/// between apps): the edits and masks of a field with one are shared.
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[reflect(Component, Debug, PartialEq)]
pub struct GrassNetId(pub u32);

/// On a server's entity (a player's avatar): the client, a server-side client entity,
/// whose trample cells nearest this entity are sent first when the budget is short.
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq, Eq)]
#[reflect(Component, Debug, PartialEq)]
pub struct GrassClientFocus(pub Entity);

/// How much of the trample map a server sends each client a tick. The cells past it wait
/// for later ticks, nearest the client's focus first; a client's map converges once the
/// traffic calms. The rest of an update (the clock, winds, edits) is not held back.
#[derive(Resource, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Resource, Default, Debug, PartialEq)]
pub struct GrassNetBudget {
    /// Bytes of cells a client gets a tick, counted at [`NET_CELL_BYTES`] a cell
    /// (default 8 KiB: 174 cells of 47 bytes).
    pub bytes_per_tick: usize,
    /// Bytes of cells a tick while a client takes a snapshot (default 1 MiB); a larger
    /// map's snapshot is spread over the ticks that follow.
    pub snapshot_bytes: usize,
}

impl Default for GrassNetBudget {
    fn default() -> Self {
        Self {
            bytes_per_tick: 8 * 1024,
            snapshot_bytes: 1024 * 1024,
        }
    }
}

impl GrassNetBudget {
    /// The cells a tick's `bytes` hold (at least one, so that the map always converges).
    pub fn cells(bytes: usize) -> usize {
        (bytes / NET_CELL_BYTES).max(1)
    }
}

/// A server without fields (no `render`): no edits, no masks.
#[cfg(not(feature = "render"))]
#[derive(bevy::ecs::system::SystemParam)]
pub(crate) struct NoFields<'w, 's> {
    _unused: Local<'s, ()>,
    _world: std::marker::PhantomData<&'w ()>,
}

#[cfg(not(feature = "render"))]
impl NoFields<'_, '_> {
    pub(crate) fn edits(&mut self) -> Vec<NetEdit> {
        Vec::new()
    }

    pub(crate) fn masks(&self) -> Vec<NetMask> {
        Vec::new()
    }
}

/// Set on a server to hold its grass at the last tick sent: no tick is counted and no
/// update sent, except the snapshot a newly joined client is owed (at that tick). A
/// server that has stopped its simulation keeps serving late joiners this way.
#[derive(Resource, Reflect, Clone, Copy, Debug, Default, PartialEq, Eq)]
#[reflect(Resource, Default, Debug, PartialEq)]
pub struct GrassNetPaused(pub bool);

/// Registers the update message once, whichever side's plugin comes first.
fn register(app: &mut App) {
    assert!(
        app.world().contains_resource::<RepliconChannels>(),
        "the grass network plugins need bevy_replicon's RepliconPlugins, added before them"
    );
    if app.world().contains_resource::<Registered>() {
        return;
    }
    app.insert_resource(Registered)
        .add_server_message::<GrassUpdate>(Channel::Ordered)
        .register_type::<GrassNetId>()
        .register_type::<GrassClientFocus>();
}

#[derive(Resource)]
struct Registered;

/// The server's side: sends each authorized client a [`GrassUpdate`] every tick, after
/// the grass systems (and the fields' edits) have run.
pub struct GrassServerPlugin;

impl Plugin for GrassServerPlugin {
    fn build(&self, app: &mut App) {
        register(app);
        let schedule = GrassWindSchedule::of(app);
        app.init_resource::<GrassNetBudget>()
            .init_resource::<GrassNetStats>()
            .init_resource::<GrassNetPaused>()
            .register_type::<GrassNetBudget>()
            .register_type::<GrassNetPaused>()
            .add_observer(server::client_authorized);
        let send = server::send_grass
            .after(GrassWindSystems::Winds)
            .before(ServerSystems::Send);
        #[cfg(feature = "render")]
        let send = send.after(crate::field::GrassFieldSystems);
        // A server without fields (no renderer) has no edits to send, but reads them.
        #[cfg(feature = "render")]
        app.add_message::<crate::field::GrassEdit>();
        app.add_systems(schedule, send);
    }
}

/// A client's side: takes each [`GrassUpdate`] in tick order (refusing a bad one whole),
/// poses on the server's clock, and keeps [`GrassReplica`].
pub struct GrassClientPlugin;

impl Plugin for GrassClientPlugin {
    fn build(&self, app: &mut App) {
        register(app);
        app.init_resource::<GrassReplica>();
        app.world_mut()
            .get_resource_or_init::<crate::trample::TrampleMap>()
            .remote = true;
        #[cfg(feature = "render")]
        {
            app.init_resource::<crate::field::RemoteEdits>()
                .init_resource::<fields::Pending>();
            app.add_systems(Update, fields::apply_pending);
        }
        app.add_systems(
            PreUpdate,
            client::receive_grass.after(ClientSystems::Receive),
        );
    }
}
