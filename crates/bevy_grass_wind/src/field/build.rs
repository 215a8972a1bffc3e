//! Building a field: its blades from the spec, its chunks (one entity, one draw and one
//! box each), the blades' buffer and the material; done again when the field changes.

use bevy::asset::AssetLoadFailedEvent;
use bevy::asset::RenderAssetUsages;
use bevy::camera::primitives::Aabb;
use bevy::camera::visibility::{NoAutoAabb, VisibilityRange};
use bevy::ecs::system::SystemParam;
use bevy::mesh::{Indices, MeshTag, PrimitiveTopology};
use bevy::platform::collections::{HashMap, HashSet};
use bevy::prelude::*;
use bevy::render::storage::ShaderBuffer;
use grass_wind::gpu::FieldBlade;
use grass_wind::scatter::{Grid, Ground};

use super::component::GrassField;
use super::material::{FieldMaterial, FieldParams, GrassFieldMaterial};
use super::trample::FieldTrample;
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

/// Each chunk size's mesh, shared by every chunk of that many blades drawn through the
/// same joints at the same level: two vertices a joint, each naming its blade, its place
/// on the ribbon and its level.
#[derive(Resource, Default)]
pub(crate) struct FieldMeshes(HashMap<(u32, Vec<u32>, u32), Handle<Mesh>>);

impl FieldMeshes {
    fn get(
        &mut self,
        meshes: &mut Assets<Mesh>,
        blades: u32,
        joints: &[u32],
        level: u32,
    ) -> Handle<Mesh> {
        self.0
            .entry((blades, joints.to_vec(), level))
            .or_insert_with(|| meshes.add(chunk_mesh(blades, joints, level)))
            .clone()
    }
}

/// A mesh of `blades` ribbons through `joints` (of the field's, 0 the root): vertex
/// positions are (blade, 2 × joint + side, level), which the shader reads.
pub(crate) fn chunk_mesh(blades: u32, joints: &[u32], level: u32) -> Mesh {
    let per_blade = 2 * joints.len() as u32;
    let vertices = (blades * per_blade) as usize;
    let mut places = Vec::with_capacity(vertices);
    for b in 0..blades {
        for &j in joints {
            for side in 0..2 {
                places.push([b as f32, (2 * j + side) as f32, level as f32]);
            }
        }
    }
    let segments = per_blade / 2 - 1;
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

/// The distance ranges, from a blade's root to the camera, over which a field's levels
/// fade (the shader's `field_dither`), and the chunk ranges that cull by them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Fades {
    /// The LOD cross-fade, if the field has a valid LOD.
    pub lod: Option<(f32, f32)>,
    /// The field's own fade-out, if it has one.
    pub fade: Option<(f32, f32)>,
}

impl Fades {
    pub(crate) fn of(field: &GrassField) -> Self {
        let lod = field
            .checked_lod()
            .ok()
            .flatten()
            .map(|lod| (lod.distance, lod.distance + lod.margin));
        let fade = field
            .fade_start
            .filter(|d| d.is_finite() && *d >= 0.0)
            .map(|start| {
                let margin = field.fade_distance;
                let margin = if margin.is_finite() {
                    margin.max(0.0)
                } else {
                    0.0
                };
                (start, start + margin)
            });
        Self { lod, fade }
    }

    /// The culling range of a chunk at `level` (0 near, 1 far) whose blades' roots lie
    /// within `slack` of its box's centre: it is drawn wherever any of its blades is,
    /// so culling never hides a blade the dither would show. `None`: never culled by
    /// distance.
    pub(crate) fn culling(&self, level: u32, slack: f32) -> Option<VisibilityRange> {
        let (from, to) = match (level, self.lod, self.fade) {
            (0, Some((_, end)), _) | (0, None, Some((_, end))) => (0.0, end + slack),
            (0, None, None) => return None,
            (_, Some((start, _)), fade) => (
                (start - slack).max(0.0),
                fade.map_or(1e30, |(_, end)| end + slack),
            ),
            (_, None, _) => return None,
        };
        // Not abrupt, so Bevy turns the shader's dither on; only the outer ends cull.
        let to = to.max(from + 1e-3);
        Some(VisibilityRange {
            start_margin: from..from,
            end_margin: from..to,
            use_aabb: true,
        })
    }
}

/// A field's images read into grids, or why one could not be.
fn image_grid(images: &Assets<Image>, handle: &Handle<Image>) -> Result<Option<Grid>, String> {
    let Some(image) = images.get(handle) else {
        return Ok(None);
    };
    let size = image.size();
    if image.data.is_none() {
        return Err(format!(
            "image {:?} keeps no pixels in the main world (load it with \
             RenderAssetUsages::MAIN_WORLD)",
            handle.path()
        ));
    }
    let srgb = image.texture_descriptor.format.is_srgb();
    let mut values = Vec::with_capacity((size.x * size.y) as usize);
    for y in 0..size.y {
        for x in 0..size.x {
            let color = image
                .get_color_at(x, y)
                .map_err(|e| format!("image {:?}: {e}", handle.path()))?;
            // The stored value, whatever the colour space.
            values.push(if srgb {
                color.to_srgba().red
            } else {
                color.to_linear().red
            });
        }
    }
    Grid::new(size.x, size.y, values)
        .map(Some)
        .map_err(|e| format!("image {:?}: {e}", handle.path()))
}

/// What [`build_fields`] remembers between ticks.
#[derive(Default)]
pub(crate) struct BuildState {
    /// The last fault reported for each field, so each is reported once.
    reported: HashMap<Entity, String>,
    /// Fields waiting for their images.
    waiting: HashSet<Entity>,
    /// Images that failed to load, and why.
    failed: HashMap<AssetId<Image>, String>,
}

impl BuildState {
    fn report(&mut self, entity: Entity, message: String) {
        if self.reported.get(&entity) != Some(&message) {
            warn!("{message}");
            self.reported.insert(entity, message);
        }
    }
}

/// Every field with its chunks and whether it or its entity changed.
type Fields<'w, 's> = Query<
    'w,
    's,
    (
        Entity,
        Ref<'static, GrassField>,
        Ref<'static, GlobalTransform>,
        Option<&'static FieldChunks>,
    ),
>;

/// The assets a field is built into.
#[derive(SystemParam)]
pub(crate) struct FieldAssets<'w> {
    field_meshes: ResMut<'w, FieldMeshes>,
    meshes: ResMut<'w, Assets<Mesh>>,
    buffers: ResMut<'w, Assets<ShaderBuffer>>,
    materials: ResMut<'w, Assets<FieldMaterial>>,
    images: Res<'w, Assets<Image>>,
}

/// Builds every field that is new or changed, whose entity moved, or whose images loaded
/// or changed; a field waits for its images to load.
pub(crate) fn build_fields(
    mut commands: Commands,
    fields: Fields,
    (winds, trample): (Res<FieldWinds>, Res<FieldTrample>),
    mut assets: FieldAssets,
    mut image_events: MessageReader<AssetEvent<Image>>,
    mut failed: MessageReader<AssetLoadFailedEvent<Image>>,
    mut state: Local<BuildState>,
) {
    let changed: HashSet<AssetId<Image>> = image_events
        .read()
        .filter_map(|e| match e {
            AssetEvent::LoadedWithDependencies { id } | AssetEvent::Modified { id } => Some(*id),
            _ => None,
        })
        .collect();
    for f in failed.read() {
        state.failed.insert(f.id, f.error.to_string());
    }
    for (entity, field, transform, old_chunks) in &fields {
        let uses = |h: Option<&Handle<Image>>| h.is_some_and(|h| changed.contains(&h.id()));
        let dirty = field.is_changed()
            || transform.is_changed()
            || state.waiting.contains(&entity)
            || uses(field.heightmap.as_ref().map(|h| &h.image))
            || uses(field.density_map.as_ref());
        if !dirty {
            continue;
        }
        state.waiting.remove(&entity);
        // The images, once loaded; a failed one is reported and left out.
        let mut grids = [None, None];
        let mut wait = false;
        for (slot, (what, handle)) in [
            ("heightmap", field.heightmap.as_ref().map(|h| &h.image)),
            ("density map", field.density_map.as_ref()),
        ]
        .into_iter()
        .enumerate()
        {
            let Some(handle) = handle else { continue };
            if let Some(error) = state.failed.get(&handle.id()).cloned() {
                state.report(
                    entity,
                    format!("GrassField on {entity}: its {what} did not load ({error}); built without it"),
                );
                continue;
            }
            match image_grid(&assets.images, handle) {
                Ok(Some(grid)) => grids[slot] = Some(grid),
                Ok(None) => wait = true,
                Err(e) => state.report(
                    entity,
                    format!("GrassField on {entity}: its {what}: {e}; built without it"),
                ),
            }
        }
        if wait {
            state.waiting.insert(entity);
            continue;
        }
        if let Some(old) = old_chunks {
            for &chunk in old.entities() {
                commands.entity(chunk).despawn();
            }
        }
        if let Err(e) = field.spec.validate() {
            state.report(
                entity,
                format!("GrassField on {entity}: {e}; it is not drawn"),
            );
            commands.entity(entity).insert(FieldBlades::default());
            continue;
        }
        if let Err(e) = field.checked_lod() {
            state.report(
                entity,
                format!("GrassField on {entity}: {e}; drawn without its level of detail"),
            );
        } else {
            state.reported.remove(&entity);
        }
        let [heightmap, density] = grids;
        let data = field_blades(&field, transform.translation(), heightmap, density);
        let data = spawn_chunks(
            &mut commands,
            entity,
            &field,
            data,
            (&winds, &trample),
            &mut assets,
        );
        commands.entity(entity).insert(data);
    }
}

/// The field's blades and chunks, on the ground its height function or heightmap gives,
/// thinned by its density map.
fn field_blades(
    field: &GrassField,
    centre: Vec3,
    heightmap: Option<Grid>,
    density: Option<Grid>,
) -> FieldBlades {
    let centre = if centre.is_finite() {
        centre
    } else {
        Vec3::ZERO
    };
    let half = field.spec.half_extents;
    let map_height = field
        .heightmap
        .as_ref()
        .map_or(0.0, |h| if h.height.is_finite() { h.height } else { 0.0 });
    let from_map = heightmap.map(|grid| move |p: Vec2| grid.at(half, p) * map_height);
    let ground = match (&from_map, &field.heights) {
        (Some(map), _) => Ground::Heights(map),
        (None, Some(heights)) => Ground::Heights(&*heights.0),
        (None, None) => Ground::Flat,
    };
    let scale = |p: Vec2| density.as_ref().map_or(1.0, |grid| grid.at(half, p));
    let chunks = field.spec.chunks_with(centre, &ground, &scale);
    let mut data = FieldBlades {
        segments: field.spec.segments,
        ..FieldBlades::default()
    };
    for chunk in &chunks {
        data.chunks
            .push((chunk.first, chunk.blades.len() as u32, chunk.min, chunk.max));
        data.blades.extend_from_slice(&chunk.blades);
    }
    data.gpu_bytes = data.blades.len() * FieldBlade::SIZE;
    data
}

/// Uploads the blades, makes the material and spawns the chunks (near and, with a LOD,
/// far); returns the blades for the field's entity.
fn spawn_chunks(
    commands: &mut Commands,
    entity: Entity,
    field: &GrassField,
    data: FieldBlades,
    (winds, trample): (&FieldWinds, &FieldTrample),
    assets: &mut FieldAssets,
) -> FieldBlades {
    let mut bytes = Vec::with_capacity(data.gpu_bytes.max(32));
    for blade in &data.blades {
        blade.write_bytes(&mut bytes);
    }
    // A storage buffer is never empty.
    bytes.resize(bytes.len().max(32), 0);
    let blades = assets
        .buffers
        .add(ShaderBuffer::new(&bytes, RenderAssetUsages::RENDER_WORLD));
    let fades = Fades::of(field);
    // The LOD, if it is valid (as `fades.lod` says).
    let lod = fades.lod.and(field.lod);
    let material = assets.materials.add(FieldMaterial {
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
            trample: trample.buffer.clone(),
            params: FieldParams {
                root_color: field.root_color.to_linear().to_vec4(),
                tip_color: field.tip_color.to_linear().to_vec4(),
                segments: field.spec.segments,
                curve: field.curve.index(),
                tip_width: field.tip_width,
                lod: u32::from(fades.lod.is_some()),
                lod_start: fades.lod.map_or(f32::MAX, |l| l.0),
                lod_end: fades.lod.map_or(f32::MAX, |l| l.1),
                fade_start: fades.fade.map_or(f32::MAX, |f| f.0),
                fade_end: fades.fade.map_or(f32::MAX, |f| f.1),
            },
        },
    });
    let segments = field.spec.segments;
    let all_joints: Vec<u32> = (0..=segments).collect();
    let far_joints = lod.map(|lod| lod.far_joints(segments));
    for &(first, count, min, max) in &data.chunks {
        if count == 0 {
            continue;
        }
        let slack = (max - min).length() * 0.5;
        let mut levels = vec![(0, count, &all_joints)];
        if let (Some(lod), Some(joints)) = (lod, far_joints.as_ref()) {
            levels.push((1, lod.far_blades(count), joints));
        }
        for (level, blades, joints) in levels {
            let mesh = assets
                .field_meshes
                .get(&mut assets.meshes, blades, joints, level);
            let mut chunk = commands.spawn((
                FieldChunkOf(entity),
                FieldLevel(level),
                Mesh3d(mesh),
                MeshMaterial3d(material.clone()),
                MeshTag(first),
                Aabb::from_min_max(min, max),
                NoAutoAabb,
                Transform::IDENTITY,
                Visibility::default(),
            ));
            if let Some(range) = fades.culling(level, slack) {
                chunk.insert(range);
            }
        }
    }
    data
}

/// A chunk entity's level of detail: 0 near (every blade, every segment), 1 far.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct FieldLevel(pub u32);
