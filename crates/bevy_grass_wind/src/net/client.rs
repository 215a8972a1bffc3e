//! A client's side: each update checked, then taken whole, in tick order.

use bevy::ecs::message::MessageCursor;
use bevy::prelude::*;

use super::wire::{GrassUpdate, NetWind};
use crate::settings::GrassClock;
use crate::trample::{TrampleMap, TrampleSettings};
use crate::wind::Wind;

/// What a client has taken from its server.
#[derive(Resource, Debug, Clone, Default, PartialEq)]
pub struct GrassReplica {
    /// The last tick taken (`None` before the first snapshot).
    pub tick: Option<u32>,
    /// Its time on the grass clock.
    pub time: f64,
    /// Whether that tick's update was complete: the map then equals the server's.
    pub complete: bool,
    /// Updates taken.
    pub taken: u64,
    /// Updates refused (each warned of once).
    pub refused: u64,
}

/// A wind the server sent: its place in the server's order.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct ServerWind(u32);

/// Takes every update received this frame, in order.
pub(crate) fn receive_grass(world: &mut World, mut cursor: Local<MessageCursor<GrassUpdate>>) {
    let updates: Vec<GrassUpdate> = match world.get_resource::<Messages<GrassUpdate>>() {
        Some(messages) => cursor.read(messages).cloned().collect(),
        None => return,
    };
    for update in updates {
        take(world, update);
    }
}

/// Takes `update` whole, or refuses it whole with one warning.
pub(crate) fn take(world: &mut World, update: GrassUpdate) {
    let replica = world.get_resource_or_init::<GrassReplica>();
    let last = replica.tick.map(|t| (t, replica.time));
    let checked = update.check_after(last);
    #[cfg(feature = "render")]
    let checked = checked.and_then(|()| super::fields::check_masks(&update));
    if let Err(why) = checked {
        warn!(
            "GrassUpdate of tick {} refused: {why}; the grass is left as it was",
            update.tick
        );
        world.resource_mut::<GrassReplica>().refused += 1;
        return;
    }
    if let Some(s) = update.settings {
        let settings = TrampleSettings::from(s);
        // Checked with the update.
        let params = settings.params();
        world.insert_resource(settings);
        let mut map = world.get_resource_or_init::<TrampleMap>();
        if let Ok(params) = params
            && *map.cells().params() != params
        {
            let _ = map.cells.set_params(params);
        }
    }
    {
        let mut map = world.get_resource_or_init::<TrampleMap>();
        if update.snapshot || !update.cells.is_empty() {
            if update.snapshot {
                map.cells.clear();
            }
            map.cells
                .set_cells(update.cells.iter().map(|c| ((c.i, c.k), c.value.cell())));
        }
        let map = map.bypass_change_detection();
        map.time = update.time;
        map.remote = true;
    }
    world.insert_resource(GrassClock::Manual(update.time));
    if let Some(winds) = &update.winds {
        follow_winds(world, winds);
    }
    #[cfg(feature = "render")]
    super::fields::take_fields(world, &update);
    let mut replica = world.resource_mut::<GrassReplica>();
    replica.tick = Some(update.tick);
    replica.time = update.time;
    replica.complete = update.complete;
    replica.taken += 1;
}

/// Makes the client's winds the server's, in the server's order: changed in place when
/// there are as many, else spawned again in order (so that they add in the same order).
fn follow_winds(world: &mut World, winds: &[NetWind]) {
    let mut query = world.query::<(Entity, &ServerWind)>();
    let mut have: Vec<(u32, Entity)> = query.iter(world).map(|(e, w)| (w.0, e)).collect();
    have.sort_unstable();
    if have.len() == winds.len() {
        for ((_, entity), wind) in have.into_iter().zip(winds) {
            let mut entity = world.entity_mut(entity);
            let origin = Vec3::from(wind.origin);
            if entity.get::<Wind>().is_none_or(|w| w.0 != wind.model) {
                entity.insert(Wind(wind.model.clone()));
            }
            if entity
                .get::<Transform>()
                .is_none_or(|t| t.translation != origin)
            {
                entity.insert(Transform::from_translation(origin));
            }
        }
        return;
    }
    for (_, entity) in have {
        world.despawn(entity);
    }
    for (n, wind) in winds.iter().enumerate() {
        world.spawn((
            ServerWind(n as u32),
            Wind(wind.model.clone()),
            Transform::from_translation(Vec3::from(wind.origin)),
        ));
    }
}
