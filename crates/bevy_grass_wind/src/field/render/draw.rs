//! How a field's chunks are drawn, in the render world: Bevy's material draw for each
//! pass (main, prepass, shadows), its last command (draw the mesh) replaced by
//! [`DrawFieldChunk`], an indexed indirect draw of one blade's ribbon for each blade the
//! field cull (`cull`) kept for the view. A field's material is given these draws as soon
//! as Bevy has prepared it (and again when it prepares it anew).

use std::any::TypeId;
use std::sync::Arc;

use bevy::core_pipeline::core_3d::Opaque3d;
use bevy::core_pipeline::deferred::Opaque3dDeferred;
use bevy::core_pipeline::prepass::Opaque3dPrepass;
use bevy::ecs::query::ROQueryItem;
use bevy::ecs::system::SystemParamItem;
use bevy::ecs::system::lifetimeless::SRes;
use bevy::material::MaterialProperties;
use bevy::material::labels::DrawFunctionLabel;
use bevy::pbr::{
    DeferredOpaqueDrawFunction, MainPassOpaqueDrawFunction, PreparedMaterial,
    PrepassOpaqueDepthOnlyDrawFunction, PrepassOpaqueDrawFunction, RenderMeshInstances,
    SetMaterialBindGroup, SetMeshBindGroup, SetMeshViewBindGroup, SetMeshViewBindingArrayBindGroup,
    SetPrepassEmptyMaterialBindGroup, SetPrepassViewBindGroup, SetPrepassViewEmptyBindGroup,
    Shadow, ShadowsDepthOnlyDrawFunction, ShadowsDrawFunction,
};
use bevy::prelude::*;
use bevy::render::erased_render_asset::{ErasedRenderAssets, prepare_erased_assets};
use bevy::render::mesh::allocator::MeshAllocator;
use bevy::render::mesh::{RenderMesh, RenderMeshBufferInfo};
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_phase::{
    AddRenderCommand, DrawFunctionId, DrawFunctions, PhaseItem, RenderCommand, RenderCommandResult,
    SetItemPipeline, TrackedRenderPass,
};
use bevy::render::{Render, RenderApp, RenderSystems};

use super::draws::FieldDraws;
use crate::field::material::FieldMaterial;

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

/// A chunk's draw in the main pass: Bevy's material draw, drawn by [`DrawFieldChunk`].
pub type DrawField = (
    SetItemPipeline,
    SetMeshViewBindGroup<0>,
    SetMeshViewBindingArrayBindGroup<1>,
    SetMeshBindGroup<2>,
    SetMaterialBindGroup<3>,
    DrawFieldChunk,
);

/// A chunk's draw in the prepass and the shadow maps.
pub type DrawFieldPrepass = (
    SetItemPipeline,
    SetPrepassViewBindGroup<0>,
    SetPrepassViewEmptyBindGroup<1>,
    SetMeshBindGroup<2>,
    SetMaterialBindGroup<3>,
    DrawFieldChunk,
);

/// A chunk's draw in a depth-only prepass or shadow map.
pub type DrawFieldDepthOnly = (
    SetItemPipeline,
    SetPrepassViewBindGroup<0>,
    SetPrepassViewEmptyBindGroup<1>,
    SetMeshBindGroup<2>,
    SetPrepassEmptyMaterialBindGroup<3>,
    DrawFieldChunk,
);

/// Adds the field's draws to the render world, where there is one.
pub(crate) fn build(app: &mut App) {
    let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
        return;
    };
    render_app
        .add_render_command::<Opaque3d, DrawField>()
        .add_render_command::<Opaque3dPrepass, DrawFieldPrepass>()
        .add_render_command::<Opaque3dPrepass, DrawFieldDepthOnly>()
        .add_render_command::<Opaque3dDeferred, DrawFieldPrepass>()
        .add_render_command::<Opaque3dDeferred, DrawFieldDepthOnly>()
        .add_render_command::<Shadow, DrawFieldPrepass>()
        .add_render_command::<Shadow, DrawFieldDepthOnly>()
        .add_systems(
            Render,
            use_field_draws
                .in_set(RenderSystems::PrepareAssets)
                .after(prepare_erased_assets::<MeshMaterial3d<FieldMaterial>>),
        );
}

/// Gives each prepared field material the field's draws in place of Bevy's mesh draws.
#[allow(clippy::too_many_arguments)]
fn use_field_draws(
    mut materials: ResMut<ErasedRenderAssets<PreparedMaterial>>,
    main: Res<DrawFunctions<Opaque3d>>,
    prepass: Res<DrawFunctions<Opaque3dPrepass>>,
    deferred: Res<DrawFunctions<Opaque3dDeferred>>,
    shadow: Res<DrawFunctions<Shadow>>,
) {
    let swaps = [
        (
            MainPassOpaqueDrawFunction.intern(),
            main.read().id::<DrawField>(),
        ),
        (
            PrepassOpaqueDrawFunction.intern(),
            prepass.read().id::<DrawFieldPrepass>(),
        ),
        (
            PrepassOpaqueDepthOnlyDrawFunction.intern(),
            prepass.read().id::<DrawFieldDepthOnly>(),
        ),
        (
            DeferredOpaqueDrawFunction.intern(),
            deferred.read().id::<DrawFieldPrepass>(),
        ),
        (
            ShadowsDrawFunction.intern(),
            shadow.read().id::<DrawFieldPrepass>(),
        ),
        (
            ShadowsDepthOnlyDrawFunction.intern(),
            shadow.read().id::<DrawFieldDepthOnly>(),
        ),
    ];
    let main_id = swaps[0].1;
    for (id, material) in materials.iter_mut() {
        if id.type_id() != TypeId::of::<FieldMaterial>()
            || material
                .properties
                .get_draw_function(MainPassOpaqueDrawFunction)
                == Some(main_id)
        {
            continue;
        }
        material.properties = Arc::new(with_draws(&material.properties, &swaps));
    }
}

/// `properties` with each draw function named in `swaps` replaced.
fn with_draws(
    properties: &MaterialProperties,
    swaps: &[(
        bevy::material::labels::InternedDrawFunctionLabel,
        DrawFunctionId,
    )],
) -> MaterialProperties {
    let mut draw_functions = properties.draw_functions.clone();
    for (label, function) in draw_functions.iter_mut() {
        if let Some((_, ours)) = swaps.iter().find(|(l, _)| l == label) {
            *function = *ours;
        }
    }
    MaterialProperties {
        render_method: properties.render_method,
        alpha_mode: properties.alpha_mode,
        mesh_pipeline_key_bits: properties.mesh_pipeline_key_bits,
        depth_bias: properties.depth_bias,
        reads_view_transmission_texture: properties.reads_view_transmission_texture,
        render_phase_type: properties.render_phase_type,
        material_layout: properties.material_layout.clone(),
        draw_functions,
        shaders: properties.shaders.clone(),
        bindless: properties.bindless,
        base_specialize: properties.base_specialize,
        prepass_specialize: properties.prepass_specialize,
        user_specialize: properties.user_specialize,
        material_key: properties.material_key.clone(),
        shadows_enabled: properties.shadows_enabled,
        prepass_enabled: properties.prepass_enabled,
    }
}
