//! [`GrassFields`]: where a field's drawn blade is, with the numbers the shader used.

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use grass_wind::gpu::FieldBlade;

use crate::blade::Blade;
use crate::frame::WindFrame;
use crate::pose::BladePose;
use crate::trample::TrampleMap;

use super::build::FieldBlades;
use super::component::GrassField;

/// One blade of a field: what it is, where it stands, and its pose this tick.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldBladeRef {
    /// The field entity.
    pub field: Entity,
    /// The blade's index in the field (the GPU's numbering).
    pub index: usize,
    /// The blade as the GPU holds it.
    pub data: FieldBlade,
    /// The blade as a [`Blade`] of the plugin.
    pub blade: Blade,
    /// Where it stands and how it is turned.
    pub transform: GlobalTransform,
}

/// Gameplay's questions about GPU fields: a blade by its index, the blade nearest a point,
/// and their poses this tick, trampled and cut by the [`TrampleMap`]
/// ([`TrampleMap::pose_at`]'s numbers), which the shader computes too (within 1e-4 of
/// the blade's height) wherever a camera's trample window reaches
/// ([`FieldTrampleSettings`](super::FieldTrampleSettings)).
#[derive(SystemParam)]
pub struct GrassFields<'w, 's> {
    fields: Query<'w, 's, (Entity, &'static GrassField, &'static FieldBlades)>,
    frame: Res<'w, WindFrame>,
    map: Option<Res<'w, TrampleMap>>,
}

impl GrassFields<'_, '_> {
    /// Blade `index` of `field`, if the field is built and has it.
    pub fn blade(&self, field: Entity, index: usize) -> Option<FieldBladeRef> {
        let (_, spec, blades) = self.fields.get(field).ok()?;
        let data = *blades.blades.get(index)?;
        Some(blade_ref(field, index, data, spec, blades))
    }

    /// The blade whose root is nearest `point` over every field, by ground distance
    /// (X, Z); `None` with no blade at all.
    pub fn nearest_blade(&self, point: Vec3) -> Option<FieldBladeRef> {
        let mut best: Option<(f32, Entity, usize)> = None;
        let ground = |p: Vec3| Vec2::new(p.x, p.z);
        let at = ground(point);
        for (entity, _, blades) in &self.fields {
            for &(first, count, min, max) in &blades.chunks {
                // Skip chunks whose box is farther than the best blade so far.
                let nearest = at.clamp(ground(min), ground(max));
                if best.is_some_and(|(d, ..)| nearest.distance_squared(at) > d) {
                    continue;
                }
                let range = first as usize..(first + count) as usize;
                for (k, blade) in blades.blades[range.clone()].iter().enumerate() {
                    let d = ground(blade.root).distance_squared(at);
                    if best.is_none_or(|(b, ..)| d < b) {
                        best = Some((d, entity, range.start + k));
                    }
                }
            }
        }
        let (_, field, index) = best?;
        self.blade(field, index)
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
    index: usize,
    data: FieldBlade,
    spec: &GrassField,
    blades: &FieldBlades,
) -> FieldBladeRef {
    let blade = Blade::new(data.height, blades.segments)
        .with_influence(spec.curve.with_exponent(data.exponent))
        .with_stiffness(data.stiffness);
    FieldBladeRef {
        field,
        index,
        data,
        blade,
        transform: GlobalTransform::from(
            Transform::from_translation(data.root).with_rotation(data.rotation()),
        ),
    }
}
