//! A view's room: its chunks are given room nearest first; from the first that does not
//! fit, no farther chunk is drawn; the blades left out are counted; a still camera draws
//! the same blades frame after frame; and no chunk's range overlaps another's or runs
//! past the view's share. Read from the plugin's own buffers: the kept blades, the
//! counters and the indirect draws.

use super::*;
use bevy::render::RenderApp;
use bevy::render::renderer::{RenderDevice, RenderQueue};
use bevy_grass_wind::field::render_world::{FieldDraws, SLOT_DRAWS};

/// The cull's indirect draws of the last frame (five words a draw), read from the render
/// world.
pub(super) fn read_args(app: &mut App) -> Vec<u32> {
    let render = app.sub_app_mut(RenderApp).world_mut();
    let device = render.resource::<RenderDevice>().wgpu_device().clone();
    let queue = render.resource::<RenderQueue>().clone();
    let args = render
        .resource::<FieldDraws>()
        .args()
        .expect("the cull's draws")
        .clone();
    let size = args.size();
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("args readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(&args, 0, &staging, 0, size);
    queue.submit([encoder.finish()]);
    let slice = staging.slice(..);
    slice.map_async(wgpu::MapMode::Read, |r| r.expect("mapped"));
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("the copy is done");
    let words = slice
        .get_mapped_range()
        .chunks_exact(4)
        .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
        .collect();
    staging.unmap();
    words
}

/// How many blades the CPU's rules keep of each chunk's level (by cell and level), for a
/// camera at `eye`.
fn kept_by_level(
    layout: &FieldLayout,
    spec: &GrassField,
    cpu: &Oracle,
    eye: Vec3,
) -> std::collections::HashMap<((u32, u32), u32), u32> {
    let mut wanted = std::collections::HashMap::new();
    for &(x, z, index) in &cpu.kept {
        let id = BladeId {
            cell: (x, z),
            index,
        };
        let d = layout.blade(id).expect("a blade").root.distance(eye);
        let level = (0..2u32)
            .find(|&l| spec.blade_scale(id, l, d) > 0.0)
            .expect("kept");
        *wanted.entry(((x, z), level)).or_insert(0u32) += 1;
    }
    wanted
}

/// What one frame of the cull left: the kept blades, the counters, the draws.
fn frame(app: &mut App) -> (Vec<u32>, Vec<u32>, Vec<u32>) {
    let (kept, counts) = kept_and_counts(app);
    let args = read_args(app);
    (kept, counts, args)
}

#[test]
fn a_views_room_goes_to_its_nearest_chunks_and_holds_still() {
    let test = "field_cull::room::a_views_room_goes_to_its_nearest_chunks_and_holds_still";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    // The camera keeps some 1,850 blades (the cameras' test): room for 600.
    let (mut app, camera, field) = app(FieldPassSettings {
        instances_per_view: 600,
        ..default()
    });
    let (kept, counts, args) = frame(&mut app);
    let unplaced = counts[MAX_FIELD_VIEWS as usize];
    let placed = counts[0] - unplaced;
    assert!(counts[0] > 600, "asked for {}", counts[0]);
    assert!(
        unplaced > 0 && placed <= 600,
        "{placed} placed, {unplaced} not"
    );
    let world = app.world_mut();
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    let spec = world.get::<GrassField>(field).expect("a field").clone();
    let slots = world.get::<FieldSlots>(field).expect("slots").clone();
    let per_chunk = layout.spec.blades_per_chunk();
    let of_slot = slots_in_use(&layout, &slots);
    let (eye, planes) = camera_planes(world, camera);
    // The draws of the camera's row (the first; one field, whose draws start the row):
    // each chunk's level's range holds that chunk's blades, and no range overlaps
    // another or runs past the view's share.
    let mut ranges: Vec<(u32, u32)> = Vec::new();
    let mut drawn_units = std::collections::HashMap::new();
    for (&slot, &cell) in &of_slot {
        for level in 0..2u32 {
            let a = ((slot * SLOT_DRAWS + level) * 5) as usize;
            let (count, first) = (args[a + 1], args[a + 4]);
            if count == 0 {
                continue;
            }
            assert!(
                first + count <= 600,
                "a range past the share: {first} + {count}"
            );
            for &k in &kept[first as usize..(first + count) as usize] {
                assert_eq!(k / per_chunk, slot, "a blade of its chunk's range");
            }
            ranges.push((first, first + count));
            drawn_units.insert((cell, level), count);
        }
    }
    ranges.sort_unstable();
    for pair in ranges.windows(2) {
        assert!(pair[0].1 <= pair[1].0, "ranges overlap: {pair:?}");
    }
    let total: u32 = ranges.iter().map(|r| r.1 - r.0).sum();
    assert_eq!(total, placed, "the draws hold every placed blade");
    // The CPU's count of each chunk's level's kept blades: a chunk that asked and got no
    // room is no nearer than any chunk that got some.
    let cells: Vec<(u32, u32)> = of_slot.values().copied().collect();
    let cpu = oracle(&layout, &spec, &cells, eye, &planes, 0.0);
    assert!(cpu.edge.is_empty(), "no blade at the frustum's edge here");
    let wanted = kept_by_level(&layout, &spec, &cpu, eye);
    let center = |cell: (u32, u32)| {
        let s = &layout.spec;
        let m = -s.half_size + (Vec2::new(cell.0 as f32, cell.1 as f32) + 0.5) * s.chunk_size;
        (layout.center + Vec3::new(m.x, 0.0, m.y)).distance(eye)
    };
    let mut nearest_left_out = f32::INFINITY;
    for (unit, &n) in &wanted {
        match drawn_units.get(unit) {
            Some(&got) => assert_eq!(got, n, "chunk level {unit:?} drew all it kept"),
            None => nearest_left_out = nearest_left_out.min(center(unit.0)),
        }
    }
    assert!(nearest_left_out.is_finite(), "some chunk was left out");
    let farthest_drawn = drawn_units
        .keys()
        .map(|unit| center(unit.0))
        .fold(0.0f32, f32::max);
    assert!(
        farthest_drawn <= nearest_left_out,
        "a chunk {farthest_drawn} m away was drawn and one {nearest_left_out} m away left out"
    );
    // A still camera: the same blades and draws on a later frame.
    let (kept2, counts2, args2) = frame(&mut app);
    assert_eq!(
        counts2[..=MAX_FIELD_VIEWS as usize],
        counts[..=MAX_FIELD_VIEWS as usize]
    );
    let set = |k: &[u32]| {
        k[..placed as usize]
            .iter()
            .copied()
            .collect::<BTreeSet<u32>>()
    };
    assert_eq!(set(&kept2), set(&kept), "the same blades on a later frame");
    for &slot in of_slot.keys() {
        for level in 0..2u32 {
            let a = ((slot * SLOT_DRAWS + level) * 5) as usize;
            assert_eq!(
                args2[a..a + 5],
                args[a..a + 5],
                "the same draw of slot {slot}"
            );
        }
    }
    for _ in 0..=COUNTS_EVERY + 5 {
        app.update();
    }
    let stats = app.world().resource::<FieldStats>().clone();
    assert_eq!(
        stats.drawn_blades + stats.undrawn_blades,
        u64::from(counts[0])
    );
    assert_eq!(stats.drawn_blades, u64::from(placed), "{stats:?}");
    eprintln!(
        "{test}: {} asked for, room for 600: {placed} drawn in {} ranges, {unplaced} not; \
         the farthest chunk drawn {farthest_drawn:.2} m away, the nearest left out \
         {nearest_left_out:.2} m",
        counts[0],
        ranges.len()
    );
}

#[test]
fn write_keeps_within_the_room_place_gave_when_count_reserves_less() {
    let test = "field_cull::room::write_keeps_within_the_room_place_gave_when_count_reserves_less";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    // A test build of the cull: `count` reserves half of each chunk level's kept blades,
    // which `write` then finds twice as many of as it has room for.
    let (mut app, camera, field) = app(FieldPassSettings::default());
    app.sub_app_mut(RenderApp)
        .insert_resource(bevy_grass_wind::field::render_world::FieldCullUndercount);
    let (_, counts, args) = frame(&mut app);
    let drawn = app.world().resource::<FieldDrawn>().clone();
    let words = read_words(&mut app, std::slice::from_ref(&drawn.buffer)).remove(0);
    let per_view = drawn.instances_per_view as usize;
    let world = app.world_mut();
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    let spec = world.get::<GrassField>(field).expect("a field").clone();
    let slots = world.get::<FieldSlots>(field).expect("slots").clone();
    let per_chunk = layout.spec.blades_per_chunk();
    let of_slot = slots_in_use(&layout, &slots);
    let (eye, planes) = camera_planes(world, camera);
    // What the camera keeps of each chunk's level, by the CPU's rules.
    let cells: Vec<(u32, u32)> = of_slot.values().copied().collect();
    let cpu = oracle(&layout, &spec, &cells, eye, &planes, 0.0);
    let wanted = kept_by_level(&layout, &spec, &cpu, eye);
    // Each range is half what its chunk's level keeps, holds blades of that chunk alone,
    // each once; no range overlaps another; nothing is written outside them.
    let mut inside = vec![false; per_view];
    let mut ranges = 0;
    for (&slot, &cell) in &of_slot {
        for level in 0..2u32 {
            let a = ((slot * SLOT_DRAWS + level) * 5) as usize;
            let (count, first) = (args[a + 1] as usize, args[a + 4] as usize);
            let kept = wanted.get(&(cell, level)).copied().unwrap_or(0);
            assert_eq!(
                count as u32,
                kept / 2,
                "chunk {cell:?} level {level}: half its {kept}"
            );
            let mut seen = std::collections::BTreeSet::new();
            for k in first..first + count {
                assert!(!inside[k], "ranges overlap at {k}");
                inside[k] = true;
                let place = words[2 * k];
                assert_eq!(place / per_chunk, slot, "a blade of its chunk's range");
                assert!(seen.insert(place), "blade {place} written twice");
                assert_ne!(words[2 * k + 1], 0, "every place of the range is written");
            }
            ranges += usize::from(count > 0);
        }
    }
    let written_outside = (0..per_view)
        .filter(|&k| !inside[k] && (words[2 * k] != 0 || words[2 * k + 1] != 0))
        .count();
    assert_eq!(
        written_outside, 0,
        "no kept blade is written outside the ranges"
    );
    let placed = counts[MAX_FIELD_VIEWS as usize + 1] as usize;
    assert_eq!(inside.iter().filter(|&&i| i).count(), placed);
    assert!(
        ranges > 5 && placed > 500,
        "{ranges} ranges, {placed} placed"
    );
    eprintln!(
        "{test}: {placed} blades written into {ranges} ranges of half what the CPU keeps \
         ({} kept), none outside them",
        cpu.kept.len()
    );
}
