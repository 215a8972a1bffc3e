//! The fields' own phase items, in the render world. A chunk entity has a mesh (one
//! blade's ribbon) but no `MeshMaterial3d`, so Bevy's material queues never see it. Each
//! frame the field queues every chunk that a view sees into that view's phases itself:
//! `Opaque3d`, the prepass (depth, normals, motion vectors), the deferred prepass when
//! the camera renders deferred, and `Shadow`. Its pipelines are specialised from Bevy's
//! mesh and prepass pipeline keys (MSAA, HDR, fog, shadow filtering and the other view
//! keys, the mesh's keys) and the field material's own properties: its shaders, its bind
//! group layout and the standard material's specialisation. `draw`'s commands draw each
//! item from the field cull's indirect draws. No prepared material is changed.

use bevy::core_pipeline::core_3d::{Opaque3d, Opaque3dBatchSetKey, Opaque3dBinKey};
use bevy::core_pipeline::deferred::Opaque3dDeferred;
use bevy::core_pipeline::prepass::{
    Opaque3dPrepass, OpaqueNoLightmap3dBatchSetKey, OpaqueNoLightmap3dBinKey,
};
use bevy::light::CascadeShadowConfig;
use bevy::material::OpaqueRendererMethod;
use bevy::material::RenderPhaseType;
use bevy::pbr::{
    ExtractedDirectionalLight, LightEntity, LightKeyCache, MaterialPipeline, MeshPipelineKey,
    PrepassPipeline, PrepassPipelineSpecializer, RenderMeshInstanceFlags, Shadow,
    ShadowBatchSetKey, ShadowBinKey, ViewKeyCache, ViewKeyPrepassCache, alpha_mode_pipeline_key,
    queue_material_meshes, queue_prepass_material_meshes, queue_shadows,
};
use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use bevy::render::render_phase::{
    BinnedPhaseItem, BinnedRenderPhaseType, DrawFunctions, InputUniformIndex,
    ViewBinnedRenderPhases,
};
use bevy::render::render_resource::SpecializedMeshPipelines;
use bevy::render::sync_world::MainEntity;
use bevy::render::view::{
    ExtractedView, RenderShadowMapVisibleEntities, RenderVisibleEntities, RetainedViewEntity,
};
use bevy::render::{ExtractSchedule, Render, RenderApp, RenderSystems};

use super::draw::{DrawField, DrawFieldPrepass};
use super::items::{
    ChunkData, FieldItems, FieldMainPipeline, Found, extract_items, pipeline_key, prepass_pipeline,
};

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
        let mut found = Found::default();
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
            let found = found
                .entry((chunk.material, chunk.mesh_id))
                .or_insert_with(|| {
                    let mesh_key = *view_key
                        | MeshPipelineKey::from_bits_retain(chunk.mesh.key_bits.bits())
                        | props.mesh_pipeline_key_bits.downcast::<MeshPipelineKey>()
                        | alpha_mode_pipeline_key(props.alpha_mode, msaa);
                    let specializer = FieldMainPipeline {
                        material: material.clone(),
                        properties: props.clone(),
                    };
                    let key = pipeline_key(&chunk, mesh_key);
                    pipelines
                        .specialize(&data.cache, &specializer, key, &chunk.mesh.layout)
                        .inspect_err(|e| error!("a grass field's pipeline: {e}"))
                        .ok()
                });
            let Some(pipeline) = *found else {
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
        let mut found = Found::default();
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
            let Some(pipeline) = *found
                .entry((chunk.material, chunk.mesh_id))
                .or_insert_with(|| prepass_pipeline(&data, &mut pipelines, &prepass, &chunk, key))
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

/// How far from its camera cascade `index` of a sun shadowed by `config` starts: 0 for
/// the first, else the overlap's share short of the one before's end (as Bevy's
/// cascades are built).
fn cascade_start(config: &CascadeShadowConfig, index: usize) -> f32 {
    match index.checked_sub(1).and_then(|i| config.bounds.get(i)) {
        Some(end) => (1.0 - config.overlap_proportion) * end,
        None => 0.0,
    }
}

/// Queues the shadow-casting chunks each shadow map's view meets into its `Shadow`
/// phase; a sun's cascade that starts past where a field's shadows end
/// ([`FieldShadows::Near`](crate::field::FieldShadows::Near)) gets none of its chunks. The shadow map draws its camera's blades (`rows`), so nothing is culled here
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
    suns: Query<&ExtractedDirectionalLight>,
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
        // Where a sun's cascade starts, as far from the camera as Bevy's cascades put
        // it: a field whose shadows end before it draws none of its chunks there.
        let starts = match light {
            LightEntity::Directional {
                light_entity,
                cascade_index,
            } => suns.get(*light_entity).ok().map_or(0.0, |sun| {
                cascade_start(&sun.cascade_shadow_config, *cascade_index)
            }),
            _ => 0.0,
        };
        let mut items = Vec::new();
        let mut found = Found::default();
        let seen = shadow_visible(&visible, light, view).and_then(|v| v.get::<Mesh3d>());
        for (_, &entity) in seen.into_iter().flat_map(|v| v.iter_visible()) {
            if data
                .items
                .shadow_ends
                .get(&entity)
                .is_some_and(|end| starts >= *end)
            {
                continue;
            }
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
                *found
                    .entry((chunk.material, chunk.mesh_id))
                    .or_insert_with(|| {
                        prepass_pipeline(&data, &mut pipelines, &prepass, &chunk, *light_key)
                    })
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
