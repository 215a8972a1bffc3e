//! What the field cull works on, as extracted from the main world each frame: each
//! field's slots, chunks, meshes and chunk boxes, the kept blades' buffers and the
//! cameras of lower detail.

use bevy::camera::primitives::Aabb;
use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use bevy::render::Extract;
use bevy::render::storage::ShaderBuffer;
use bevy::render::sync_world::MainEntity;

use super::rows::chunk_center;
use crate::field::build::{FieldChunkOf, FieldLevel};
use crate::field::cameras::FieldCameras;
use crate::field::component::{FieldShadows, GrassField};
use crate::field::drawn::FieldDrawn;
use crate::field::layout::FieldLayout;
use crate::field::slots::{FieldSlots, NO_SLOT};
use crate::field::thin::Fades;

/// One field, as extracted for the cull.
pub(super) struct CullField {
    pub(super) ground: AssetId<ShaderBuffer>,
    pub(super) instances: AssetId<ShaderBuffer>,
    /// The blades' marks, which the cull sets on the blades it keeps.
    pub(super) marks: AssetId<ShaderBuffer>,
    pub(super) capacity: u32,
    pub(super) draws: Vec<[u32; 4]>,
    /// The near and the far level's mesh (one blade's ribbon each).
    pub(super) meshes: [Option<AssetId<Mesh>>; 2],
    /// Whether its blades cast shadows (its [`FieldShadows`] is not `Off`).
    pub(super) casts: bool,
    /// The center of each chunk of `draws`, which the cull places nearest first.
    pub(super) centers: Vec<Vec3>,
    /// Each slot's chunk box in the world (center, half extents), from its entity's.
    pub(super) boxes: HashMap<u32, (Vec3, Vec3)>,
    /// The most a blade's ribbon reaches across from its spine (half its widest width,
    /// widened as much as its level may widen it).
    pub(super) widest: f32,
}

/// What the field cull works on this frame, as extracted.
#[derive(Resource, Default)]
pub(super) struct FieldCullWork {
    pub(super) fields: Vec<(Entity, CullField)>,
    /// Each chunk entity in view of any: its field, slot and level.
    pub(super) chunks: Vec<(MainEntity, Entity, u32, u32)>,
    pub(super) drawn: Option<(AssetId<ShaderBuffer>, AssetId<ShaderBuffer>, u32, u32)>,
    /// The cameras of lower detail ([`FieldCameras::cameras`]).
    pub(super) details: Vec<(Vec3, f32)>,
}

/// A chunk entity as the cull reads it: its field, slot, level and mesh.
type CullChunk<'a> = (
    Entity,
    &'a FieldChunkOf,
    &'a bevy::mesh::MeshTag,
    &'a FieldLevel,
    &'a Mesh3d,
    &'a Aabb,
    &'a GlobalTransform,
);

pub(super) fn extract_cull(
    fields: Extract<Query<(Entity, &FieldSlots, &GrassField, &FieldLayout)>>,
    chunks: Extract<Query<CullChunk>>,
    drawn: Extract<Option<Res<FieldDrawn>>>,
    cameras: Extract<Option<Res<FieldCameras>>>,
    mut work: ResMut<FieldCullWork>,
) {
    work.drawn = drawn
        .as_ref()
        .map(|d| (d.buffer.id(), d.counts.id(), d.instances_per_view, d.views));
    work.details = cameras
        .as_ref()
        .map_or_else(Vec::new, |c| c.cameras.clone());
    let mut of_field: HashMap<Entity, CullField> = fields
        .iter()
        .filter(|(_, slots, ..)| !slots.draws.is_empty())
        .map(|(entity, slots, field, layout)| {
            (
                entity,
                CullField {
                    ground: slots.ground.id(),
                    instances: slots.instances.id(),
                    marks: slots.marks.id(),
                    capacity: slots.capacity(),
                    draws: slots.draws.clone(),
                    meshes: [None, None],
                    casts: field.shadows != FieldShadows::Off,
                    centers: slots
                        .draws
                        .iter()
                        .map(|d| chunk_center(layout, d[1]))
                        .collect(),
                    boxes: HashMap::new(),
                    widest: widest_reach(field, layout),
                },
            )
        })
        .collect();
    work.chunks.clear();
    for (entity, of, tag, level, mesh, aabb, at) in &chunks {
        let Some(field) = of_field.get_mut(&of.0) else {
            continue;
        };
        if tag.0 == NO_SLOT || level.0 > 1 {
            continue;
        }
        field.meshes[level.0 as usize] = Some(mesh.0.id());
        field
            .boxes
            .entry(tag.0)
            .or_insert_with(|| world_box(aabb, at));
        work.chunks
            .push((MainEntity::from(entity), of.0, tag.0, level.0));
    }
    work.fields = of_field.drain().collect();
    work.fields.sort_by_key(|(entity, _)| *entity);
}

/// A chunk entity's box in the world: its center, and its half extents along the
/// world's axes.
fn world_box(aabb: &Aabb, at: &GlobalTransform) -> (Vec3, Vec3) {
    let affine = at.affine();
    let center = affine.transform_point3a(aabb.center);
    let m = affine.matrix3;
    let h = aabb.half_extents;
    let half = m.x_axis.abs() * h.x + m.y_axis.abs() * h.y + m.z_axis.abs() * h.z;
    (center.into(), half.into())
}

/// How far a blade's ribbon of `field` may reach across from its spine, at most: half
/// its widest width (patches widen a blade by up to their share) times the most its
/// level widens it (a chunk's blades over those its far level draws).
fn widest_reach(field: &GrassField, layout: &FieldLayout) -> f32 {
    let fades = Fades::of(field);
    let widen = if fades.lod.is_some() && fades.far_blades > 0 {
        fades.per_chunk as f32 / fades.far_blades as f32
    } else {
        1.0
    };
    let patches = layout
        .spec
        .variation
        .as_ref()
        .map_or(0.0, |v| v.width.abs());
    let widest = layout.spec.width.start.max(layout.spec.width.end).max(0.0);
    widest * (1.0 + patches) * widen.max(1.0)
}
