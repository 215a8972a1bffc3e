//! [`FieldBlades`]: where a field's drawn blade is, with the numbers the shader used.

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use grass_wind::gpu::FieldBlade;
use grass_wind::scatter::BladeId;

use crate::blade::Blade;
use crate::frame::WindFrame;
use crate::pose::BladePose;
use crate::trample::TrampleMap;

use crate::field::component::GrassField;
use crate::field::layout::FieldLayout;

/// One blade of a field: what it is, where it stands, and its pose this tick.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldBladeRef {
    /// The field entity.
    pub field: Entity,
    /// Which blade of the field.
    pub id: BladeId,
    /// The blade as the GPU makes it.
    pub data: FieldBlade,
    /// The blade as a [`Blade`] of the plugin.
    pub blade: Blade,
    /// Where it stands and how it is turned.
    pub transform: GlobalTransform,
}

/// Gameplay's questions about GPU fields: a blade by its id, the blade nearest a point,
/// and their poses this tick, trampled and cut by the [`TrampleMap`]
/// ([`TrampleMap::pose_at`]'s numbers), which the shader computes too (within 1e-4 of
/// the blade's height) wherever a camera's trample window reaches
/// ([`FieldTrampleSettings`](crate::field::FieldTrampleSettings)).
///
/// Each answer makes the blades near the question from the field's seed, as the GPU makes
/// them: nothing is stored, so a field of any size answers as fast.
#[derive(SystemParam)]
pub struct FieldBlades<'w, 's> {
    fields: Query<'w, 's, (Entity, &'static GrassField, &'static FieldLayout)>,
    frame: Res<'w, WindFrame>,
    map: Option<Res<'w, TrampleMap>>,
}

impl FieldBlades<'_, '_> {
    /// Blade `id` of `field`, if the field is built and has it.
    pub fn blade(&self, field: Entity, id: BladeId) -> Option<FieldBladeRef> {
        let (_, spec, layout) = self.fields.get(field).ok()?;
        let data = layout.blade(id)?;
        Some(blade_ref(field, id, data, spec, layout))
    }

    /// The blade whose root is nearest `point` over every field, by ground distance
    /// (X, Z), looking no farther than [`NEAREST_RINGS`] strata from the point the field
    /// holds nearest it; `None` with no blade there.
    ///
    /// [`NEAREST_RINGS`]: grass_wind::scatter::NEAREST_RINGS
    pub fn nearest_blade(&self, point: Vec3) -> Option<FieldBladeRef> {
        let ground = |p: Vec3| Vec2::new(p.x, p.z);
        let at = ground(point);
        let mut best: Option<(f32, FieldBladeRef)> = None;
        for (entity, spec, layout) in &self.fields {
            let Some((id, data)) = layout.nearest(point) else {
                continue;
            };
            let d = ground(data.root).distance_squared(at);
            if best.as_ref().is_none_or(|(b, _)| d < *b) {
                best = Some((d, blade_ref(entity, id, data, spec, layout)));
            }
        }
        best.map(|(_, blade)| blade)
    }

    /// The pose `blade` has this tick, trampled and cut as the map says.
    pub fn pose(&self, blade: &FieldBladeRef) -> BladePose {
        let time = self.frame.time();
        match &self.map {
            Some(map) => map.pose_at(&self.frame, &blade.blade, &blade.transform, time),
            None => self.frame.pose_at(&blade.blade, &blade.transform, time),
        }
    }
}

pub(crate) fn blade_ref(
    field: Entity,
    id: BladeId,
    data: FieldBlade,
    spec: &GrassField,
    layout: &FieldLayout,
) -> FieldBladeRef {
    let blade = Blade::new(data.height, layout.spec.segments)
        .with_influence(spec.curve.with_exponent(data.exponent))
        .with_stiffness(data.stiffness);
    FieldBladeRef {
        field,
        id,
        data,
        blade,
        transform: GlobalTransform::from(
            Transform::from_translation(data.root).with_rotation(data.rotation()),
        ),
    }
}
