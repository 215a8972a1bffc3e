//! Building a field: its layout (spec, center, ground), the ground's buffer and the
//! material; done again when the field changes. Its chunks (one entity, one draw and one
//! box each) are spawned near the cameras by [`stream_chunks`](crate::field::stream).

use bevy::asset::AssetLoadFailedEvent;
use bevy::asset::RenderAssetUsages;
use bevy::camera::primitives::Aabb;
use bevy::camera::visibility::NoAutoAabb;
use bevy::ecs::system::SystemParam;
use bevy::light::NotShadowCaster;
use bevy::math::Affine3A;
use bevy::mesh::MeshTag;
use bevy::platform::collections::{HashMap, HashSet};
use bevy::prelude::*;
use bevy::render::batching::NoAutomaticBatching;
use bevy::render::renderer::RenderDevice;
use bevy::render::storage::ShaderBuffer;
use std::sync::Arc;

use grass_wind::scatter::{EditMask, Grid, GroundTriangles};

use crate::field::baked::{bake_mesh_ground, image_grid};
use crate::field::buffer::{buffer_len, ground_bytes};
use crate::field::component::{FieldDryness, FieldLod, FieldShadows, GrassField};
use crate::field::edits::GrassFieldEdits;
use crate::field::layout::{FieldLayout, HEIGHT_FN_SPACING, MAX_GROUND_SAMPLES};
use crate::field::material::{GrassFieldExtension, GrassFieldMaterial};
use crate::field::mesh::FieldMeshes;
use crate::field::params::field_params;
use crate::field::previous::KeepPrevious;
use crate::field::support::binding_limit;
use crate::field::thin::Fades;
use crate::field::variety::{FieldLight, FieldPlants};

/// The mesh tag of a chunk with no slot: drawn nowhere (the field pass gives a chunk in
/// view its slot, `FieldSlots`).
pub const NO_SLOT: u32 = u32::MAX;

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

/// What [`build_fields`] remembers between ticks.
#[derive(Default)]
pub(crate) struct BuildState {
    /// The last fault reported for each field, so each is reported once.
    reported: HashMap<Entity, String>,
    /// Fields waiting for their images.
    waiting: HashSet<Entity>,
    /// Images that failed to load, and why.
    failed: HashMap<AssetId<Image>, String>,
    /// Whether the field being built has a fault this time: if not, its last one is
    /// forgotten, so it is said again should it come back.
    faulted: bool,
}

impl BuildState {
    fn report(&mut self, entity: Entity, message: String) {
        self.faulted = true;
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
        Option<&'static GrassFieldEdits>,
    ),
>;

/// The assets a field is built into.
#[derive(SystemParam)]
pub(crate) struct FieldAssets<'w, 's> {
    buffers: ResMut<'w, Assets<ShaderBuffer>>,
    materials: ResMut<'w, Assets<GrassFieldMaterial>>,
    images: Res<'w, Assets<Image>>,
    meshes: Res<'w, Assets<Mesh>>,
    mesh_events: MessageReader<'w, 's, AssetEvent<Mesh>>,
    /// Where the entities that place ground meshes are.
    placers: Query<'w, 's, Ref<'static, GlobalTransform>>,
    /// Whether some view needs the blades' previous pose.
    previous: Res<'w, KeepPrevious>,
    /// The device, whose storage binding limit the ground is held to.
    device: Option<Res<'w, RenderDevice>>,
}

/// Builds every field that is new or changed, whose entity moved, or whose images loaded
/// or changed; a field waits for its images to load.
pub(crate) fn build_fields(
    mut commands: Commands,
    fields: Fields,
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
    let changed_meshes: HashSet<AssetId<Mesh>> = assets
        .mesh_events
        .read()
        .filter_map(|e| match e {
            AssetEvent::LoadedWithDependencies { id }
            | AssetEvent::Modified { id }
            | AssetEvent::Added { id } => Some(*id),
            _ => None,
        })
        .collect();
    for f in failed.read() {
        state.failed.insert(f.id, f.error.to_string());
    }
    // Every field is built again when whether some view needs the previous pose changes:
    // its instances take room for it only then.
    let (previous, previous_changed) = (assets.previous.0, assets.previous.is_changed());
    for (entity, field, transform, old_chunks, edits) in &fields {
        let uses = |h: Option<&Handle<Image>>| h.is_some_and(|h| changed.contains(&h.id()));
        let dirty = previous_changed
            || field.is_changed()
            || transform.is_changed()
            || state.waiting.contains(&entity)
            || uses(field.heightmap.as_ref().map(|h| &h.image))
            || uses(field.density_map.as_ref())
            || field.mesh_ground.as_ref().is_some_and(|g| {
                changed_meshes.contains(&g.mesh.id())
                    || g.placed_by
                        .and_then(|e| assets.placers.get(e).ok())
                        .is_some_and(|t| t.is_changed())
            });
        if !dirty {
            continue;
        }
        state.waiting.remove(&entity);
        state.faulted = false;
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
        let (center, basis, unplaced) = FieldLayout::frame_of(&transform);
        let mut mesh = None;
        if let Some(why) = unplaced {
            state.report(entity, format!("GrassField on {entity}: {why}"));
        }
        if let Some(ground) = &field.mesh_ground {
            let placed = ground.placed_by.map(|e| (e, assets.placers.get(e).ok()));
            let to_field = Affine3A::from_mat3_translation(basis, center).inverse();
            match bake_mesh_ground(&assets.meshes, ground, placed, to_field) {
                Ok(Some(ground)) => mesh = Some(ground),
                Ok(None) => wait = true,
                Err(e) => state.report(
                    entity,
                    format!("GrassField on {entity}: its ground mesh: {e}; built on flat ground"),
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
        let [heightmap, density] = grids;
        let edits = edits.and_then(|e| e.shared());
        let mut layout = field_layout(&field, (center, basis), (heightmap, density, mesh), edits);
        layout.previous = previous;
        // The ground is one storage binding: past the device's limit, the density map
        // goes, then the ground's shape; each said.
        let limit = binding_limit(assets.device.as_deref());
        for what in ["density map", "heightmap or ground mesh"] {
            if layout.gpu_bytes as u64 <= limit {
                break;
            }
            let bytes = layout.gpu_bytes;
            if layout.density.is_some() {
                layout.density = None;
            } else {
                (layout.heights, layout.mesh) = (None, None);
            }
            layout.gpu_bytes = ground_len(&layout);
            state.report(
                entity,
                format!(
                    "GrassField on {entity}: its ground would take {bytes} bytes, past the \
                     adapter's storage binding limit of {limit} bytes; built without its {what}"
                ),
            );
        }
        if layout.gpu_bytes as u64 > limit {
            state.report(
                entity,
                format!(
                    "GrassField on {entity}: its edits take {} bytes, past the adapter's \
                     storage binding limit of {limit} bytes; it is not drawn",
                    layout.gpu_bytes
                ),
            );
            layout.valid = false;
            commands.entity(entity).insert(layout);
            continue;
        }
        if let Err(e) = field.spec.validate() {
            state.report(
                entity,
                format!("GrassField on {entity}: {e}; it is not drawn"),
            );
            commands.entity(entity).insert(layout);
            continue;
        }
        let lod = field.checked_lod();
        let shadows = field.shadows.range();
        let dryness = field.dryness.validate();
        let look = field.validate_look();
        if let Err(e) = &lod {
            state.report(
                entity,
                format!("GrassField on {entity}: {e}; drawn without its level of detail"),
            );
        } else if let Err(e) = &shadows {
            state.report(
                entity,
                format!("GrassField on {entity}: {e}; every blade casts a shadow"),
            );
        } else if let Err(e) = &dryness {
            state.report(
                entity,
                format!("GrassField on {entity}: {e}; drawn with no dry grass"),
            );
        } else if let Err(e) = &look {
            state.report(
                entity,
                format!(
                    "GrassField on {entity}: {e}; drawn with no twist, colour patches, \
                     plants or light of its own"
                ),
            );
        } else if !state.faulted {
            // Said once: a fault that stays (a bad mesh or image) is not said again
            // when the field is built again.
            state.reported.remove(&entity);
        }
        let shadows = shadows.ok().flatten();
        // Refused dryness draws no dry grass.
        let dry = if dryness.is_ok() {
            field.dryness
        } else {
            FieldDryness {
                tips: 0.0,
                dead: 0.0,
                ..field.dryness
            }
        };
        // A refused look draws none of it.
        let plain;
        let drawn = if look.is_ok() {
            &*field
        } else {
            plain = GrassField {
                twist: 0.0,
                hues: None,
                plants: FieldPlants::default(),
                light: FieldLight::default(),
                ..GrassField::clone(&field)
            };
            &plain
        };
        layout.material = field_material(drawn, &layout, (shadows, dry), &mut assets);
        // The chunks near the cameras are spawned by `stream_chunks`.
        commands.entity(entity).insert(layout);
    }
}

/// The field's layout: its ground from its heightmap or height function, its density
/// scale from its density map.
fn field_layout(
    field: &GrassField,
    (center, basis): (Vec3, Mat3),
    (heightmap, density, mesh): (Option<Grid>, Option<Grid>, Option<GroundTriangles>),
    edits: Option<Arc<EditMask>>,
) -> FieldLayout {
    let spec = &field.spec;
    let half = spec.half_size;
    let map_height = field
        .heightmap
        .as_ref()
        .map_or(0.0, |h| if h.height.is_finite() { h.height } else { 0.0 });
    let heights = match (heightmap, &field.heights) {
        // A mesh is the ground instead.
        _ if mesh.is_some() => None,
        (Some(grid), _) => Some(grid.scaled(map_height)),
        (None, Some(heights)) => {
            let spacing = spec.chunk_size * HEIGHT_FN_SPACING;
            let side =
                |h: f32| ((2.0 * h / spacing).ceil().max(2.0) as u32).min(MAX_GROUND_SAMPLES);
            Some(Grid::sampled(half, side(half.x), side(half.y), &*heights.0))
        }
        (None, None) => None,
    };
    let mut layout = FieldLayout {
        spec: spec.clone(),
        center,
        basis,
        heights: heights.map(Arc::new),
        mesh: mesh.map(Arc::new),
        density: density.map(Arc::new),
        edits,
        material: Handle::default(),
        gpu_bytes: 0,
        valid: spec.validate().is_ok(),
        previous: false,
    };
    layout.gpu_bytes = ground_len(&layout);
    layout
}

/// The bytes of `layout`'s ground buffer: its settings, heights, density, edits and mesh.
fn ground_len(layout: &FieldLayout) -> usize {
    let floats = layout.heights.as_ref().map_or(0, |g| g.values().len())
        + layout.density.as_ref().map_or(0, |g| g.values().len())
        + layout.edits.as_ref().map_or(0, |m| m.gpu_len())
        + layout.mesh.as_ref().map_or(0, |m| m.gpu_len());
    buffer_len(floats)
}

/// Uploads the ground and makes the material that every chunk of the field is drawn
/// with.
fn field_material(
    field: &GrassField,
    layout: &FieldLayout,
    (shadows, dry): (Option<(f32, f32)>, FieldDryness),
    assets: &mut FieldAssets,
) -> Handle<GrassFieldMaterial> {
    let params = field_params(field, layout, (shadows, dry));
    let (params, bytes) = ground_bytes(&params, layout);
    let ground = assets
        .buffers
        .add(ShaderBuffer::new(&bytes, RenderAssetUsages::RENDER_WORLD));
    assets.materials.add(GrassFieldMaterial {
        base: StandardMaterial {
            base_color: Color::WHITE,
            perceptual_roughness: field.roughness,
            double_sided: true,
            cull_mode: None,
            unlit: !field.lit,
            ..default()
        },
        extension: GrassFieldExtension::new(ground, params),
    })
}

/// A field's valid LOD, if it has one, and the joints (of its `segments`) each level's
/// ribbon is drawn through: every joint near, [`FieldLod::far_joints`] far (none without
/// a LOD).
pub(crate) fn level_joints(field: &GrassField, segments: u32) -> (Option<FieldLod>, [Vec<u32>; 2]) {
    // The LOD, if it is valid (as `Fades::lod` says).
    let lod = Fades::of(field).lod.and(field.lod);
    let far = lod.map_or_else(Vec::new, |lod| lod.far_joints(segments));
    (lod, [(0..=segments).collect(), far])
}

/// Spawns the chunk at `cell` of a field (near and, with a LOD, far); returns its
/// entities.
pub(crate) fn spawn_chunk(
    commands: &mut Commands,
    entity: Entity,
    field: &GrassField,
    layout: &FieldLayout,
    cell: (u32, u32),
    assets: (&mut FieldMeshes, &mut Assets<Mesh>),
) -> Vec<Entity> {
    let (field_meshes, meshes) = assets;
    let count = layout.spec.blades_per_chunk();
    if count == 0 || !layout.valid {
        return Vec::new();
    }
    let fades = Fades::of(field);
    let (lod, [all_joints, far_joints]) = level_joints(field, layout.spec.segments);
    let (min, max) = layout.chunk_box(cell);
    let slack = (max - min).length() * 0.5;
    let mut levels = vec![(0, count, &all_joints)];
    if let Some(lod) = lod {
        levels.push((1, lod.far_blades(count), &far_joints));
    }
    let mut spawned = Vec::with_capacity(levels.len());
    for (level, blades, joints) in levels {
        // One blade's ribbon, drawn once for each blade the field cull keeps.
        let mesh = field_meshes.get(meshes, joints, level);
        let mut chunk = commands.spawn((
            FieldChunkOf(entity),
            FieldChunkCell(cell),
            FieldLevel(level),
            FieldChunkBlades(blades),
            // No `MeshMaterial3d`: the field queues the chunk's phase items itself, with
            // its material (`render::phase`).
            Mesh3d(mesh),
            // A slot is given while the chunk is in view (`assign_slots`).
            MeshTag(NO_SLOT),
            Aabb::from_min_max(min, max),
            NoAutoAabb,
            Transform::IDENTITY,
            Visibility::default(),
            // Its own draw, of its own blades.
            NoAutomaticBatching,
        ));
        if let Some(range) = fades.culling(level, slack) {
            chunk.insert(range);
        }
        if field.shadows == FieldShadows::Off {
            chunk.insert(NotShadowCaster);
        }
        spawned.push(chunk.id());
    }
    spawned
}

/// The cell of a chunk entity in its field's grid (X, Z).
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct FieldChunkCell(pub (u32, u32));

/// How many of its chunk's blades a chunk entity draws (its first ones): all at the near
/// level, the LOD's share at the far one.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct FieldChunkBlades(pub u32);

/// A chunk entity's level of detail: 0 near (every blade, every segment), 1 far.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct FieldLevel(pub u32);
