//! Each camera's detail: [`FieldCamera`] on a camera draws every GPU field at a lower
//! setting for that camera alone (a minimap, a small far view, a second player's half of
//! a split screen), while the other cameras draw them in full. Each frame the cameras
//! with a detail under 1 are written to one small buffer every field's vertex shader
//! reads ([`FieldCameras`]); a view finds its camera there by its position (a shadow view
//! by the position of the camera it serves, so its shadows thin with its blades).

use bevy::asset::RenderAssetUsages;
use bevy::camera::primitives::Aabb;
use bevy::camera::visibility::VisibilityRange;
use bevy::platform::collections::HashSet;
use bevy::prelude::*;
use bevy::render::storage::ShaderBuffer;

use crate::field::build::{FieldChunkOf, FieldLevel};
use crate::field::component::GrassField;
use crate::field::thin::Fades;

/// The most cameras with a detail under 1 that the fields tell apart; past these, a camera
/// draws in full (reported once).
pub const MAX_FIELD_CAMERAS: usize = 16;

/// How a camera draws the GPU fields: put it on a camera entity.
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default, Debug, PartialEq)]
pub struct FieldCamera {
    /// The share of each field's distances this camera draws its detail to, in (0, 1]:
    /// for this camera every distance a field's level of detail, fade and shadow range
    /// are measured at is divided by it, so at 0.25 the far level takes over, the blades
    /// fade out and their shadows end at a quarter of the field's own distances, and the
    /// chunks are kept within a quarter of its draw range. On the CPU,
    /// [`GrassField::blade_scale`] at the distance divided by the detail says what the
    /// camera draws. A value outside (0, 1] is reported once and the camera draws in
    /// full. Two cameras at the same position share the first one's detail.
    pub detail: f32,
}

impl Default for FieldCamera {
    fn default() -> Self {
        Self { detail: 1.0 }
    }
}

impl FieldCamera {
    /// The detail, or why it is refused.
    pub fn checked_detail(&self) -> Result<f32, grass_wind::ModelError> {
        let d = self.detail;
        if d > 0.0 && d <= 1.0 {
            Ok(d)
        } else {
            Err(grass_wind::ModelError::new(
                "detail",
                d,
                "FieldCamera::detail must be in (0, 1]",
            ))
        }
    }
}

/// The cameras that draw the fields at less than their full detail, as the fields'
/// vertex shaders read them (their material's binding 110), kept by the field plugin.
#[derive(Resource, Debug, Clone, Default)]
pub struct FieldCameras {
    /// How many cameras, as a `u32` padded to 16 bytes, then [`MAX_FIELD_CAMERAS`]
    /// `vec4<f32>`s: each camera's position and detail.
    pub buffer: Handle<ShaderBuffer>,
    /// This frame's cameras with a detail under 1: where each is and its detail.
    pub cameras: Vec<(Vec3, f32)>,
    /// Their entities, in the same order.
    entities: Vec<Entity>,
}

impl FieldCameras {
    /// The least detail of any active camera (1 with none under it): the chunks'
    /// distance culling follows it, so no camera misses a blade it draws.
    pub fn floor(&self) -> f32 {
        self.cameras.iter().map(|(_, d)| *d).fold(1.0, f32::min)
    }

    /// The detail camera `entity` draws the fields at, as listed last (1 for a camera
    /// not listed: in full, refused or past [`MAX_FIELD_CAMERAS`]).
    pub fn detail_of(&self, entity: Entity) -> f32 {
        self.entities
            .iter()
            .position(|e| *e == entity)
            .map_or(1.0, |i| self.cameras[i].1)
    }

    /// The detail the fields are drawn at for a view from `eye`, as the vertex shader
    /// finds it: the first listed camera there, else 1.
    pub fn detail_at(&self, eye: Vec3) -> f32 {
        self.cameras
            .iter()
            .find(|(at, _)| *at == eye)
            .map_or(1.0, |(_, d)| *d)
    }

    /// The buffer's bytes for `cameras`.
    pub fn bytes(cameras: &[(Vec3, f32)]) -> Vec<u8> {
        let count = cameras.len().min(MAX_FIELD_CAMERAS);
        let mut words = vec![0u32; 4 + 4 * MAX_FIELD_CAMERAS];
        words[0] = count as u32;
        for (i, (at, detail)) in cameras[..count].iter().enumerate() {
            for (k, v) in [at.x, at.y, at.z, *detail].into_iter().enumerate() {
                words[4 + 4 * i + k] = v.to_bits();
            }
        }
        words.iter().flat_map(|w| w.to_le_bytes()).collect()
    }
}

/// Lists the active 3D cameras whose [`FieldCamera`] detail is under 1 and writes them
/// to the fields' buffer when they change. After the transforms, before visibility.
pub(crate) fn upload_field_cameras(
    cameras: Query<(Entity, &Camera, &GlobalTransform, &FieldCamera), With<Camera3d>>,
    mut table: ResMut<FieldCameras>,
    mut buffers: ResMut<Assets<ShaderBuffer>>,
    mut reported: Local<HashSet<Entity>>,
) {
    let mut listed: Vec<(Entity, Vec3, f32)> = Vec::new();
    for (entity, camera, at, field_camera) in &cameras {
        if !camera.is_active {
            continue;
        }
        match field_camera.checked_detail() {
            Ok(d) if d < 1.0 => listed.push((entity, at.translation(), d)),
            Ok(_) => {}
            Err(e) => {
                if reported.insert(entity) {
                    warn!("FieldCamera on {entity}: {e}; the camera draws the fields in full");
                }
            }
        }
    }
    listed.sort_by_key(|(entity, _, _)| *entity);
    if listed.len() > MAX_FIELD_CAMERAS {
        for (entity, _, _) in listed.drain(MAX_FIELD_CAMERAS..) {
            if reported.insert(entity) {
                warn!(
                    "FieldCamera on {entity}: more than {MAX_FIELD_CAMERAS} cameras with a \
                     detail under 1; this one draws the fields in full"
                );
            }
        }
    }
    let cameras: Vec<(Vec3, f32)> = listed.iter().map(|(_, at, d)| (*at, *d)).collect();
    let entities: Vec<Entity> = listed.iter().map(|(e, _, _)| *e).collect();
    if table.buffer == Handle::default() {
        table.buffer = buffers.add(ShaderBuffer::new(
            &FieldCameras::bytes(&cameras),
            RenderAssetUsages::default(),
        ));
    } else if table.cameras != cameras
        && let Some(mut buffer) = buffers.get_mut(&table.buffer)
    {
        buffer.data = Some(FieldCameras::bytes(&cameras));
    }
    if table.cameras != cameras || table.entities != entities {
        table.cameras = cameras;
        table.entities = entities;
    }
}

/// The least detail a chunk's distance culling was set for.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub(crate) struct FieldChunkDetail(f32);

/// Sets each chunk's distance culling for the least detail of any camera: a far level
/// starts culling nearer by as much, so a camera of lower detail, whose far level starts
/// nearer, finds its far chunks there. After the cameras' table, before visibility.
pub(crate) fn cull_chunks_for_detail(
    mut commands: Commands,
    table: Res<FieldCameras>,
    fields: Query<&GrassField>,
    chunks: Query<(
        Entity,
        &FieldChunkOf,
        &FieldLevel,
        &Aabb,
        Option<&FieldChunkDetail>,
    )>,
) {
    let floor = table.floor();
    for (entity, of, level, aabb, applied) in &chunks {
        if applied.map_or(1.0, |a| a.0) == floor {
            continue;
        }
        let Ok(field) = fields.get(of.0) else {
            continue;
        };
        let slack = Vec3::from(aabb.half_extents).length();
        let mut chunk = commands.entity(entity);
        match Fades::of(field).culling_at(level.0, slack, floor) {
            Some(range) => chunk.insert((range, FieldChunkDetail(floor))),
            None => chunk
                .remove::<VisibilityRange>()
                .insert(FieldChunkDetail(floor)),
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_detail_outside_zero_to_one_is_named_with_the_limit() {
        for bad in [0.0, -0.5, 1.5, f32::NAN, f32::INFINITY] {
            let e = FieldCamera { detail: bad }
                .checked_detail()
                .expect_err("refused");
            let text = e.to_string();
            assert!(
                text.contains("detail") && text.contains("(0, 1]"),
                "{bad}: {text}"
            );
        }
        for good in [1e-3, 0.25, 1.0] {
            assert_eq!(FieldCamera { detail: good }.checked_detail(), Ok(good));
        }
    }

    #[test]
    fn the_buffer_lists_each_camera_as_the_shader_reads_it() {
        let cameras = [(Vec3::new(1.0, 2.0, -3.0), 0.5), (Vec3::splat(7.0), 0.25)];
        let bytes = FieldCameras::bytes(&cameras);
        assert_eq!(bytes.len(), 16 + 16 * MAX_FIELD_CAMERAS);
        let word = |i: usize| u32::from_le_bytes(bytes[i * 4..i * 4 + 4].try_into().unwrap());
        assert_eq!(word(0), 2);
        let floats: Vec<f32> = (4..12).map(|i| f32::from_bits(word(i))).collect();
        assert_eq!(floats, [1.0, 2.0, -3.0, 0.5, 7.0, 7.0, 7.0, 0.25]);
        assert!((12..4 + 4 * MAX_FIELD_CAMERAS).all(|i| word(i) == 0));
        // More than fit: the first ones.
        let many = vec![(Vec3::ONE, 0.5); MAX_FIELD_CAMERAS + 3];
        assert_eq!(FieldCameras::bytes(&many).len(), bytes.len());
        let table = FieldCameras {
            cameras: cameras.to_vec(),
            ..FieldCameras::default()
        };
        assert_eq!(table.detail_at(Vec3::splat(7.0)), 0.25);
        assert_eq!(table.detail_at(Vec3::ZERO), 1.0);
    }
}
