//! Building a field: its blades from the spec, its chunks (one entity, one draw and one
//! box each), the blades' buffer and the material; done again when the field changes.

use bevy::asset::RenderAssetUsages;
use bevy::camera::primitives::Aabb;
use bevy::camera::visibility::{NoAutoAabb, VisibilityRange};
use bevy::mesh::{Indices, MeshTag, PrimitiveTopology};
use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use bevy::render::storage::ShaderBuffer;
use grass_wind::gpu::FieldBlade;
use grass_wind::scatter::Ground;

use super::component::GrassField;
use super::material::{FieldMaterial, FieldParams, GrassFieldMaterial};
use super::winds::FieldWinds;

/// A chunk of a field: a relationship to the field, whose [`FieldChunks`] lists its
/// chunks (despawned with it).
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
#[relationship(relationship_target = FieldChunks)]
pub struct FieldChunkOf(pub Entity);

/// A field's chunks, kept by Bevy from their [`FieldChunkOf`]s.
#[derive(Component, Clone, Debug, Default, PartialEq)]
#[relationship_target(relationship = FieldChunkOf, linked_spawn)]
pub struct FieldChunks(Vec<Entity>);

impl FieldChunks {
    /// The chunk entities.
    pub fn entities(&self) -> &[Entity] {
        &self.0
    }
}

/// A built field's blades, as the GPU holds them, for gameplay's questions
/// ([`GrassFields`](super::GrassFields)); and its chunks' ranges of them.
#[derive(Component, Clone, Debug, Default, PartialEq)]
pub struct FieldBlades {
    /// Every blade, in the order the GPU numbers them.
    pub blades: Vec<FieldBlade>,
    /// Each chunk's first blade, count, and the box that holds its blades.
    pub chunks: Vec<(u32, u32, Vec3, Vec3)>,
    /// Segments per blade.
    pub segments: u32,
    /// The GPU memory the blades take, in bytes.
    pub gpu_bytes: usize,
}

/// Each chunk size's mesh, shared by every chunk of that many blades and segments: two
/// vertices a joint, each naming its blade and its place on the ribbon.
#[derive(Resource, Default)]
pub(crate) struct FieldMeshes(HashMap<(u32, u32), Handle<Mesh>>);

impl FieldMeshes {
    fn get(&mut self, meshes: &mut Assets<Mesh>, blades: u32, segments: u32) -> Handle<Mesh> {
        self.0
            .entry((blades, segments))
            .or_insert_with(|| meshes.add(chunk_mesh(blades, segments)))
            .clone()
    }
}

fn chunk_mesh(blades: u32, segments: u32) -> Mesh {
    let per_blade = 2 * (segments + 1);
    let vertices = (blades * per_blade) as usize;
    let mut places = Vec::with_capacity(vertices);
    for b in 0..blades {
        for k in 0..per_blade {
            places.push([b as f32, k as f32, 0.0]);
        }
    }
    let mut indices = Vec::with_capacity((blades * segments * 6) as usize);
    for b in 0..blades {
        let base = b * per_blade;
        for j in 0..segments {
            let v = base + 2 * j;
            indices.extend_from_slice(&[v, v + 1, v + 2, v + 1, v + 3, v + 2]);
        }
    }
    let mut mesh = Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::RENDER_WORLD,
    );
    mesh.insert_attribute(Mesh::ATTRIBUTE_POSITION, places);
    // Present so the material's vertex colours are on; the shader writes them.
    mesh.insert_attribute(Mesh::ATTRIBUTE_COLOR, vec![[1.0f32; 4]; vertices]);
    mesh.insert_indices(Indices::U32(indices));
    mesh
}

/// Fields that are new or changed, or whose entity moved.
type ChangedFields<'w, 's> = Query<
    'w,
    's,
    (
        Entity,
        &'static GrassField,
        &'static GlobalTransform,
        Option<&'static FieldChunks>,
    ),
    Or<(Changed<GrassField>, Changed<GlobalTransform>)>,
>;

/// Builds every new or changed field again.
#[allow(clippy::too_many_arguments)]
pub(crate) fn build_fields(
    mut commands: Commands,
    fields: ChangedFields,
    winds: Res<FieldWinds>,
    mut field_meshes: ResMut<FieldMeshes>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut buffers: ResMut<Assets<ShaderBuffer>>,
    mut materials: ResMut<Assets<FieldMaterial>>,
    mut reported: Local<HashMap<Entity, String>>,
) {
    for (entity, field, transform, old_chunks) in &fields {
        if let Some(old) = old_chunks {
            for &chunk in old.entities() {
                commands.entity(chunk).despawn();
            }
        }
        if let Err(e) = field.spec.validate() {
            let message = format!("GrassField on {entity}: {e}; it is not drawn");
            if reported.get(&entity) != Some(&message) {
                warn!("{message}");
                reported.insert(entity, message);
            }
            commands.entity(entity).insert(FieldBlades::default());
            continue;
        }
        reported.remove(&entity);
        let centre = transform.translation();
        let centre = if centre.is_finite() {
            centre
        } else {
            Vec3::ZERO
        };
        let ground = match &field.heights {
            Some(heights) => Ground::Heights(&*heights.0),
            None => Ground::Flat,
        };
        let chunks = field.spec.chunks(centre, &ground);
        let mut data = FieldBlades {
            segments: field.spec.segments,
            ..FieldBlades::default()
        };
        let mut bytes = Vec::new();
        for chunk in &chunks {
            data.chunks
                .push((chunk.first, chunk.blades.len() as u32, chunk.min, chunk.max));
            for blade in &chunk.blades {
                blade.write_bytes(&mut bytes);
            }
            data.blades.extend_from_slice(&chunk.blades);
        }
        data.gpu_bytes = bytes.len();
        // A storage buffer is never empty.
        bytes.resize(bytes.len().max(32), 0);
        let blades = buffers.add(ShaderBuffer::new(&bytes, RenderAssetUsages::RENDER_WORLD));
        let material = materials.add(FieldMaterial {
            base: StandardMaterial {
                base_color: Color::WHITE,
                perceptual_roughness: field.roughness,
                double_sided: true,
                cull_mode: None,
                unlit: !field.lit,
                ..default()
            },
            extension: GrassFieldMaterial {
                winds: winds.winds.clone(),
                layers: winds.layers.clone(),
                hashes: winds.hashes.clone(),
                wind_count: winds.count.clone(),
                blades,
                params: FieldParams {
                    root_color: field.root_color.to_linear().to_vec4(),
                    tip_color: field.tip_color.to_linear().to_vec4(),
                    segments: field.spec.segments,
                    curve: field.curve.index(),
                    tip_width: field.tip_width,
                    pad_x: 0,
                },
            },
        });
        for &(first, count, min, max) in &data.chunks {
            if count == 0 {
                continue;
            }
            let mesh = field_meshes.get(&mut meshes, count, field.spec.segments);
            let mut chunk = commands.spawn((
                FieldChunkOf(entity),
                Mesh3d(mesh),
                MeshMaterial3d(material.clone()),
                MeshTag(first),
                Aabb::from_min_max(min, max),
                NoAutoAabb,
                Transform::IDENTITY,
                Visibility::default(),
            ));
            if let Some(start) = field.fade_start.filter(|d| d.is_finite() && *d > 0.0) {
                let end = start + field.fade_distance.max(0.0);
                chunk.insert(VisibilityRange {
                    start_margin: 0.0..0.0,
                    end_margin: start..end,
                    use_aabb: true,
                });
            }
        }
        commands.entity(entity).insert(data);
    }
}
