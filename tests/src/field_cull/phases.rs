//! The field draws through phase items of its own, read from the render world's phases:
//! every chunk a view sees (and only those) is queued by the field into that view's
//! `Opaque3d`, prepass and shadow phases (its deferred prepass instead of the main pass
//! and the prepass when the field renders deferred), once, with the field's draws; no chunk is in a
//! bin of Bevy's material draws; and the field material Bevy prepared keeps Bevy's own
//! draw functions (nothing swaps them). Every pipeline the items name is made: the
//! field's shaders compile for each pass. A second frame queues the same items again, not
//! twice. A field whose shadows are off is in no shadow phase.

use super::*;
use bevy::core_pipeline::core_3d::Opaque3d;
use bevy::core_pipeline::deferred::Opaque3dDeferred;
use bevy::core_pipeline::prepass::{
    DeferredPrepass, DepthPrepass, MotionVectorPrepass, Opaque3dPrepass,
};
use bevy::mesh::MeshTag;
use bevy::pbr::{
    DefaultOpaqueRendererMethod, DrawMaterial, DrawPrepass, MainPassOpaqueDrawFunction,
    PreparedMaterial, Shadow, ShadowsDrawFunction,
};
use bevy::render::RenderApp;
use bevy::render::camera::ExtractedCamera;
use bevy::render::erased_render_asset::ErasedRenderAssets;
use bevy::render::render_phase::{
    BinnedPhaseItem, BinnedRenderPhase, DrawFunctionId, DrawFunctions, ViewBinnedRenderPhases,
};
use bevy::render::render_resource::{CachedPipelineState, CachedRenderPipelineId, PipelineCache};
use bevy::render::sync_world::MainEntity;
use bevy::render::view::{
    ExtractedView, RenderShadowMapVisibleEntities, RenderVisibleEntities, RetainedViewEntity,
};
use bevy_grass_wind::field::FieldChunkOf;
use bevy_grass_wind::field::render_world::{DrawField, DrawFieldPrepass, FieldItems};
use std::collections::{BTreeMap, BTreeSet};

/// Every entity in a phase's bins (batchable, unbatchable and non-mesh ones), with the
/// draw function of each bin it is in, once a bin.
fn binned<P: BinnedPhaseItem>(
    phase: &BinnedRenderPhase<P>,
    draw_of: impl Fn(&P::BatchSetKey) -> DrawFunctionId,
) -> BTreeMap<MainEntity, Vec<DrawFunctionId>> {
    let mut of: BTreeMap<MainEntity, Vec<DrawFunctionId>> = BTreeMap::new();
    for ((set, _), bin) in &phase.batchable_meshes {
        for entity in bin.entities().keys() {
            of.entry(*entity).or_default().push(draw_of(set));
        }
    }
    for ((set, _), bin) in &phase.unbatchable_meshes {
        for entity in bin.entities.keys() {
            of.entry(*entity).or_default().push(draw_of(set));
        }
    }
    for ((set, _), bin) in &phase.non_mesh_items {
        for entity in bin.entities.keys() {
            of.entry(*entity).or_default().push(draw_of(set));
        }
    }
    of
}

/// What a view's phase holds of `chunks`: each chunk in it, with its bins' draws.
fn of_chunks<P: BinnedPhaseItem>(
    phases: &ViewBinnedRenderPhases<P>,
    view: RetainedViewEntity,
    chunks: &BTreeSet<MainEntity>,
    draw_of: impl Fn(&P::BatchSetKey) -> DrawFunctionId,
) -> BTreeMap<MainEntity, Vec<DrawFunctionId>> {
    let phase = phases.get(&view).expect("the view's phase");
    binned(phase, draw_of)
        .into_iter()
        .filter(|(e, _)| chunks.contains(e))
        .collect()
}

/// The pipelines of the bins of `phases` that hold any of `chunks`.
fn pipelines_of<P: BinnedPhaseItem>(
    phases: &ViewBinnedRenderPhases<P>,
    chunks: &BTreeSet<MainEntity>,
    pipeline: impl Fn(&P::BatchSetKey) -> CachedRenderPipelineId,
) -> Vec<CachedRenderPipelineId> {
    phases
        .values()
        .flat_map(|phase| phase.unbatchable_meshes.iter())
        .filter(|(_, bin)| bin.entities.keys().any(|e| chunks.contains(e)))
        .map(|((set, _), _)| pipeline(set))
        .collect()
}

/// Runs frames until every pipeline the field's items are drawn with is made (the
/// field's shaders compile for each pass: main, prepass, deferred, shadow); returns
/// how many there are. Fails on a pipeline that fails.
fn await_pipelines(app: &mut App, field: Entity) -> usize {
    for _ in 0..200 {
        let chunks = slotted(app, field);
        let render = app.sub_app(RenderApp).world();
        let mut ids = pipelines_of(
            render.resource::<ViewBinnedRenderPhases<Opaque3d>>(),
            &chunks,
            |k| k.pipeline,
        );
        ids.extend(pipelines_of(
            render.resource::<ViewBinnedRenderPhases<Opaque3dPrepass>>(),
            &chunks,
            |k| k.pipeline,
        ));
        ids.extend(pipelines_of(
            render.resource::<ViewBinnedRenderPhases<Opaque3dDeferred>>(),
            &chunks,
            |k| k.pipeline,
        ));
        ids.extend(pipelines_of(
            render.resource::<ViewBinnedRenderPhases<Shadow>>(),
            &chunks,
            |k| k.pipeline,
        ));
        ids.sort_by_key(|id| id.id());
        ids.dedup();
        let cache = render.resource::<PipelineCache>();
        let mut made = 0;
        for &id in &ids {
            match cache.get_render_pipeline_state(id) {
                CachedPipelineState::Ok(_) => made += 1,
                CachedPipelineState::Err(e) => panic!("a field pipeline failed: {e}"),
                _ => {}
            }
        }
        if !ids.is_empty() && made == ids.len() {
            return made;
        }
        app.update();
    }
    panic!("the field's pipelines were not made in 200 frames");
}

/// The meshes a view's visible entities list.
fn meshes_of(visible: &RenderVisibleEntities) -> BTreeSet<MainEntity> {
    visible
        .get::<Mesh3d>()
        .map(|c| c.iter_visible().map(|(_, m)| *m).collect())
        .unwrap_or_default()
}

/// The field's chunks with a slot this frame (those it draws), from the main world.
fn slotted(app: &mut App, field: Entity) -> BTreeSet<MainEntity> {
    let world = app.world_mut();
    let mut q = world.query::<(Entity, &FieldChunkOf, &MeshTag)>();
    q.iter(world)
        .filter(|(_, of, tag)| of.0 == field && tag.0 != u32::MAX)
        .map(|(e, ..)| MainEntity::from(e))
        .collect()
}

/// Checks one frame's phases of the app with `shadows` (the field drawn `deferred` or
/// not); returns how many items each of the camera's lit pass (its main pass, or its
/// deferred prepass), its prepass and its cascades' shadow maps hold.
fn check_phases(app: &mut App, field: Entity, shadows: FieldShadows, deferred: bool) -> [usize; 3] {
    let chunks = slotted(app, field);
    assert!(!chunks.is_empty(), "the field has chunks in view");
    let material = app
        .world()
        .get::<FieldLayout>(field)
        .expect("built")
        .material
        .id();
    let render = app.sub_app_mut(RenderApp).world_mut();
    // What each view sees of the meshes: a camera's own list, a cascade's from its
    // light's (as Bevy's shadow queue reads them).
    let mut lights = render.query::<&RenderShadowMapVisibleEntities>();
    let cascades: Vec<(RetainedViewEntity, BTreeSet<MainEntity>)> = lights
        .iter(render)
        .flat_map(|l| l.subviews.iter())
        .map(|(view, visible)| (*view, meshes_of(visible)))
        .collect();
    let mut q = render.query::<(
        &ExtractedView,
        Option<&RenderVisibleEntities>,
        Has<ExtractedCamera>,
    )>();
    let views: Vec<(RetainedViewEntity, BTreeSet<MainEntity>, bool)> = q
        .iter(render)
        .map(|(v, visible, is_camera)| {
            let id = v.retained_view_entity;
            let seen = if is_camera {
                visible.map(meshes_of).unwrap_or_default()
            } else {
                cascades
                    .iter()
                    .find(|(c, _)| *c == id)
                    .map(|(_, seen)| seen.clone())
                    .unwrap_or_default()
            };
            (id, seen, is_camera)
        })
        .collect();
    let items = render.resource::<FieldItems>();
    assert!(
        chunks.iter().all(|c| items.contains(*c)),
        "the render world knows every chunk the field draws"
    );
    let main_draw = render
        .resource::<DrawFunctions<Opaque3d>>()
        .read()
        .id::<DrawField>();
    let deferred_draw = render
        .resource::<DrawFunctions<Opaque3dDeferred>>()
        .read()
        .id::<DrawFieldPrepass>();
    let ours = [
        if deferred { deferred_draw } else { main_draw },
        render
            .resource::<DrawFunctions<Opaque3dPrepass>>()
            .read()
            .id::<DrawFieldPrepass>(),
        render
            .resource::<DrawFunctions<Shadow>>()
            .read()
            .id::<DrawFieldPrepass>(),
    ];
    // The prepared material keeps Bevy's own draws: nothing swapped them.
    let bevy_main = render
        .resource::<DrawFunctions<Opaque3d>>()
        .read()
        .id::<DrawMaterial>();
    let bevy_shadow = render
        .resource::<DrawFunctions<Shadow>>()
        .read()
        .id::<DrawPrepass>();
    let prepared = render
        .resource::<ErasedRenderAssets<PreparedMaterial>>()
        .get(material)
        .expect("Bevy prepared the field's material");
    assert_eq!(
        prepared
            .properties
            .get_draw_function(MainPassOpaqueDrawFunction),
        Some(bevy_main),
        "the field material's main draw is Bevy's"
    );
    assert_eq!(
        prepared.properties.get_draw_function(ShadowsDrawFunction),
        Some(bevy_shadow),
        "the field material's shadow draw is Bevy's"
    );
    let mut counts = [0; 3];
    for (view, seen, is_camera) in &views {
        let expected: BTreeSet<MainEntity> = seen.intersection(&chunks).copied().collect();
        let mut phases: Vec<(usize, BTreeMap<MainEntity, Vec<DrawFunctionId>>)> = Vec::new();
        if *is_camera {
            let main = of_chunks(
                render.resource::<ViewBinnedRenderPhases<Opaque3d>>(),
                *view,
                &chunks,
                |k| k.draw_function,
            );
            let prepass = of_chunks(
                render.resource::<ViewBinnedRenderPhases<Opaque3dPrepass>>(),
                *view,
                &chunks,
                |k| k.draw_function,
            );
            if deferred {
                // A deferred field is drawn in the deferred prepass alone.
                assert!(
                    main.is_empty() && prepass.is_empty(),
                    "a deferred field's chunks in the main pass or the forward prepass"
                );
                let lit = of_chunks(
                    render.resource::<ViewBinnedRenderPhases<Opaque3dDeferred>>(),
                    *view,
                    &chunks,
                    |k| k.draw_function,
                );
                phases.push((0, lit));
            } else {
                phases.push((0, main));
                phases.push((1, prepass));
            }
        } else if let Some(shadow) = render
            .resource::<ViewBinnedRenderPhases<Shadow>>()
            .get(view)
        {
            let of: BTreeMap<_, _> = binned(shadow, |k| k.draw_function)
                .into_iter()
                .filter(|(e, _)| chunks.contains(e))
                .collect();
            phases.push((2, of));
        }
        for (which, of) in phases {
            let queued: BTreeSet<MainEntity> = of.keys().copied().collect();
            for (chunk, draws) in &of {
                assert_eq!(
                    draws,
                    &vec![ours[which]],
                    "chunk {chunk:?} in phase {which}: once, with the field's own draw"
                );
            }
            if which == 2 && shadows == FieldShadows::Off {
                assert!(queued.is_empty(), "a field without shadows casts none");
            } else {
                assert_eq!(
                    queued, expected,
                    "phase {which} of {view:?}: the chunks the view sees, no more"
                );
            }
            counts[which] += queued.len();
        }
    }
    counts
}

#[test]
fn the_field_queues_its_own_phase_items_and_leaves_bevy_s_material_draws_alone() {
    let test = "field_cull::phases::the_field_queues_its_own_phase_items_and_leaves_bevy_s_material_draws_alone";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    for (shadows, deferred) in [
        (FieldShadows::Full, false),
        (FieldShadows::Off, false),
        (FieldShadows::Full, true),
    ] {
        let (mut app, camera, field) = app_with(FieldPassSettings::default(), Some(shadows));
        let mut camera = app.world_mut().entity_mut(camera);
        camera.insert((DepthPrepass, MotionVectorPrepass));
        if deferred {
            camera.insert((DeferredPrepass, Msaa::Off));
            app.insert_resource(DefaultOpaqueRendererMethod::deferred());
        }
        kept_and_counts(&mut app);
        let pipelines = await_pipelines(&mut app, field);
        let first = check_phases(&mut app, field, shadows, deferred);
        app.update();
        let second = check_phases(&mut app, field, shadows, deferred);
        assert!(first[0] > 4, "{first:?}");
        assert_eq!(first[1], if deferred { 0 } else { first[0] }, "{first:?}");
        if shadows == FieldShadows::Full {
            assert!(first[2] > 0, "the cascades draw the field: {first:?}");
        }
        assert_eq!(
            first, second,
            "a still camera's items are queued once again"
        );
        eprintln!(
            "{test}: shadows {shadows:?}{}: {pipelines} pipelines made; {} chunk items in the {} pass, {} in the \
             prepass, {} in the cascades' shadow maps, all the field's own",
            if deferred { ", deferred" } else { "" },
            first[0],
            if deferred { "deferred" } else { "main" },
            first[1],
            first[2]
        );
    }
}
