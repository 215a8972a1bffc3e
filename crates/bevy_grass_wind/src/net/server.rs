//! The server's side: what each client is owed, and the update it gets each tick.

use bevy::platform::collections::{HashMap, HashSet};
use bevy::prelude::*;
use bevy_replicon::prelude::*;
use grass_wind::trample::{ChangeLog, TrampleParams};

use super::wire::{CellValue, GrassUpdate, NetCell, NetSettings, NetWind};
use super::{GrassClientFocus, GrassNetBudget, GrassNetPaused};
use crate::frame::WindFrame;
use crate::trample::{TrampleMap, TrampleSettings};
use crate::wind::Wind;

/// What the server sent, tick by tick: for the budget and the figures.
#[derive(Resource, Debug, Clone, Default, PartialEq)]
pub struct GrassNetStats {
    /// The server's last tick.
    pub tick: u32,
    /// Bytes of updates sent at that tick, to every client together (their postcard
    /// size, before the transport's own headers).
    pub bytes: usize,
    /// The most bytes one client got at that tick.
    pub max_client_bytes: usize,
    /// Cells sent at that tick, to every client together.
    pub cells: usize,
    /// Cells still owed to some client after that tick (past the budget).
    pub pending: usize,
    /// Bytes sent since the plugin started.
    pub total_bytes: u64,
    /// Clients sent to at that tick.
    pub clients: usize,
}

/// What a client is owed, on its server-side entity.
#[derive(Component, Debug, Default)]
pub(crate) struct ClientGrass {
    /// The cells changed since they were last sent to it.
    dirty: HashSet<(i32, i32)>,
    /// It must take a snapshot next.
    snapshot: bool,
    /// It is still taking a snapshot's cells (at the snapshot's budget).
    catching_up: bool,
}

/// A newly authorized client is owed a snapshot.
pub(crate) fn client_authorized(added: On<Add, AuthorizedClient>, mut commands: Commands) {
    commands.entity(added.entity).insert(ClientGrass {
        snapshot: true,
        ..default()
    });
}

/// What was last sent to every client, to send only what changed.
#[derive(Default)]
pub(crate) struct Sent {
    tick: u32,
    winds: Vec<NetWind>,
    params: Option<TrampleParams>,
}

#[cfg(feature = "render")]
type FieldSide<'w, 's> = super::fields::Outgoing<'w, 's>;
#[cfg(not(feature = "render"))]
type FieldSide<'w, 's> = super::NoFields<'w, 's>;

/// Sends each authorized client its update for this tick.
#[allow(clippy::too_many_arguments)]
pub(crate) fn send_grass(
    mut map: ResMut<TrampleMap>,
    frame: Res<WindFrame>,
    winds: Query<(&Wind, &GlobalTransform)>,
    mut clients: Query<(Entity, &mut ClientGrass)>,
    focus: Query<(&GrassClientFocus, &GlobalTransform)>,
    budget: Res<GrassNetBudget>,
    paused: Res<GrassNetPaused>,
    mut stats: ResMut<GrassNetStats>,
    mut fields: FieldSide,
    mut sent: Local<Sent>,
    mut out: MessageWriter<ToClients<GrassUpdate>>,
) {
    if paused.0 && !clients.iter().any(|(_, c)| c.snapshot) {
        return;
    }
    if !paused.0 || sent.tick == 0 {
        sent.tick += 1;
    }
    let tick = sent.tick;
    let cells = &mut map.bypass_change_detection().cells;
    if !cells.logs_changes_for(ChangeLog::Replica) {
        cells.log_changes_for(ChangeLog::Replica, true);
    }
    let changes = cells.take_changes_for(ChangeLog::Replica);
    let map = &*map;
    // The winds the frame took, in its order (a wind out of range is in neither).
    let now: Vec<NetWind> = winds
        .iter()
        .filter(|(w, t)| w.resolve(t.translation()).is_ok())
        .map(|(w, t)| NetWind {
            model: w.0.clone(),
            origin: t.translation().to_array(),
        })
        .collect();
    let winds_changed = now != sent.winds;
    if winds_changed {
        sent.winds = now;
    }
    let params = *map.cells().params();
    let settings_changed = sent.params != Some(params);
    sent.params = Some(params);
    let settings = NetSettings::from(TrampleSettings::from(params));
    let edits = fields.edits();
    let masks = if clients.iter().any(|(_, c)| c.snapshot || changes.all) {
        fields.masks()
    } else {
        Vec::new()
    };
    let focus: HashMap<Entity, Vec2> = focus
        .iter()
        .map(|(f, t)| (f.0, t.translation().xz()))
        .collect();
    let h = params.cell_size;
    let mut tally = GrassNetStats {
        tick,
        total_bytes: stats.total_bytes,
        ..default()
    };
    for (client, mut state) in &mut clients {
        let state = &mut *state;
        state.snapshot |= changes.all;
        if paused.0 && !state.snapshot {
            state.dirty.extend(changes.cells.iter().copied());
            continue;
        }
        if state.snapshot {
            state.dirty.clear();
            state.dirty.extend(map.cells().iter().map(|(key, _)| key));
            state.catching_up = true;
        } else {
            state.dirty.extend(changes.cells.iter().copied());
        }
        let bytes = if state.catching_up {
            budget.snapshot_bytes
        } else {
            budget.bytes_per_tick
        };
        let keys = nearest(
            &mut state.dirty,
            focus.get(&client).copied(),
            h,
            GrassNetBudget::cells(bytes),
        );
        let cells: Vec<NetCell> = keys
            .into_iter()
            .map(|(i, k)| NetCell {
                i,
                k,
                value: CellValue::of(map.cells().cell(i, k)),
            })
            .collect();
        let snapshot = state.snapshot;
        let update = GrassUpdate {
            tick,
            time: frame.time(),
            snapshot,
            settings: (snapshot || settings_changed).then_some(settings),
            winds: (snapshot || winds_changed).then(|| sent.winds.clone()),
            masks: if snapshot { masks.clone() } else { Vec::new() },
            edits: if snapshot { Vec::new() } else { edits.clone() },
            cells,
            complete: state.dirty.is_empty(),
        };
        state.snapshot = false;
        state.catching_up &= !update.complete;
        let size = postcard::experimental::serialized_size(&update).unwrap_or(0);
        tally.bytes += size;
        tally.max_client_bytes = tally.max_client_bytes.max(size);
        tally.cells += update.cells.len();
        tally.pending += state.dirty.len();
        tally.clients += 1;
        out.write(ToClients {
            targets: SendTargets::Single(ClientId::Client(client)),
            message: update,
        });
    }
    tally.total_bytes += tally.bytes as u64;
    *stats = tally;
}

/// Takes out of `dirty` the `n` cells nearest `focus` (cells of side `h`), or the
/// first `n` in (i, k) order without a focus, and gives them back.
fn nearest(
    dirty: &mut HashSet<(i32, i32)>,
    focus: Option<Vec2>,
    h: f32,
    n: usize,
) -> Vec<(i32, i32)> {
    let mut keys: Vec<(i32, i32)> = dirty.iter().copied().collect();
    if keys.len() > n {
        let at = focus.map(|f| (f / h).floor()).filter(|f| f.is_finite());
        // The focus's cell, held to i64 (a focus far past the cells saturates there), and
        // each cell's squared distance from it in u128, which no i32 cell and i64 focus
        // can overflow: (2⁶³ + 2³¹)² · 2 < 2¹²⁸.
        let (fi, fk) = at.map_or((0, 0), |f| (f.x as i64, f.y as i64));
        let far = |&(i, k): &(i32, i32)| {
            let di = u128::from((i64::from(i)).abs_diff(fi));
            let dk = u128::from((i64::from(k)).abs_diff(fk));
            (if at.is_some() { di * di + dk * dk } else { 0 }, (i, k))
        };
        keys.select_nth_unstable_by_key(n, far);
        keys.truncate(n);
    }
    for key in &keys {
        dirty.remove(key);
    }
    keys
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_cells_are_found_whatever_the_distance_of_the_focus() {
        let cells = [(i32::MIN, i32::MIN), (i32::MAX, i32::MAX), (0, 0), (5, -3)];
        for focus in [
            Vec2::ZERO,
            Vec2::splat(7.6e8),
            Vec2::splat(-3.0e38),
            Vec2::new(f32::MAX, f32::MIN),
        ] {
            let mut dirty: HashSet<(i32, i32)> = cells.iter().copied().collect();
            let near = nearest(&mut dirty, Some(focus), 0.5, 2);
            assert_eq!(near.len(), 2, "{focus}");
            assert_eq!(dirty.len(), 2, "the rest stay owed");
        }
        // Beside the origin: the two cells at the origin's side.
        let mut dirty: HashSet<(i32, i32)> = cells.iter().copied().collect();
        let mut near = nearest(&mut dirty, Some(Vec2::new(1.0, -1.0)), 0.5, 2);
        near.sort_unstable();
        assert_eq!(near, [(0, 0), (5, -3)]);
        // Far out along +X and +Z: the cell at the far corner first.
        let mut dirty: HashSet<(i32, i32)> = cells.iter().copied().collect();
        let near = nearest(&mut dirty, Some(Vec2::splat(1.0e30)), 0.5, 1);
        assert_eq!(near, [(i32::MAX, i32::MAX)]);
    }
}
