//! [`FieldBladeAnchor`]: a CPU blade standing where a field's drawn blade stands, so that
//! gameplay (a [`BladeAttachment`](crate::BladeAttachment), a query of its
//! [`BladePose`](crate::BladePose)) can follow a blade the GPU draws.

use bevy::platform::collections::HashMap;
use bevy::prelude::*;

use grass_wind::scatter::BladeId;

use crate::blade::Blade;

use crate::field::component::GrassField;
use crate::field::edits::GrassFieldEdits;
use crate::field::layout::FieldLayout;
use crate::field::query::blade_ref;

/// Makes its entity the CPU twin of blade `id` of the field on entity `field`: the
/// plugin gives it that blade's [`Blade`] and transform (again whenever the field is
/// rebuilt), so its [`BladePose`](crate::BladePose) each tick is the pose the shader
/// draws (within 1e-4 of the blade's height, as
/// [`FieldBlades::pose`](crate::field::FieldBlades::pose) is) and a
/// [`BladeAttachment`](crate::BladeAttachment) on it follows the drawn blade.
///
/// The entity should have no parent (its transform is written in world space). An id
/// the field does not have, or no longer has (cleared by a
/// [`GrassEdit`](crate::field::GrassEdit)), is reported once, and the entity left as it
/// was; a mowed blade's twin is mowed too.
///
/// ```no_run
/// # use bevy::prelude::*;
/// # use bevy_grass_wind::prelude::*;
/// # use bevy_grass_wind::field::{FieldBladeAnchor, FieldBlades};
/// fn flower_on_nearest(mut commands: Commands, fields: FieldBlades) {
///     let Some(blade) = fields.nearest_blade(Vec3::ZERO) else { return };
///     let anchor = commands.spawn(FieldBladeAnchor::new(blade.field, blade.id)).id();
///     commands.spawn((BladeAttachment::tip(anchor), Transform::default()));
/// }
/// ```
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq, Eq)]
#[reflect(Component, Debug)]
#[require(Blade, Transform)]
pub struct FieldBladeAnchor {
    /// The field entity.
    pub field: Entity,
    /// Which blade of the field.
    pub id: BladeId,
}

impl FieldBladeAnchor {
    /// The twin of blade `id` of `field`.
    pub fn new(field: Entity, id: BladeId) -> Self {
        Self { field, id }
    }
}

/// The fields anchors stand in: their layouts, and their edits (which reach the layout
/// without building it again).
type AnchoredFields<'w, 's> = Query<
    'w,
    's,
    (
        Ref<'static, FieldLayout>,
        &'static GrassField,
        Option<Ref<'static, GrassFieldEdits>>,
    ),
>;

/// Gives each new or changed anchor, and each anchor whose field was rebuilt, its blade.
pub(crate) fn anchor_field_blades(
    fields: AnchoredFields,
    mut anchors: Query<(
        Entity,
        Ref<FieldBladeAnchor>,
        &mut Blade,
        &mut Transform,
        &mut GlobalTransform,
    )>,
    mut reported: Local<HashMap<Entity, String>>,
) {
    for (entity, anchor, mut blade, mut transform, mut global) in &mut anchors {
        let Ok((layout, field, edits)) = fields.get(anchor.field) else {
            // Not built yet, or not a field.
            continue;
        };
        // An edit reaches the layout without building it again: it is asked again too.
        if !(anchor.is_changed() || layout.is_changed() || edits.is_some_and(|e| e.is_changed())) {
            continue;
        }
        let Some(data) = layout.blade(anchor.id) else {
            let (cx, cz) = layout.spec.grid();
            let message = format!(
                "FieldBladeAnchor on {entity}: the field {} has no blade {:?} (it has {cx} x \
                 {cz} chunks of {} draws, some dropped by the rim, the density or the \
                 field's edits); the anchor is left where it was",
                anchor.field,
                anchor.id,
                layout.spec.blades_per_chunk()
            );
            if reported.get(&entity) != Some(&message) {
                warn!("{message}");
                reported.insert(entity, message);
            }
            continue;
        };
        reported.remove(&entity);
        let twin = blade_ref(anchor.field, anchor.id, data, field, &layout);
        if *blade != twin.blade {
            *blade = twin.blade;
        }
        *transform = twin.transform.compute_transform();
        *global = twin.transform;
    }
}
