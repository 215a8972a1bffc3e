//! Shadow maps draw the camera's blades: no cascade culls on its own (the cull keeps
//! blades for the camera alone, whatever the number of cascades), each cascade's draw of
//! each chunk is the camera's, and the camera keeps, beside the blades in its view, those
//! out of it whose shadows its sun may throw into it.

use super::*;
use bevy::render::RenderApp;
use bevy::render::camera::ExtractedCamera;
use bevy::render::sync_world::MainEntity;
use bevy::render::view::ExtractedView;
use bevy_grass_wind::field::FieldChunkOf;
use bevy_grass_wind::field::render_world::{FieldDraws, SLOT_DRAWS};

/// How far the test's sun (at (3, 10, 2), looking at the origin) throws a blade's shadow,
/// in the blade's heights, with the quarter more the cull keeps for sloped ground: its
/// run over its fall.
fn sun_reach() -> f32 {
    let d = sun_direction();
    1.25 * d.xz().length() / d.y.abs()
}

/// The direction the test's sun shines along.
fn sun_direction() -> Vec3 {
    (Vec3::ZERO - Vec3::new(3.0, 10.0, 2.0)).normalize()
}

#[test]
fn each_shadow_map_draws_the_camera_s_blades_and_culls_none_of_its_own() {
    let test =
        "field_cull::shadows::each_shadow_map_draws_the_camera_s_blades_and_culls_none_of_its_own";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    let (mut app, camera, field) =
        app_with(FieldPassSettings::default(), Some(FieldShadows::Near(8.0)));
    let (kept, counts) = kept_and_counts(&mut app);
    // The camera alone is culled for: its two cascades keep nothing of their own.
    assert!(counts[0] > 0, "{counts:?}");
    assert!(
        counts[1..MAX_FIELD_VIEWS as usize].iter().all(|&n| n == 0),
        "a shadow map culled on its own: {counts:?}"
    );
    // Each cascade's draw of each chunk is the camera's own range's: its casters, which
    // lead it (the draw after the camera's two).
    let chunks: Vec<MainEntity> = {
        let world = app.world_mut();
        let mut q = world.query::<(Entity, &FieldChunkOf)>();
        q.iter(world)
            .filter(|(_, of)| of.0 == field)
            .map(|(e, _)| MainEntity::from(e))
            .collect()
    };
    {
        let render = app.sub_app_mut(RenderApp).world_mut();
        let mut q = render.query::<(Entity, &ExtractedView, Option<&ExtractedCamera>)>();
        let views: Vec<(Entity, bool, MainEntity)> = q
            .iter(render)
            .map(|(e, v, c)| (e, c.is_some(), v.retained_view_entity.auxiliary_entity))
            .collect();
        let draws = render.resource::<FieldDraws>();
        let own = views
            .iter()
            .find(|(_, is_camera, _)| *is_camera)
            .expect("the camera's view")
            .0;
        let cascades: Vec<Entity> = views
            .iter()
            .filter(|(_, is_camera, of)| !is_camera && *of == MainEntity::from(camera))
            .map(|(e, ..)| *e)
            .collect();
        assert_eq!(cascades.len(), 2, "the camera's two cascades");
        let mut drawn = 0;
        for &chunk in &chunks {
            let mine = draws.offset(own, chunk);
            for &cascade in &cascades {
                assert_eq!(
                    draws.offset(cascade, chunk),
                    mine.map(|at| at + 2 * 20),
                    "chunk {chunk:?}: a cascade draws other blades than its camera's casters"
                );
            }
            drawn += usize::from(mine.is_some());
        }
        assert!(drawn > 4, "{drawn} chunks drawn");
    }
    // The camera keeps what the CPU says it does, shadows that fall into view included.
    let world = app.world_mut();
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    let spec = world.get::<GrassField>(field).expect("a field").clone();
    let slots = world.get::<FieldSlots>(field).expect("slots").clone();
    let per_chunk = layout.spec.blades_per_chunk();
    let of_slot = slots_in_use(&layout, &slots);
    let cells: Vec<(u32, u32)> = of_slot.values().copied().collect();
    let (eye, planes) = camera_planes(world, camera);
    // Shadows fall along the sun: a caster's bound is swept along it as far as the sun
    // throws its shadow across the ground.
    let along = sun_reach() / sun_direction().xz().length();
    let cpu = oracle_thrown(
        &layout,
        &spec,
        &cells,
        (eye, &planes),
        (0.0, Some((sun_direction(), along))),
    );
    let gpu = by_id(&kept[..counts[0] as usize], &of_slot, per_chunk);
    let (missing, extra, edges) = differences(&cpu, &gpu);
    assert!(
        missing.is_empty() && extra.is_empty(),
        "{} blades the CPU keeps were not kept, {} kept that it does not ({:?})",
        missing.len(),
        extra.len(),
        extra.iter().take(4).collect::<Vec<_>>()
    );
    // Some blades out of the view are kept only for their shadows.
    let in_view = oracle(&layout, &spec, &cells, eye, &planes, 0.0);
    let for_shadows = cpu.kept.difference(&in_view.kept).count();
    assert!(
        for_shadows > 10,
        "{for_shadows} blades kept for their shadows"
    );
    eprintln!(
        "{test}: the camera keeps {} blades, {for_shadows} of them only for their shadows \
         (reach {:.3} of a blade's height), the CPU's own ({edges} at an edge on one side \
         only); its 2 cascades draw the same",
        cpu.kept.len(),
        sun_reach()
    );
}

#[test]
fn a_shadow_map_draws_the_casters_alone_and_a_cascade_past_near_draws_none() {
    let test = "field_cull::shadows::a_shadow_map_draws_the_casters_alone_and_a_cascade_past_\
                near_draws_none";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    use bevy::pbr::{LightEntity, Shadow};
    use bevy::render::render_phase::ViewBinnedRenderPhases;
    // Shadows within 4 m: the test's second cascade starts at 4 m (0.8 of the first's
    // 5 m), the first at 0.
    let (mut app, _camera, field) =
        app_with(FieldPassSettings::default(), Some(FieldShadows::Near(4.0)));
    let (_, counts) = kept_and_counts(&mut app);
    assert!(counts[0] > 0, "{counts:?}");
    let drawn = app.world().resource::<FieldDrawn>().clone();
    let words = read_words(&mut app, std::slice::from_ref(&drawn.buffer)).remove(0);
    let args = super::room::read_args(&mut app);
    let world = app.world_mut();
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    let slots = world.get::<FieldSlots>(field).expect("slots").clone();
    let of_slot = slots_in_use(&layout, &slots);
    // In the camera's row, each slot's levels: the camera's draw, and its shadow maps'
    // of the same range's first blades, every one a caster and every other blade not.
    let (mut casters, mut others) = (0, 0);
    for &slot in of_slot.keys() {
        for level in 0..2u32 {
            let at = |k: u32| ((slot * SLOT_DRAWS + k) * 5) as usize;
            let (count, first) = (args[at(level) + 1], args[at(level) + 4]);
            let (shadow, shadow_first) = (args[at(level + 2) + 1], args[at(level + 2) + 4]);
            assert!(
                shadow <= count,
                "slot {slot} level {level}: {shadow} of {count}"
            );
            if count == 0 {
                continue;
            }
            assert_eq!(shadow_first, first, "the casters lead the range");
            for k in first..first + count {
                let casts = words[2 * k as usize + 1] & 0x8000_0000 == 0;
                assert_eq!(
                    casts,
                    k < first + shadow,
                    "slot {slot} level {level}, blade {k}"
                );
            }
            casters += shadow;
            others += count - shadow;
        }
    }
    assert!(
        casters > 20 && others > 20,
        "{casters} casters, {others} not"
    );
    // The field's chunks in each of the sun's cascades: the first holds some, the second
    // (past 4 m) none.
    let chunks: std::collections::BTreeSet<MainEntity> = {
        let mut q = world.query::<(Entity, &FieldChunkOf)>();
        q.iter(world)
            .filter(|(_, of)| of.0 == field)
            .map(|(e, _)| MainEntity::from(e))
            .collect()
    };
    let render = app.sub_app_mut(RenderApp).world_mut();
    let mut q = render.query::<(&ExtractedView, &LightEntity)>();
    let cascades: Vec<(usize, bevy::render::view::RetainedViewEntity)> = q
        .iter(render)
        .filter_map(|(view, light)| match light {
            LightEntity::Directional { cascade_index, .. } => {
                Some((*cascade_index, view.retained_view_entity))
            }
            _ => None,
        })
        .collect();
    let phases = render.resource::<ViewBinnedRenderPhases<Shadow>>();
    let mut per_cascade = [0usize; 2];
    for (index, view) in cascades {
        let Some(phase) = phases.get(&view) else {
            continue;
        };
        let mut queued = 0;
        for (_, bin) in &phase.batchable_meshes {
            queued += bin.entities().keys().filter(|e| chunks.contains(e)).count();
        }
        for (_, bin) in &phase.unbatchable_meshes {
            queued += bin.entities.keys().filter(|e| chunks.contains(e)).count();
        }
        per_cascade[index] += queued;
    }
    assert!(
        per_cascade[0] > 0,
        "the near cascade draws the field: {per_cascade:?}"
    );
    assert_eq!(per_cascade[1], 0, "a cascade past Near(4) draws none of it");
    eprintln!(
        "{test}: shadow maps draw {casters} casters and lay out none of the {others} others; \
         the cascades hold {per_cascade:?} of the field's chunks"
    );
}

#[test]
fn a_chunk_only_a_shadow_map_sees_is_not_posed() {
    let test = "field_cull::shadows::a_chunk_only_a_shadow_map_sees_is_not_posed";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    use bevy::camera::primitives::Aabb;
    use bevy::camera::visibility::ViewVisibility;
    use bevy::mesh::MeshTag;
    let (mut app, camera, field) = app_with(FieldPassSettings::default(), Some(FieldShadows::Full));
    let (_, counts) = kept_and_counts(&mut app);
    assert!(counts[0] > 0, "{counts:?}");
    let world = app.world_mut();
    let (_, planes) = camera_planes(world, camera);
    // The camera's view widened every way by as far as the sun throws a shadow (a
    // chunk's box is widened by that many of its heights across the ground).
    let reach = sun_reach();
    let mut q = world.query::<(
        &FieldChunkOf,
        &ViewVisibility,
        &Aabb,
        &GlobalTransform,
        &MeshTag,
    )>();
    let (mut visible, mut slotted, mut only_shadows) = (0, 0, 0);
    for (of, seen, aabb, place, tag) in q.iter(world) {
        if of.0 != field || !seen.get() {
            continue;
        }
        visible += 1;
        let center = place.transform_point(Vec3::from(aabb.center));
        let half = Vec3::from(aabb.half_extents);
        let across = reach * 2.0 * half.y;
        let wide = half + Vec3::new(across, 0.0, across);
        // The box's reach along each plane's normal (a turned chunk's box is no wider:
        // the field is not turned here).
        let meets = planes.iter().all(|p| {
            let n = p.truncate();
            n.dot(center) + p.w + n.abs().dot(wide) > 0.0
        });
        let has_slot = tag.0 != u32::MAX;
        if has_slot {
            slotted += 1;
            assert!(
                meets,
                "a chunk with a slot is met by the camera's widened view"
            );
        } else {
            only_shadows += 1;
            assert!(!meets, "a chunk the camera's widened view meets has a slot");
        }
    }
    assert!(slotted > 4, "{slotted} chunks posed");
    assert!(
        only_shadows > 0,
        "the sun's cascades see chunks the camera does not: {visible} visible, {slotted} posed"
    );
    eprintln!(
        "{test}: {visible} chunks in view of some view, {slotted} posed, {only_shadows} seen by \
         a shadow map alone and not posed"
    );
}
