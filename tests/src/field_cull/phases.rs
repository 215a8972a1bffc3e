//! The field draws through phase items of its own, read from the render world's phases:
//! every chunk a view sees (and only those) is queued by the field into that view's
//! `Opaque3d`, prepass and shadow phases, once, with the field's draws; no chunk is in a
//! bin of Bevy's material draws; and the field material Bevy prepared keeps Bevy's own
//! draw functions (nothing swaps them). A second frame queues the same items again, not
//! twice. A field whose shadows are off is in no shadow phase.

use super::*;
use bevy::core_pipeline::core_3d::Opaque3d;
use bevy::core_pipeline::prepass::{DepthPrepass, MotionVectorPrepass, Opaque3dPrepass};
use bevy::mesh::MeshTag;
use bevy::pbr::{
    DrawMaterial, DrawPrepass, MainPassOpaqueDrawFunction, PreparedMaterial, Shadow,
    ShadowsDrawFunction,
};
use bevy::render::RenderApp;
use bevy::render::camera::ExtractedCamera;
use bevy::render::erased_render_asset::ErasedRenderAssets;
use bevy::render::render_phase::{
    BinnedPhaseItem, BinnedRenderPhase, DrawFunctionId, DrawFunctions, ViewBinnedRenderPhases,
};
use bevy::render::sync_world::MainEntity;
use bevy::render::view::{
    ExtractedView, RenderShadowMapVisibleEntities, RenderVisibleEntities, RetainedViewEntity,
};
use bevy_grass_wind::field::{DrawField, DrawFieldPrepass, FieldChunkOf, FieldItems};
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

/// Checks one frame's phases of the app with `shadows`; returns how many items each of
/// the camera's main pass, its prepass and its cascades' shadow maps hold.
fn check_phases(app: &mut App, field: Entity, shadows: FieldShadows) -> [usize; 3] {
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
    let ours = [
        render
            .resource::<DrawFunctions<Opaque3d>>()
            .read()
            .id::<DrawField>(),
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
            phases.push((
                0,
                of_chunks(
                    render.resource::<ViewBinnedRenderPhases<Opaque3d>>(),
                    *view,
                    &chunks,
                    |k| k.draw_function,
                ),
            ));
            phases.push((
                1,
                of_chunks(
                    render.resource::<ViewBinnedRenderPhases<Opaque3dPrepass>>(),
                    *view,
                    &chunks,
                    |k| k.draw_function,
                ),
            ));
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
    for shadows in [FieldShadows::Full, FieldShadows::Off] {
        let (mut app, camera, field) = app_with(FieldPassSettings::default(), Some(shadows));
        app.world_mut()
            .entity_mut(camera)
            .insert((DepthPrepass, MotionVectorPrepass));
        kept_and_counts(&mut app);
        let first = check_phases(&mut app, field, shadows);
        app.update();
        let second = check_phases(&mut app, field, shadows);
        assert!(first[0] > 4 && first[1] == first[0], "{first:?}");
        if shadows == FieldShadows::Full {
            assert!(first[2] > 0, "the cascades draw the field: {first:?}");
        }
        assert_eq!(
            first, second,
            "a still camera's items are queued once again"
        );
        eprintln!(
            "{test}: shadows {shadows:?}: {} chunk items in the main pass, {} in the \
             prepass, {} in the cascades' shadow maps, all the field's own",
            first[0], first[1], first[2]
        );
    }
}
