//! The fields' own phase items, in the render world. A chunk entity has a mesh (one
//! blade's ribbon) but no `MeshMaterial3d`, so Bevy's material queues never see it. Each
//! frame the field queues every chunk that a view sees into that view's phases itself:
//! `Opaque3d`, the prepass (depth, normals, motion vectors), the deferred prepass when
//! the camera renders deferred, and `Shadow`. Its pipelines are specialised from Bevy's
//! mesh and prepass pipeline keys (MSAA, HDR, fog, shadow filtering and the other view
//! keys, the mesh's keys) and the field material's own properties: its shaders, its bind
//! group layout and the standard material's specialisation. `draw`'s commands draw each
//! item from the field cull's indirect draws. No prepared material is changed.

use std::sync::Arc;

use bevy::core_pipeline::core_3d::{Opaque3d, Opaque3dBatchSetKey, Opaque3dBinKey};
use bevy::core_pipeline::deferred::Opaque3dDeferred;
use bevy::core_pipeline::prepass::{
    Opaque3dPrepass, OpaqueNoLightmap3dBatchSetKey, OpaqueNoLightmap3dBinKey,
};
use bevy::material::OpaqueRendererMethod;
use bevy::material::key::{ErasedMaterialPipelineKey, ErasedMeshPipelineKey};
use bevy::material::{MaterialProperties, RenderPhaseType};
use bevy::mesh::{MeshTag, MeshVertexBufferLayoutRef};
use bevy::pbr::{
    LightEntity, LightKeyCache, MATERIAL_BIND_GROUP_INDEX, MaterialFragmentShader,
    MaterialPipeline, MaterialVertexShader, MeshPipelineKey, PreparedMaterial, PrepassPipeline,
    PrepassPipelineSpecializer, RenderMeshInstanceFlags, RenderMeshInstances, Shadow,
    ShadowBatchSetKey, ShadowBinKey, ViewKeyCache, ViewKeyPrepassCache, alpha_mode_pipeline_key,
    queue_material_meshes, queue_prepass_material_meshes, queue_shadows,
};
use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use bevy::render::erased_render_asset::ErasedRenderAssets;
use bevy::render::mesh::RenderMesh;
use bevy::render::mesh::allocator::{MeshAllocator, MeshSlabs};
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_phase::{
    BinnedPhaseItem, BinnedRenderPhaseType, DrawFunctions, InputUniformIndex,
    ViewBinnedRenderPhases,
};
use bevy::render::render_resource::{
    CachedRenderPipelineId, PipelineCache, RenderPipelineDescriptor, SpecializedMeshPipeline,
    SpecializedMeshPipelineError, SpecializedMeshPipelines,
};
use bevy::render::sync_world::{MainEntity, MainEntityHashMap};
use bevy::render::view::{
    ExtractedView, RenderShadowMapVisibleEntities, RenderVisibleEntities, RetainedViewEntity,
};
use bevy::render::{Extract, ExtractSchedule, Render, RenderApp, RenderSystems};
use bevy::shader::ShaderDefVal;

use super::draw::{DrawField, DrawFieldPrepass};
use crate::field::build::FieldChunkOf;
use crate::field::layout::FieldLayout;
use crate::field::material::FieldMaterial;
use crate::field::slots::NO_SLOT;

/// The chunk entities the fields draw this frame (those with a slot), each with its
/// field's material, as extracted: what the queues look for in a view's visible meshes,
/// and what [`SetFieldMaterialBindGroup`](super::draw::SetFieldMaterialBindGroup) binds.
#[derive(Resource, Default)]
pub struct FieldItems {
    pub(super) chunks: MainEntityHashMap<AssetId<FieldMaterial>>,
}

impl FieldItems {
    /// Whether `chunk` (a main-world entity) is queued by the fields this frame.
    pub fn contains(&self, chunk: MainEntity) -> bool {
        self.chunks.contains_key(&chunk)
    }
}

/// The main pass's pipeline of a field's chunks, as Bevy's material pipeline makes a
/// material's: Bevy's mesh pipeline for the view's and the mesh's keys, with the field
/// material's shaders and bind group layout, then its own specialisation (the standard
/// material's: double-sided, unlit, ...).
pub struct FieldMainPipeline {
    material: MaterialPipeline,
    properties: Arc<MaterialProperties>,
}

impl SpecializedMeshPipeline for FieldMainPipeline {
    type Key = ErasedMaterialPipelineKey;

    fn specialize(
        &self,
        key: Self::Key,
        layout: &MeshVertexBufferLayoutRef,
    ) -> Result<RenderPipelineDescriptor, SpecializedMeshPipelineError> {
        let mesh_key: MeshPipelineKey = key.mesh_key.downcast();
        let mut descriptor = self.material.mesh_pipeline.specialize(mesh_key, layout)?;
        descriptor.label = Some("grass field".into());
        let group = ShaderDefVal::UInt(
            "MATERIAL_BIND_GROUP".into(),
            MATERIAL_BIND_GROUP_INDEX as u32,
        );
        descriptor.vertex.shader_defs.push(group.clone());
        if let Some(shader) = self.properties.get_shader(MaterialVertexShader) {
            descriptor.vertex.shader = shader;
        }
        if let Some(fragment) = descriptor.fragment.as_mut() {
            fragment.shader_defs.push(group);
            if let Some(shader) = self.properties.get_shader(MaterialFragmentShader) {
                fragment.shader = shader;
            }
        }
        if let Some(material_layout) = self.properties.material_layout.clone() {
            descriptor
                .layout
                .insert(MATERIAL_BIND_GROUP_INDEX, material_layout);
        }
        if let Some(specialize) = self.properties.user_specialize {
            specialize(&self.material, &mut descriptor, layout, key)?;
        }
        if self.properties.bindless {
            descriptor.vertex.shader_defs.push("BINDLESS".into());
            if let Some(fragment) = descriptor.fragment.as_mut() {
                fragment.shader_defs.push("BINDLESS".into());
            }
        }
        Ok(descriptor)
    }
}

/// Adds the fields' phase items to the render world, where there is one.
pub(crate) fn build(app: &mut App) {
    let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
        return;
    };
    render_app
        .init_resource::<FieldItems>()
        .init_resource::<SpecializedMeshPipelines<FieldMainPipeline>>()
        .add_systems(ExtractSchedule, extract_items)
        .add_systems(
            Render,
            (
                queue_main.after(queue_material_meshes),
                queue_prepass.after(queue_prepass_material_meshes),
                queue_field_shadows.after(queue_shadows),
            )
                .in_set(RenderSystems::QueueMeshes),
        );
}

fn extract_items(
    chunks: Extract<Query<(Entity, &FieldChunkOf, &MeshTag)>>,
    fields: Extract<Query<&FieldLayout>>,
    mut items: ResMut<FieldItems>,
) {
    items.chunks.clear();
    for (entity, of, tag) in &chunks {
        if tag.0 == NO_SLOT {
            continue;
        }
        if let Ok(layout) = fields.get(of.0) {
            items.chunks.insert(entity.into(), layout.material.id());
        }
    }
}

/// A chunk in view, as its items need it.
struct Chunk<'a> {
    properties: &'a Arc<MaterialProperties>,
    /// Its material's bind group (`MaterialBindGroupIndex`).
    group: u32,
    mesh: &'a RenderMesh,
    mesh_id: AssetId<Mesh>,
    slabs: MeshSlabs,
    uniform: InputUniformIndex,
    flags: RenderMeshInstanceFlags,
    layers: Option<bevy::camera::visibility::RenderLayers>,
}

/// What the queues read of the render world to make a chunk's items.
#[derive(bevy::ecs::system::SystemParam)]
struct ChunkData<'w> {
    items: Res<'w, FieldItems>,
    materials: Res<'w, ErasedRenderAssets<PreparedMaterial>>,
    instances: Res<'w, RenderMeshInstances>,
    meshes: Res<'w, RenderAssets<RenderMesh>>,
    allocator: Res<'w, MeshAllocator>,
    cache: Res<'w, PipelineCache>,
}

impl ChunkData<'_> {
    /// The chunk `entity`, if it is a field's drawn this frame and its material and mesh
    /// are ready.
    fn chunk(&self, entity: MainEntity) -> Option<Chunk<'_>> {
        let material = self.items.chunks.get(&entity)?;
        let material = self.materials.get(*material)?;
        let instance = self.instances.render_mesh_queue_data(entity)?;
        let mesh_id = instance.mesh_asset_id();
        Some(Chunk {
            properties: &material.properties,
            group: material.binding.group.0,
            mesh: self.meshes.get(mesh_id)?,
            mesh_id,
            slabs: self.allocator.mesh_slabs(&mesh_id)?,
            uniform: instance.current_uniform_index,
            flags: instance.flags(),
            layers: instance.render_layers.clone(),
        })
    }
}

/// The pipeline key of a chunk for `mesh_key`.
fn pipeline_key(chunk: &Chunk, mesh_key: MeshPipelineKey) -> ErasedMaterialPipelineKey {
    ErasedMaterialPipelineKey {
        type_id: std::any::TypeId::of::<FieldMaterial>(),
        mesh_key: ErasedMeshPipelineKey::new(mesh_key),
        material_key: chunk.properties.material_key.clone(),
    }
}

/// The prepass pipeline (prepass, deferred prepass, shadow map) of `chunk` for the
/// view key `view_key`: Bevy's prepass pipeline with the field material's properties.
/// The field's vertex shader always reads the material's buffers.
fn prepass_pipeline(
    data: &ChunkData,
    pipelines: &mut SpecializedMeshPipelines<PrepassPipelineSpecializer>,
    prepass: &PrepassPipeline,
    chunk: &Chunk,
    view_key: MeshPipelineKey,
) -> Option<CachedRenderPipelineId> {
    let mesh_key = view_key
        | MeshPipelineKey::from_bits_retain(chunk.mesh.key_bits.bits())
        | MeshPipelineKey::PREPASS_READS_MATERIAL;
    let specializer = PrepassPipelineSpecializer {
        pipeline: prepass.clone(),
        properties: chunk.properties.clone(),
    };
    let key = pipeline_key(chunk, mesh_key);
    pipelines
        .specialize(&data.cache, &specializer, key, &chunk.mesh.layout)
        .inspect_err(|e| error!("a grass field's prepass pipeline: {e}"))
        .ok()
}

/// Requeues this frame's items of a view's phase: takes out those queued last frame and
/// adds `items`.
fn requeue<P: BinnedPhaseItem>(
    phase: &mut bevy::render::render_phase::BinnedRenderPhase<P>,
    queued: &mut HashMap<RetainedViewEntity, Vec<MainEntity>>,
    view: RetainedViewEntity,
    items: Vec<(P::BatchSetKey, P::BinKey, MainEntity, InputUniformIndex)>,
) {
    for entity in queued.remove(&view).unwrap_or_default() {
        phase.remove(entity);
    }
    let mut now = Vec::with_capacity(items.len());
    for (batch_set, bin, entity, uniform) in items {
        phase.add(
            batch_set,
            bin,
            (Entity::PLACEHOLDER, entity),
            uniform,
            BinnedRenderPhaseType::UnbatchableMesh,
        );
        now.push(entity);
    }
    queued.insert(view, now);
}

/// Queues the chunks each camera sees into its main pass (unless the field renders
/// deferred and the camera has a deferred prepass).
#[allow(clippy::too_many_arguments)]
fn queue_main(
    data: ChunkData,
    material: Res<MaterialPipeline>,
    mut pipelines: ResMut<SpecializedMeshPipelines<FieldMainPipeline>>,
    mut phases: ResMut<ViewBinnedRenderPhases<Opaque3d>>,
    deferred: Res<ViewBinnedRenderPhases<Opaque3dDeferred>>,
    draw_functions: Res<DrawFunctions<Opaque3d>>,
    views: Query<(&ExtractedView, &RenderVisibleEntities, &Msaa)>,
    view_keys: Res<ViewKeyCache>,
    mut queued: Local<HashMap<RetainedViewEntity, Vec<MainEntity>>>,
) {
    let draw_function = draw_functions.read().id::<DrawField>();
    queued.retain(|view, _| phases.contains_key(view));
    for (view, visible, msaa) in &views {
        let id = view.retained_view_entity;
        let (Some(phase), Some(view_key)) = (phases.get_mut(&id), view_keys.get(&id)) else {
            continue;
        };
        let mut items = Vec::new();
        for (_, &entity) in visible
            .get::<Mesh3d>()
            .into_iter()
            .flat_map(|v| v.iter_visible())
        {
            let Some(chunk) = data.chunk(entity) else {
                continue;
            };
            let props = chunk.properties;
            if props.render_method == OpaqueRendererMethod::Deferred && deferred.contains_key(&id) {
                continue;
            }
            let mesh_key = *view_key
                | MeshPipelineKey::from_bits_retain(chunk.mesh.key_bits.bits())
                | props.mesh_pipeline_key_bits.downcast::<MeshPipelineKey>()
                | alpha_mode_pipeline_key(props.alpha_mode, msaa);
            let specializer = FieldMainPipeline {
                material: material.clone(),
                properties: props.clone(),
            };
            let key = pipeline_key(&chunk, mesh_key);
            let Ok(pipeline) = pipelines
                .specialize(&data.cache, &specializer, key, &chunk.mesh.layout)
                .inspect_err(|e| error!("a grass field's pipeline: {e}"))
            else {
                continue;
            };
            let batch_set = Opaque3dBatchSetKey {
                pipeline,
                draw_function,
                material_bind_group_index: Some(chunk.group),
                slabs: chunk.slabs,
                lightmap_slab: None,
            };
            let bin = Opaque3dBinKey {
                asset_id: chunk.mesh_id.untyped(),
            };
            items.push((batch_set, bin, entity, chunk.uniform));
        }
        requeue(phase, &mut queued, id, items);
    }
}

/// Queues the chunks each camera sees into its prepass, or into its deferred prepass
/// where the field renders deferred and the camera has one.
#[allow(clippy::too_many_arguments)]
fn queue_prepass(
    data: ChunkData,
    prepass: Res<PrepassPipeline>,
    mut pipelines: ResMut<SpecializedMeshPipelines<PrepassPipelineSpecializer>>,
    (mut prepass_phases, mut deferred_phases): (
        ResMut<ViewBinnedRenderPhases<Opaque3dPrepass>>,
        ResMut<ViewBinnedRenderPhases<Opaque3dDeferred>>,
    ),
    (prepass_draws, deferred_draws): (
        Res<DrawFunctions<Opaque3dPrepass>>,
        Res<DrawFunctions<Opaque3dDeferred>>,
    ),
    views: Query<(&ExtractedView, &RenderVisibleEntities)>,
    view_keys: Res<ViewKeyPrepassCache>,
    mut queued: Local<[HashMap<RetainedViewEntity, Vec<MainEntity>>; 2]>,
) {
    let draws = [
        prepass_draws.read().id::<DrawFieldPrepass>(),
        deferred_draws.read().id::<DrawFieldPrepass>(),
    ];
    queued[0].retain(|view, _| prepass_phases.contains_key(view));
    queued[1].retain(|view, _| deferred_phases.contains_key(view));
    for (view, visible) in &views {
        let id = view.retained_view_entity;
        let Some(view_key) = view_keys.get(&id) else {
            continue;
        };
        let has_deferred = deferred_phases.contains_key(&id);
        let mut items = [Vec::new(), Vec::new()];
        for (_, &entity) in visible
            .get::<Mesh3d>()
            .into_iter()
            .flat_map(|v| v.iter_visible())
        {
            let Some(chunk) = data.chunk(entity) else {
                continue;
            };
            let props = chunk.properties;
            if !props.prepass_enabled || !matches!(props.render_phase_type, RenderPhaseType::Opaque)
            {
                continue;
            }
            let deferred = has_deferred && props.render_method == OpaqueRendererMethod::Deferred;
            let mut key = *view_key;
            if deferred {
                key |= MeshPipelineKey::DEFERRED_PREPASS;
            }
            let Some(pipeline) = prepass_pipeline(&data, &mut pipelines, &prepass, &chunk, key)
            else {
                continue;
            };
            let which = usize::from(deferred);
            let batch_set = OpaqueNoLightmap3dBatchSetKey {
                pipeline,
                draw_function: draws[which],
                material_bind_group_index: Some(chunk.group),
                slabs: chunk.slabs,
            };
            let bin = OpaqueNoLightmap3dBinKey {
                asset_id: chunk.mesh_id.untyped(),
            };
            items[which].push((batch_set, bin, entity, chunk.uniform));
        }
        let [prepass_items, deferred_items] = items;
        if let Some(phase) = prepass_phases.get_mut(&id) {
            requeue(phase, &mut queued[0], id, prepass_items);
        }
        if let Some(phase) = deferred_phases.get_mut(&id) {
            requeue(phase, &mut queued[1], id, deferred_items);
        }
    }
}

/// The meshes a shadow map's view sees, as Bevy's shadow queue finds them: a cascade's
/// own, a point light's face's or a spot light's.
fn shadow_visible<'a>(
    visible: &'a Query<&RenderShadowMapVisibleEntities>,
    light: &LightEntity,
    view: &ExtractedView,
) -> Option<&'a RenderVisibleEntities> {
    let (light_entity, key) = match light {
        LightEntity::Directional { light_entity, .. } => (light_entity, view.retained_view_entity),
        LightEntity::Point {
            light_entity,
            face_index,
        } => (
            light_entity,
            RetainedViewEntity {
                main_entity: view.retained_view_entity.main_entity,
                auxiliary_entity: MainEntity::from(Entity::PLACEHOLDER),
                subview_index: *face_index as u32,
            },
        ),
        LightEntity::Spot { light_entity } => (
            light_entity,
            RetainedViewEntity {
                main_entity: view.retained_view_entity.main_entity,
                auxiliary_entity: MainEntity::from(Entity::PLACEHOLDER),
                subview_index: 0,
            },
        ),
    };
    visible.get(*light_entity).ok()?.subviews.get(&key)
}

/// Queues the shadow-casting chunks each shadow map's view meets into its `Shadow`
/// phase. The shadow map draws its camera's blades (`rows`), so nothing is culled here
/// beyond the chunk's box.
#[allow(clippy::too_many_arguments)]
fn queue_field_shadows(
    data: ChunkData,
    prepass: Res<PrepassPipeline>,
    mut pipelines: ResMut<SpecializedMeshPipelines<PrepassPipelineSpecializer>>,
    mut phases: ResMut<ViewBinnedRenderPhases<Shadow>>,
    draw_functions: Res<DrawFunctions<Shadow>>,
    lights: Query<(
        &LightEntity,
        &ExtractedView,
        &bevy::camera::visibility::RenderLayers,
    )>,
    visible: Query<&RenderShadowMapVisibleEntities>,
    light_keys: Res<LightKeyCache>,
    mut queued: Local<HashMap<RetainedViewEntity, Vec<MainEntity>>>,
) {
    let draw_function = draw_functions.read().id::<DrawFieldPrepass>();
    queued.retain(|view, _| phases.contains_key(view));
    for (light, view, layers) in &lights {
        let id = view.retained_view_entity;
        let (Some(phase), Some(light_key)) = (phases.get_mut(&id), light_keys.get(&id)) else {
            continue;
        };
        let mut items = Vec::new();
        let seen = shadow_visible(&visible, light, view).and_then(|v| v.get::<Mesh3d>());
        for (_, &entity) in seen.into_iter().flat_map(|v| v.iter_visible()) {
            let Some(chunk) = data.chunk(entity) else {
                continue;
            };
            if !chunk.properties.shadows_enabled
                || !chunk.flags.contains(RenderMeshInstanceFlags::SHADOW_CASTER)
                || !layers.intersects(chunk.layers.as_ref().unwrap_or_default())
            {
                continue;
            }
            let Some(pipeline) =
                prepass_pipeline(&data, &mut pipelines, &prepass, &chunk, *light_key)
            else {
                continue;
            };
            let batch_set = ShadowBatchSetKey {
                pipeline,
                draw_function,
                material_bind_group_index: Some(chunk.group),
                slabs: chunk.slabs,
            };
            let bin = ShadowBinKey {
                asset_id: chunk.mesh_id.untyped(),
            };
            items.push((batch_set, bin, entity, chunk.uniform));
        }
        requeue(phase, &mut queued, id, items);
    }
}
