//! How a field's chunks are drawn, in the render world: the render commands of the
//! field's own phase items (`phase`), in the main pass, the prepasses and the shadow
//! maps. Each binds the view, Bevy's mesh bind group and the field material's bind
//! group, then [`DrawFieldChunk`] draws the chunk: an indexed indirect draw of one
//! blade's ribbon for each blade the field cull (`cull`) kept for the view.

use std::any::TypeId;

use bevy::core_pipeline::core_3d::Opaque3d;
use bevy::core_pipeline::deferred::Opaque3dDeferred;
use bevy::core_pipeline::prepass::Opaque3dPrepass;
use bevy::ecs::query::ROQueryItem;
use bevy::ecs::system::SystemParamItem;
use bevy::ecs::system::lifetimeless::SRes;
use bevy::pbr::{
    MaterialBindGroupAllocators, PreparedMaterial, RenderMeshInstances, SetMeshBindGroup,
    SetMeshViewBindGroup, SetMeshViewBindingArrayBindGroup, SetPrepassViewBindGroup,
    SetPrepassViewEmptyBindGroup, Shadow,
};
use bevy::prelude::*;
use bevy::render::RenderApp;
use bevy::render::erased_render_asset::ErasedRenderAssets;
use bevy::render::mesh::allocator::MeshAllocator;
use bevy::render::mesh::{RenderMesh, RenderMeshBufferInfo};
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_phase::{
    AddRenderCommand, PhaseItem, RenderCommand, RenderCommandResult, SetItemPipeline,
    TrackedRenderPass,
};

use super::draws::FieldDraws;
use super::items::FieldItems;
use crate::field::material::GrassFieldMaterial;

/// The last command of a field chunk's draw: as many instances of its level's blade
/// ribbon as the field cull kept for the view, from the cull's draws. Skipped where the
/// cull made no draw for the chunk and the view this frame.
pub struct DrawFieldChunk;

impl<P: PhaseItem> RenderCommand<P> for DrawFieldChunk {
    type Param = (
        SRes<FieldDraws>,
        SRes<RenderMeshInstances>,
        SRes<MeshAllocator>,
        SRes<RenderAssets<RenderMesh>>,
    );
    type ViewQuery = Entity;
    type ItemQuery = ();

    fn render<'w>(
        item: &P,
        view: ROQueryItem<'w, '_, Self::ViewQuery>,
        _: Option<ROQueryItem<'w, '_, Self::ItemQuery>>,
        (draws, instances, allocator, meshes): SystemParamItem<'w, '_, Self::Param>,
        pass: &mut TrackedRenderPass<'w>,
    ) -> RenderCommandResult {
        let (draws, allocator) = (draws.into_inner(), allocator.into_inner());
        let (Some(offset), Some(args)) = (draws.offset(view, item.main_entity()), draws.args())
        else {
            return RenderCommandResult::Skip;
        };
        let Some(id) = instances.mesh_asset_id(item.main_entity()) else {
            return RenderCommandResult::Skip;
        };
        let Some(RenderMeshBufferInfo::Indexed { index_format, .. }) =
            meshes.into_inner().get(id).map(|m| &m.buffer_info)
        else {
            return RenderCommandResult::Skip;
        };
        let (Some(vertices), Some(indices)) = (
            allocator.mesh_vertex_slice(&id),
            allocator.mesh_index_slice(&id),
        ) else {
            return RenderCommandResult::Skip;
        };
        pass.set_vertex_buffer(0, vertices.buffer.slice(..));
        pass.set_index_buffer(indices.buffer.slice(..), *index_format);
        pass.draw_indexed_indirect(args, offset);
        RenderCommandResult::Success
    }
}

/// Binds the material of the chunk's field at `I`: its prepared bind group, found from
/// the chunk's field ([`FieldItems`]), since a chunk has no `MeshMaterial3d`.
pub struct SetFieldMaterialBindGroup<const I: usize>;

impl<P: PhaseItem, const I: usize> RenderCommand<P> for SetFieldMaterialBindGroup<I> {
    type Param = (
        SRes<FieldItems>,
        SRes<ErasedRenderAssets<PreparedMaterial>>,
        SRes<MaterialBindGroupAllocators>,
    );
    type ViewQuery = ();
    type ItemQuery = ();

    fn render<'w>(
        item: &P,
        _: (),
        _: Option<()>,
        (items, materials, allocators): SystemParamItem<'w, '_, Self::Param>,
        pass: &mut TrackedRenderPass<'w>,
    ) -> RenderCommandResult {
        let (items, materials, allocators) = (
            items.into_inner(),
            materials.into_inner(),
            allocators.into_inner(),
        );
        let Some(material) = items
            .chunks
            .get(&item.main_entity())
            .and_then(|id| materials.get(*id))
        else {
            return RenderCommandResult::Skip;
        };
        let Some(group) = allocators
            .get(&TypeId::of::<GrassFieldMaterial>())
            .and_then(|allocator| allocator.get(material.binding.group))
        else {
            return RenderCommandResult::Skip;
        };
        let Some(bind_group) = group.bind_group() else {
            return RenderCommandResult::Skip;
        };
        pass.set_bind_group(I, bind_group, &[]);
        RenderCommandResult::Success
    }
}

/// A chunk's draw in the main pass.
pub type DrawField = (
    SetItemPipeline,
    SetMeshViewBindGroup<0>,
    SetMeshViewBindingArrayBindGroup<1>,
    SetMeshBindGroup<2>,
    SetFieldMaterialBindGroup<3>,
    DrawFieldChunk,
);

/// A chunk's draw in the prepass, the deferred prepass and the shadow maps (the field's
/// vertex shader reads its material's buffers in all of them).
pub type DrawFieldPrepass = (
    SetItemPipeline,
    SetPrepassViewBindGroup<0>,
    SetPrepassViewEmptyBindGroup<1>,
    SetMeshBindGroup<2>,
    SetFieldMaterialBindGroup<3>,
    DrawFieldChunk,
);

/// Adds the field's render commands to the render world, where there is one.
pub(crate) fn build(app: &mut App) {
    let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
        return;
    };
    render_app
        .add_render_command::<Opaque3d, DrawField>()
        .add_render_command::<Opaque3dPrepass, DrawFieldPrepass>()
        .add_render_command::<Opaque3dDeferred, DrawFieldPrepass>()
        .add_render_command::<Shadow, DrawFieldPrepass>();
}
