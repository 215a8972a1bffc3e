//! Lasting edits to a field: [`GrassEdit`] messages clear, mow and restore its grass
//! under a brush, into the field's own mask ([`GrassFieldEdits`]), which the CPU's
//! answers ([`FieldBlades`](crate::field::FieldBlades)) and the GPU's blades both read.

use std::sync::Arc;

use bevy::asset::RenderAssetUsages;
use bevy::prelude::*;
use bevy::render::storage::ShaderBuffer;
use grass_wind::scatter::{EditFileError, EditMask, EditOp, EditShape};

use crate::field::buffer::ground_bytes;
use crate::field::component::GrassField;
use crate::field::layout::{FieldLayout, frame_scale, frame_yaw};
use crate::field::material::GrassFieldMaterial;
use crate::field::slots::FieldSlots;

/// A lasting change to a field's grass, sent as a Bevy message.
///
/// With feature `serde` an edit can be logged or sent: the field is written as its
/// entity's bits ([`Entity::to_bits`]), which name it in this world only, and a read edit
/// is checked when it is applied, as any other.
#[derive(Message, Reflect, Clone, Debug, PartialEq)]
#[reflect(Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GrassEdit {
    /// The field entity.
    #[cfg_attr(feature = "serde", serde(with = "entity_bits"))]
    pub field: Entity,
    /// Where on the ground it acts.
    pub brush: GrassBrush,
    /// What it does there.
    pub action: EditAction,
}

/// Where an edit acts, in world X, Z.
#[derive(Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum GrassBrush {
    /// A disc on the ground (world X, Z of `center`), full strength within
    /// `radius - falloff` and fading to none at `radius`.
    Circle {
        /// The disc's center (its Y is not used, but must be finite).
        center: Vec3,
        /// Its radius, over 0.
        radius: f32,
        /// The width of its fading rim, in [0, radius].
        falloff: f32,
    },
    /// A rectangle on the ground, turned by `yaw` radians about +Y.
    Rect {
        /// Its center (its Y is not used, but must be finite).
        center: Vec3,
        /// Half its size along its own X and Z.
        half_size: Vec2,
        /// Its turn about +Y, in radians.
        yaw: f32,
    },
}

/// What an edit does under its brush.
#[derive(Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum EditAction {
    /// No blade stands where the brush is at full strength; thinned where it fades.
    Clear,
    /// Undo every edit under the brush.
    Restore,
    /// Blades keep `keep` ∈ [0, 1) of their height until restored; no regrowth.
    Mow {
        /// The share of the height kept.
        keep: f32,
    },
}

/// An edit's field as its entity's bits.
#[cfg(feature = "serde")]
mod entity_bits {
    use bevy::prelude::Entity;
    use serde::{Deserialize, Deserializer, Serialize, Serializer, de::Error};

    pub(super) fn serialize<S: Serializer>(entity: &Entity, s: S) -> Result<S::Ok, S::Error> {
        entity.to_bits().serialize(s)
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Entity, D::Error> {
        let bits = u64::deserialize(d)?;
        Entity::try_from_bits(bits)
            .ok_or_else(|| D::Error::custom(format!("{bits} is not an entity's bits")))
    }
}

/// A field's lasting edits: its mask, in cells of the field's
/// [`edit_cell`](GrassField::edit_cell) (default 0.25 units), held only where an edit
/// is. On every [`GrassField`], kept by the plugin from the [`GrassEdit`] messages in the
/// order they are sent; the same edits in the same order give the same mask, bit for
/// bit. The field's blades (on the GPU and in [`FieldBlades`](crate::field::FieldBlades))
/// follow it from the tick the edit is read.
#[derive(Component, Reflect, Clone, Debug, Default)]
#[reflect(Component, Default, Debug)]
pub struct GrassFieldEdits {
    /// The mask, shared with the field's layout; reflected as an opaque value (read it
    /// with [`mask`](Self::mask)).
    #[reflect(ignore)]
    mask: Arc<EditMask>,
}

impl PartialEq for GrassFieldEdits {
    fn eq(&self, other: &Self) -> bool {
        // The same mask shared (the panel compares its snapshots every frame) is equal
        // without a look at its cells.
        Arc::ptr_eq(&self.mask, &other.mask) || self.mask == other.mask
    }
}

impl GrassFieldEdits {
    /// The mask.
    pub fn mask(&self) -> &EditMask {
        &self.mask
    }

    /// Whether the field has no edit.
    pub fn is_empty(&self) -> bool {
        self.mask.is_empty()
    }

    /// The mask as bytes, in a versioned format ([`EditMask::save`]).
    pub fn save(&self) -> Vec<u8> {
        self.mask.save()
    }

    /// Replaces the mask with the one `bytes` holds ([`EditMask::load`]).
    ///
    /// # Errors
    /// Bytes that are not a whole, valid mask: the mask in use is kept.
    pub fn load(&mut self, bytes: &[u8]) -> Result<(), EditFileError> {
        self.mask = Arc::new(EditMask::load(bytes)?);
        Ok(())
    }

    /// Forgets every edit.
    pub fn clear(&mut self) {
        self.mask = Arc::new(EditMask::new(self.mask.cell()).unwrap_or_default());
    }

    pub(crate) fn shared(&self) -> Option<Arc<EditMask>> {
        (!self.mask.is_empty()).then(|| self.mask.clone())
    }
}

/// The brush in the field's own coordinates (relative to its center), or what is wrong
/// with it.
fn local_shape(brush: &GrassBrush, (center, basis): (Vec3, Mat3)) -> Result<EditShape, String> {
    let (GrassBrush::Circle { center: c, .. } | GrassBrush::Rect { center: c, .. }) = *brush;
    if !c.is_finite() {
        return Err(format!("its center {c} is not finite"));
    }
    // Into the field's own frame: a turned field's mask turns with it, a scaled field's
    // cells are as much larger (an uneven scale is taken at its mean along X and Z).
    let c = if basis == Mat3::IDENTITY {
        Vec2::new(c.x - center.x, c.z - center.z)
    } else {
        (basis.inverse() * (c - center)).xz()
    };
    let (scale, turn) = (frame_scale(basis), frame_yaw(basis));
    Ok(match *brush {
        GrassBrush::Circle {
            radius, falloff, ..
        } => EditShape::Circle {
            center: c,
            radius: radius / scale,
            falloff: falloff / scale,
        },
        GrassBrush::Rect { half_size, yaw, .. } => EditShape::Rect {
            center: c,
            half_size: half_size / scale,
            yaw: yaw - turn,
        },
    })
}

fn op_of(action: EditAction) -> EditOp {
    match action {
        EditAction::Clear => EditOp::Clear,
        EditAction::Restore => EditOp::Restore,
        EditAction::Mow { keep } => EditOp::Mow { keep },
    }
}

/// The fields an edit may change.
type Editable<'w, 's> = Query<
    'w,
    's,
    (
        &'static GrassField,
        Option<&'static FieldLayout>,
        &'static GlobalTransform,
        &'static mut GrassFieldEdits,
    ),
>;

/// Set on a network client, whose masks follow its server's: the edits sent here are
/// not applied (they are the server's to make), and the first is warned of.
#[derive(Resource, Debug, Default)]
pub(crate) struct RemoteEdits {
    pub(crate) warned: bool,
}

/// Applies the tick's [`GrassEdit`]s, in the order they were sent; a bad one is warned
/// of, naming it, and changes nothing.
pub(crate) fn apply_grass_edits(
    mut messages: MessageReader<GrassEdit>,
    mut fields: Editable,
    remote: Option<ResMut<RemoteEdits>>,
) {
    if let Some(mut remote) = remote {
        for edit in messages.read() {
            if !remote.warned {
                warn!(
                    "GrassEdit of {}: this app's masks follow its server's, so edits sent here \
                     are not applied (send them on the server)",
                    edit.field
                );
                remote.warned = true;
            }
        }
        return;
    }
    for edit in messages.read() {
        if let Err(why) = apply_to(&mut fields, edit) {
            warn!("{why}");
        }
    }
}

/// Why [`apply_edit`] refused an edit (nothing changed); its message names the field and
/// the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GrassEditError {
    /// The world has no field to edit (no field plugin).
    #[error("GrassEdit: the world has no fields to edit")]
    NoFields,
    /// The edit's entity is no [`GrassField`].
    #[error("GrassEdit of {0}: that entity is no GrassField; the edit is dropped")]
    NotAField(Entity),
    /// The brush cannot be placed (a center that is not finite, say).
    #[error("GrassEdit of {field} ({brush:?}): {why}; the field's edits are as they were")]
    Brush {
        /// The field.
        field: Entity,
        /// The brush.
        brush: GrassBrush,
        /// What is wrong with it.
        why: String,
    },
    /// The brush or the action is out of range, or the mask would pass its bounds.
    #[error(
        "GrassEdit of {field} ({brush:?}, {action:?}): {error}; the field's edits are as they were"
    )]
    Refused {
        /// The field.
        field: Entity,
        /// The brush.
        brush: GrassBrush,
        /// The action.
        action: EditAction,
        /// The model's reason.
        error: grass_wind::ModelError,
    },
    /// The field's edit cell cannot make a mask.
    #[error("GrassEdit of {field}: the field's {error}; the edit is dropped")]
    Cell {
        /// The field.
        field: Entity,
        /// The model's reason.
        error: grass_wind::ModelError,
    },
}

/// Applies `edit` now, as the plugin applies a [`GrassEdit`] message (a tool that edits
/// in the same frame, such as the tuning panel's Paint tool, uses it): whether the mask
/// changed, or why the edit was refused, in which case nothing changed. The blades follow
/// when the field plugin's systems next run.
///
/// # Errors
/// A bad brush or action, or an entity that is no field: the message names it.
pub fn apply_edit(world: &mut World, edit: &GrassEdit) -> Result<bool, GrassEditError> {
    let mut state = bevy::ecs::system::SystemState::<Editable>::new(world);
    let Ok(mut fields) = state.get_mut(world) else {
        return Err(GrassEditError::NoFields);
    };
    let changed = apply_to(&mut fields, edit);
    state.apply(world);
    changed
}

fn apply_to(fields: &mut Editable, edit: &GrassEdit) -> Result<bool, GrassEditError> {
    let Ok((field, layout, transform, mut edits)) = fields.get_mut(edit.field) else {
        return Err(GrassEditError::NotAField(edit.field));
    };
    let frame = layout.map_or_else(
        || {
            let (center, basis, _) = FieldLayout::frame_of(transform);
            (center, basis)
        },
        |l| (l.center, l.basis),
    );
    let shape = local_shape(&edit.brush, frame).map_err(|why| GrassEditError::Brush {
        field: edit.field,
        brush: edit.brush,
        why,
    })?;
    let op = op_of(edit.action);
    let refused = |error: grass_wind::ModelError| GrassEditError::Refused {
        field: edit.field,
        brush: edit.brush,
        action: edit.action,
        error,
    };
    // A bad brush or action is refused before the mask is copied.
    shape
        .validate()
        .and_then(|()| op.validate())
        .map_err(refused)?;
    let mut mask = EditMask::clone(&edits.mask);
    if mask.is_empty() && mask.cell() != field.edit_cell {
        mask = EditMask::new(field.edit_cell).map_err(|error| GrassEditError::Cell {
            field: edit.field,
            error,
        })?;
    }
    let report = mask.apply(&shape, &op).map_err(refused)?;
    if report.changed > 0 {
        edits.mask = Arc::new(mask);
    }
    Ok(report.changed > 0)
}

/// Gives each field whose edits changed its new mask: to its layout (the CPU's blades)
/// and to its buffer (the GPU's), without building the field again.
///
/// A buffer of the same size is written in place (the same GPU buffer, so every bind
/// group holding it sees the new mask). One of another size is a new buffer asset, given
/// to the material and the field pass's slots together: a bind group made before it is
/// ready waits for it, rather than keep the old buffer.
pub(crate) fn upload_field_edits(
    mut fields: Query<
        (&GrassFieldEdits, &mut FieldLayout, Option<&mut FieldSlots>),
        Changed<GrassFieldEdits>,
    >,
    mut materials: ResMut<Assets<GrassFieldMaterial>>,
    mut buffers: ResMut<Assets<ShaderBuffer>>,
) {
    for (edits, mut layout, slots) in &mut fields {
        let shared = edits.shared();
        let same = match (&layout.edits, &shared) {
            (None, None) => true,
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            _ => false,
        };
        if same {
            continue;
        }
        // The chunks and slots stay: only the blades' answers and the buffer change.
        let layout = layout.bypass_change_detection();
        layout.edits = shared;
        let Some(mut material) = materials.get_mut(&layout.material) else {
            continue;
        };
        let (params, bytes) = ground_bytes(&material.extension.params, layout);
        material.extension.params = params;
        let resized = layout.gpu_bytes != bytes.len();
        layout.gpu_bytes = bytes.len();
        if resized {
            let ground = buffers.add(ShaderBuffer::new(&bytes, RenderAssetUsages::RENDER_WORLD));
            material.extension.ground = ground.clone();
            if let Some(mut slots) = slots {
                slots.ground = ground;
            }
        } else if let Some(mut buffer) = buffers.get_mut(&material.extension.ground) {
            buffer.data = Some(bytes);
        }
    }
}
