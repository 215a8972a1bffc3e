//! Shadow maps: each cascade keeps the blades whose shadows the CPU says it casts.

use super::*;

#[test]
fn each_shadow_map_keeps_the_blades_whose_shadows_the_cpu_says_it_casts() {
    let test =
        "field_cull::shadows::each_shadow_map_keeps_the_blades_whose_shadows_the_cpu_says_it_casts";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    let (mut app, camera, field) =
        app_with(FieldPassSettings::default(), Some(FieldShadows::Near(8.0)));
    let (kept, counts) = kept_and_counts(&mut app);
    // The camera, then its two cascades: three views.
    assert!(counts[1] > 0 && counts[2] > 0, "{counts:?}");
    assert!(counts[3..].iter().all(|&n| n == 0), "{counts:?}");
    let world = app.world_mut();
    let per_view = world.resource::<FieldDrawn>().instances_per_view as usize;
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    let spec = world.get::<GrassField>(field).expect("a field").clone();
    let slots = world.get::<FieldSlots>(field).expect("slots").clone();
    let per_chunk = layout.spec.blades_per_chunk();
    let of_slot = slots_in_use(&layout, &slots);
    let cells: Vec<(u32, u32)> = of_slot.values().copied().collect();
    let eye = world
        .get::<GlobalTransform>(camera)
        .expect("placed")
        .translation();
    let cascades: Vec<Frustum> = {
        let mut q = world.query::<&CascadesFrusta>();
        let frusta = q.single(world).expect("one sun");
        frusta
            .frusta
            .get(&camera)
            .expect("the camera's cascades")
            .clone()
    };
    assert_eq!(cascades.len(), 2);
    let cpu: Vec<Oracle> = cascades
        .iter()
        .map(|f| {
            let planes: Vec<Vec4> = f.half_spaces[..4].iter().map(|h| h.normal_d()).collect();
            oracle(&layout, &spec, &cells, eye, &planes, true)
        })
        .collect();
    // Each shadow map is one of the cascades, blade for blade; which one is Bevy's order.
    let mut matched = Vec::new();
    let mut edges = 0;
    for v in 1..=2 {
        let start = v * per_view;
        let gpu = by_id(
            &kept[start..start + counts[v] as usize],
            &of_slot,
            per_chunk,
        );
        let found = cpu.iter().position(|c| {
            let (missing, extra, _) = differences(c, &gpu);
            missing.is_empty() && extra.is_empty()
        });
        let Some(c) = found else {
            let (missing, extra, _) = differences(&cpu[0], &gpu);
            let (missing2, extra2, _) = differences(&cpu[1], &gpu);
            panic!(
                "shadow map {v} ({} blades) is neither cascade: {}/{} and {}/{} blades differ",
                gpu.len(),
                missing.len(),
                extra.len(),
                missing2.len(),
                extra2.len()
            );
        };
        edges += differences(&cpu[c], &gpu).2;
        matched.push(c);
    }
    matched.sort_unstable();
    assert_eq!(matched, [0, 1], "each cascade once");
    // The shadow range took blades out that the camera draws: Near(8) casts no shadow
    // past 8 from the camera, and the field is drawn to 12.
    let unranged: Vec<usize> = cascades
        .iter()
        .map(|f| {
            let planes: Vec<Vec4> = f.half_spaces[..4].iter().map(|h| h.normal_d()).collect();
            oracle(&layout, &spec, &cells, eye, &planes, false)
                .kept
                .len()
        })
        .collect();
    assert!(
        unranged[0] + unranged[1] > cpu[0].kept.len() + cpu[1].kept.len() + 100,
        "the shadow range kept {} and {} of {unranged:?}",
        cpu[0].kept.len(),
        cpu[1].kept.len()
    );
    eprintln!(
        "{test}: the cascades keep {} and {} blades, the CPU's own ({unranged:?} without the \
         shadow range); {edges} at an edge kept by one side only",
        cpu[0].kept.len(),
        cpu[1].kept.len()
    );
}
