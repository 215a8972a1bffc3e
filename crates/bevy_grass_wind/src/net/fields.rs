//! Fields' edits over the network (with `render`): the server's edits and masks out,
//! a client's in, each field named by its [`GrassNetId`].

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use grass_wind::scatter::EditMask;

use super::GrassNetId;
use super::wire::{GrassUpdate, NetAction, NetBrush, NetEdit, NetMask};
use crate::field::{EditAction, GrassBrush, GrassEdit, GrassFieldEdits, apply_edit};

/// What a server sends of its fields: the tick's edits and, for a snapshot, the masks.
#[derive(SystemParam)]
pub(crate) struct Outgoing<'w, 's> {
    edits: MessageReader<'w, 's, GrassEdit>,
    ids: Query<'w, 's, &'static GrassNetId>,
    masks: Query<'w, 's, (&'static GrassNetId, &'static GrassFieldEdits)>,
    unnamed: Local<'s, bool>,
}

impl Outgoing<'_, '_> {
    /// The edits sent this tick to fields with a [`GrassNetId`], in order; an edit of a
    /// field without one is told of once and stays the server's.
    pub(crate) fn edits(&mut self) -> Vec<NetEdit> {
        let mut out = Vec::new();
        for edit in self.edits.read() {
            match self.ids.get(edit.field) {
                Ok(id) => out.push(NetEdit::of(id.0, edit)),
                Err(_) if !*self.unnamed => {
                    warn!(
                        "GrassEdit of {}: the field has no GrassNetId, so its clients do not \
                         get this edit (give the field the same GrassNetId on every side)",
                        edit.field
                    );
                    *self.unnamed = true;
                }
                Err(_) => {}
            }
        }
        out
    }

    /// Every networked field's mask, by id.
    pub(crate) fn masks(&self) -> Vec<NetMask> {
        let mut masks: Vec<NetMask> = self
            .masks
            .iter()
            .map(|(id, edits)| NetMask {
                field: id.0,
                bytes: edits.save(),
            })
            .collect();
        masks.sort_by_key(|m| m.field);
        masks
    }
}

impl NetEdit {
    /// `edit` on the wire, its field named `field`.
    pub fn of(field: u32, edit: &GrassEdit) -> Self {
        let brush = match edit.brush {
            GrassBrush::Circle {
                center,
                radius,
                falloff,
            } => NetBrush::Circle {
                center: center.to_array(),
                radius,
                falloff,
            },
            GrassBrush::Rect {
                center,
                half_size,
                yaw,
            } => NetBrush::Rect {
                center: center.to_array(),
                half_size: half_size.to_array(),
                yaw,
            },
        };
        let action = match edit.action {
            EditAction::Clear => NetAction::Clear,
            EditAction::Restore => NetAction::Restore,
            EditAction::Mow { keep } => NetAction::Mow { keep },
        };
        Self {
            field,
            brush,
            action,
        }
    }

    /// The edit of `field` it stands for.
    pub fn edit(&self, field: Entity) -> GrassEdit {
        let brush = match self.brush {
            NetBrush::Circle {
                center,
                radius,
                falloff,
            } => GrassBrush::Circle {
                center: Vec3::from(center),
                radius,
                falloff,
            },
            NetBrush::Rect {
                center,
                half_size,
                yaw,
            } => GrassBrush::Rect {
                center: Vec3::from(center),
                half_size: Vec2::from(half_size),
                yaw,
            },
        };
        let action = match self.action {
            NetAction::Clear => EditAction::Clear,
            NetAction::Restore => EditAction::Restore,
            NetAction::Mow { keep } => EditAction::Mow { keep },
        };
        GrassEdit {
            field,
            brush,
            action,
        }
    }
}

/// Whether every mask `update` carries is a whole, valid mask.
pub(crate) fn check_masks(update: &GrassUpdate) -> Result<(), String> {
    for mask in &update.masks {
        EditMask::load(&mask.bytes)
            .map_err(|e| format!("the mask of field {}: {e}", mask.field))?;
    }
    Ok(())
}

/// The most masks and edits that wait for fields a client does not have yet: past them,
/// those that come are dropped, with one warning.
pub const MAX_PENDING_EDITS: usize = 1 << 16;

/// Masks and edits for fields this client does not have yet, in the order they came;
/// whether the warning that some were dropped was given.
#[derive(Resource, Default)]
pub(crate) struct Pending(Vec<(u32, Item)>, bool);

enum Item {
    Mask(Vec<u8>),
    Edit(NetEdit),
}

/// The client's field named `id`, if it has one.
fn field(world: &mut World, id: u32) -> Option<Entity> {
    let mut query = world.query_filtered::<(Entity, &GrassNetId), With<GrassFieldEdits>>();
    query
        .iter(world)
        .find_map(|(e, n)| (n.0 == id).then_some(e))
}

/// Takes the masks and edits of `update` (checked): for a field the client has, now; for
/// one it has not, once it has.
pub(crate) fn take_fields(world: &mut World, update: &GrassUpdate) {
    let items = update
        .masks
        .iter()
        .map(|m| (m.field, Item::Mask(m.bytes.clone())))
        .chain(update.edits.iter().map(|e| (e.field, Item::Edit(*e))));
    for (id, item) in items {
        let waiting = world.resource::<Pending>().0.iter().any(|(i, _)| *i == id);
        match field(world, id) {
            Some(entity) if !waiting => put(world, entity, item),
            _ => {
                let mut pending = world.resource_mut::<Pending>();
                if matches!(item, Item::Mask(_)) {
                    // A mask replaces whatever waited for its field.
                    pending.0.retain(|(i, _)| *i != id);
                }
                if pending.0.len() < MAX_PENDING_EDITS {
                    pending.0.push((id, item));
                } else if !pending.1 {
                    pending.1 = true;
                    warn!(
                        "{MAX_PENDING_EDITS} masks and edits wait for fields this client does \
                         not have (the first for GrassNetId({})); later ones are dropped",
                        pending.0[0].0
                    );
                }
            }
        }
    }
}

/// Applies a mask or an edit to the field `entity`.
fn put(world: &mut World, entity: Entity, item: Item) {
    match item {
        Item::Mask(bytes) => {
            if let Some(mut edits) = world.get_mut::<GrassFieldEdits>(entity)
                && let Err(e) = edits.load(&bytes)
            {
                warn!("the server's mask for field {entity}: {e}; the mask in use is kept");
            }
        }
        Item::Edit(edit) => {
            if let Err(why) = apply_edit(world, &edit.edit(entity)) {
                warn!("{why}");
            }
        }
    }
}

/// Applies what waited for fields that have now come, in order.
pub(crate) fn apply_pending(world: &mut World) {
    if world.resource::<Pending>().0.is_empty() {
        return;
    }
    let pending = std::mem::take(&mut world.resource_mut::<Pending>().0);
    let mut left = Vec::new();
    for (id, item) in pending {
        let blocked = left.iter().any(|(i, _)| *i == id);
        match field(world, id) {
            Some(entity) if !blocked => put(world, entity, item),
            _ => left.push((id, item)),
        }
    }
    let mut pending = world.resource_mut::<Pending>();
    if left.is_empty() {
        pending.1 = false;
    }
    pending.0 = left;
}
