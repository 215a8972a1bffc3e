//! What the fields' phase items are made from, in the render world: the chunks the
//! fields draw this frame and their materials ([`FieldItems`]), what a queue reads of a
//! chunk, and the pipelines a chunk is drawn with, specialised from Bevy's mesh and
//! prepass pipeline keys and the field material's properties.

use std::sync::Arc;

use bevy::material::MaterialProperties;
use bevy::material::key::{ErasedMaterialPipelineKey, ErasedMeshPipelineKey};
use bevy::mesh::{MeshTag, MeshVertexBufferLayoutRef};
use bevy::pbr::{
    MATERIAL_BIND_GROUP_INDEX, MaterialFragmentShader, MaterialPipeline, MaterialVertexShader,
    MeshPipelineKey, PreparedMaterial, PrepassPipeline, PrepassPipelineSpecializer,
    RenderMeshInstanceFlags, RenderMeshInstances,
};
use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use bevy::render::Extract;
use bevy::render::erased_render_asset::ErasedRenderAssets;
use bevy::render::mesh::RenderMesh;
use bevy::render::mesh::allocator::{MeshAllocator, MeshSlabs};
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_phase::InputUniformIndex;
use bevy::render::render_resource::{
    CachedRenderPipelineId, PipelineCache, RenderPipelineDescriptor, SpecializedMeshPipeline,
    SpecializedMeshPipelineError, SpecializedMeshPipelines,
};
use bevy::render::sync_world::{MainEntity, MainEntityHashMap};
use bevy::shader::ShaderDefVal;

use crate::field::build::FieldChunkOf;
use crate::field::component::GrassField;
use crate::field::layout::FieldLayout;
use crate::field::material::GrassFieldMaterial;
use crate::field::slots::NO_SLOT;

/// The chunk entities the fields draw this frame (those with a slot), each with its
/// field's material, as extracted: what the queues look for in a view's visible meshes,
/// and what [`SetFieldMaterialBindGroup`](super::draw::SetFieldMaterialBindGroup) binds.
#[derive(Resource, Default)]
pub struct FieldItems {
    pub(super) chunks: MainEntityHashMap<AssetId<GrassFieldMaterial>>,
    /// The distance a chunk's field casts shadows to, where it has one
    /// ([`FieldShadows::Near`](crate::field::FieldShadows::Near)): a cascade that starts past it draws none of the chunk.
    pub(super) shadow_ends: MainEntityHashMap<f32>,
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
    pub(super) material: MaterialPipeline,
    pub(super) properties: Arc<MaterialProperties>,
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

pub(super) fn extract_items(
    chunks: Extract<Query<(Entity, &FieldChunkOf, &MeshTag)>>,
    fields: Extract<Query<(&FieldLayout, &GrassField)>>,
    mut items: ResMut<FieldItems>,
) {
    items.chunks.clear();
    items.shadow_ends.clear();
    for (entity, of, tag) in &chunks {
        if tag.0 == NO_SLOT {
            continue;
        }
        if let Ok((layout, field)) = fields.get(of.0) {
            items.chunks.insert(entity.into(), layout.material.id());
            if let Ok(Some((_, end))) = field.shadows.range() {
                items.shadow_ends.insert(entity.into(), end);
            }
        }
    }
}

/// A chunk in view, as its items need it.
pub(super) struct Chunk<'a> {
    /// Its field's material.
    pub(super) material: AssetId<GrassFieldMaterial>,
    pub(super) properties: &'a Arc<MaterialProperties>,
    /// Its material's bind group (`MaterialBindGroupIndex`).
    pub(super) group: u32,
    pub(super) mesh: &'a RenderMesh,
    pub(super) mesh_id: AssetId<Mesh>,
    pub(super) slabs: MeshSlabs,
    pub(super) uniform: InputUniformIndex,
    pub(super) flags: RenderMeshInstanceFlags,
    pub(super) layers: Option<bevy::camera::visibility::RenderLayers>,
}

/// What the queues read of the render world to make a chunk's items.
#[derive(bevy::ecs::system::SystemParam)]
pub(super) struct ChunkData<'w> {
    pub(super) items: Res<'w, FieldItems>,
    pub(super) materials: Res<'w, ErasedRenderAssets<PreparedMaterial>>,
    pub(super) instances: Res<'w, RenderMeshInstances>,
    pub(super) meshes: Res<'w, RenderAssets<RenderMesh>>,
    pub(super) allocator: Res<'w, MeshAllocator>,
    pub(super) cache: Res<'w, PipelineCache>,
}

impl ChunkData<'_> {
    /// The chunk `entity`, if it is a field's drawn this frame and its material and mesh
    /// are ready.
    pub(super) fn chunk(&self, entity: MainEntity) -> Option<Chunk<'_>> {
        let id = *self.items.chunks.get(&entity)?;
        let material = self.materials.get(id)?;
        let instance = self.instances.render_mesh_queue_data(entity)?;
        let mesh_id = instance.mesh_asset_id();
        Some(Chunk {
            material: id,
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
pub(super) fn pipeline_key(chunk: &Chunk, mesh_key: MeshPipelineKey) -> ErasedMaterialPipelineKey {
    ErasedMaterialPipelineKey {
        type_id: std::any::TypeId::of::<GrassFieldMaterial>(),
        mesh_key: ErasedMeshPipelineKey::new(mesh_key),
        material_key: chunk.properties.material_key.clone(),
    }
}

/// The prepass pipeline (prepass, deferred prepass, shadow map) of `chunk` for the
/// view key `view_key`: Bevy's prepass pipeline with the field material's properties.
/// The field's vertex shader always reads the material's buffers.
pub(super) fn prepass_pipeline(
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

/// The pipelines already found for a view this frame, by field material and mesh: the
/// chunks of a field share them, so a view specialises once a field and level.
pub(super) type Found =
    HashMap<(AssetId<GrassFieldMaterial>, AssetId<Mesh>), Option<CachedRenderPipelineId>>;
