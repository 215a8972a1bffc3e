//! The blades the cull keeps for a camera, and for each of two cameras, are those the
//! CPU says each sees.

use super::*;

#[test]
fn the_blades_kept_for_a_camera_are_those_the_cpu_says_it_sees() {
    let test = "field_cull::cameras::the_blades_kept_for_a_camera_are_those_the_cpu_says_it_sees";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    let (mut app, camera, field) = app(FieldPassSettings::default());
    // Until the field is built, its chunks in view have slots, and the cull's pipeline
    // is ready and has run.
    let (kept, counts) = kept_and_counts(&mut app);
    let (kept, counts) = (&kept, &counts);
    let drawn = app.world().resource::<FieldDrawn>().clone();
    // Asked for and left out, then placed, each a view, then those to pose and those
    // read.
    assert_eq!(counts.len(), 2 * MAX_FIELD_VIEWS as usize + 3);
    assert_eq!(
        counts[MAX_FIELD_VIEWS as usize + 1],
        counts[0],
        "every asked blade placed"
    );
    assert_eq!(
        counts[MAX_FIELD_VIEWS as usize], 0,
        "every kept blade found room"
    );
    // No light casts shadows here: the camera is the only view.
    assert!(counts[1..MAX_FIELD_VIEWS as usize].iter().all(|&n| n == 0));
    // The GPU's: the camera's share, each its place in the instances.
    let world = app.world_mut();
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    let spec = world.get::<GrassField>(field).expect("a field").clone();
    let slots = world.get::<FieldSlots>(field).expect("slots").clone();
    let per_chunk = layout.spec.blades_per_chunk();
    let of_slot = slots_in_use(&layout, &slots);
    assert!(of_slot.len() > 4, "chunks in view: {}", of_slot.len());
    let gpu_set = by_id(&kept[..counts[0] as usize], &of_slot, per_chunk);
    // The CPU's, over the same chunks: the camera's frustum, the far plane left out.
    let (eye, planes) = camera_planes(world, camera);
    let cells: Vec<(u32, u32)> = of_slot.values().copied().collect();
    let cpu = oracle(&layout, &spec, &cells, eye, &planes, 0.0);
    let (missing, extra, edge_differ) = differences(&cpu, &gpu_set);
    assert!(
        missing.is_empty() && extra.is_empty(),
        "the CPU keeps {} blades and the GPU {}: {} kept by the CPU only ({:?}…), {} by the GPU only ({:?}…)",
        cpu.kept.len(),
        gpu_set.len(),
        missing.len(),
        &missing[..missing.len().min(4)],
        extra.len(),
        &extra[..extra.len().min(4)]
    );
    let (out_of_view, thinned) = (cpu.out_of_view, cpu.thinned);
    // The view, the fade and the LOD each took blades out, so each rule was tested.
    assert!(
        out_of_view > 100 && thinned > 100,
        "out of view {out_of_view}, thinned {thinned}"
    );
    assert!(cpu.kept.len() > 500, "kept {}", cpu.kept.len());
    // The counters reach FieldStats every COUNTS_EVERY frames: the same scene, the same
    // count.
    for _ in 0..=COUNTS_EVERY + 5 {
        app.update();
    }
    let stats = app.world().resource::<FieldStats>().clone();
    assert_eq!(stats.drawn_blades, u64::from(counts[0]));
    assert_eq!(stats.undrawn_blades, 0);
    assert_eq!(stats.drawn_bytes, drawn.gpu_bytes());
    eprintln!(
        "{test}: {} blades kept for the camera, the CPU's own; {out_of_view} out of its view, \
         {thinned} thinned or faded out; {} within a hair of the frustum's edge, {edge_differ} \
         of them kept by one side only",
        gpu_set.len(),
        cpu.edge.len()
    );
}

#[test]
fn two_cameras_each_keep_the_blades_the_cpu_says_they_see() {
    let test = "field_cull::cameras::two_cameras_each_keep_the_blades_the_cpu_says_they_see";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    let (mut app, first, field) = app(FieldPassSettings::default());
    // A second camera across the field, looking the other way, into an image of its own.
    let target = grass_wind_tests::render_target(app.world_mut(), 64, 64);
    let second = app
        .world_mut()
        .spawn((
            Camera3d::default(),
            Camera {
                order: 1,
                ..default()
            },
            RenderTarget::Image(target.into()),
            Transform::from_xyz(5.0, 2.0, -6.0).looking_at(Vec3::new(-2.0, 0.0, 3.0), Vec3::Y),
        ))
        .id();
    let (kept, counts) = kept_and_counts(&mut app);
    assert!(
        counts[1] > 0 && counts[2..MAX_FIELD_VIEWS as usize].iter().all(|&n| n == 0),
        "{counts:?}"
    );
    let world = app.world_mut();
    let per_view = world.resource::<FieldDrawn>().instances_per_view as usize;
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    let spec = world.get::<GrassField>(field).expect("a field").clone();
    let slots = world.get::<FieldSlots>(field).expect("slots").clone();
    let of_slot = slots_in_use(&layout, &slots);
    let cells: Vec<(u32, u32)> = of_slot.values().copied().collect();
    let cpu: Vec<Oracle> = [first, second]
        .iter()
        .map(|&camera| {
            let (eye, planes) = camera_planes(world, camera);
            oracle(&layout, &spec, &cells, eye, &planes, 0.0)
        })
        .collect();
    let overlap = cpu[0].kept.intersection(&cpu[1].kept).count();
    assert!(
        overlap < cpu[0].kept.len().min(cpu[1].kept.len()) / 2,
        "the cameras see mostly other blades ({overlap} in common)"
    );
    let mut matched = Vec::new();
    for v in 0..2 {
        let start = v * per_view;
        let gpu = by_id(
            &kept[start..start + counts[v] as usize],
            &of_slot,
            layout.spec.blades_per_chunk(),
        );
        let found = cpu.iter().position(|c| {
            let (missing, extra, _) = differences(c, &gpu);
            missing.is_empty() && extra.is_empty()
        });
        matched.push(
            found.unwrap_or_else(|| panic!("view {v} ({} blades) is neither camera's", gpu.len())),
        );
    }
    matched.sort_unstable();
    assert_eq!(matched, [0, 1], "each camera once");
    // Each camera rejected by their boxes the chunks out of its view before reading a
    // blade of them (and, as above, lost no blade it keeps): the cull read fewer blades
    // than the two cameras' chunks hold.
    let world = app.world_mut();
    let mut q = world.query::<(
        &bevy_grass_wind::field::FieldChunkBlades,
        &bevy::mesh::MeshTag,
        &bevy_grass_wind::field::FieldLevel,
    )>();
    let listed: u64 = q
        .iter(world)
        .filter(|(_, tag, level)| level.0 == 0 && of_slot.contains_key(&tag.0))
        .map(|(blades, ..)| u64::from(blades.0))
        .sum();
    let read = u64::from(counts[2 * MAX_FIELD_VIEWS as usize + 2]);
    assert!(
        read >= u64::from(counts[0] + counts[1]) && read < 2 * listed,
        "the cull read {read} blades for the two cameras, of {listed} in the listed chunks"
    );
    eprintln!(
        "{test}: the cameras keep {} and {} blades, {overlap} of them the same, each the \
         CPU's own; the cull read {read} blades for them, of 2 × {listed} without the \
         chunks' boxes",
        cpu[0].kept.len(),
        cpu[1].kept.len()
    );
}
