//! A view's room: the blades past it are left out and counted, the rest drawn.

use super::*;

#[test]
fn blades_past_a_views_room_are_left_out_counted_and_the_rest_drawn() {
    let test = "field_cull::room::blades_past_a_views_room_are_left_out_counted_and_the_rest_drawn";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    // The camera keeps some 1,850 blades (the test above): room for 600.
    let (mut app, _, field) = app(FieldPassSettings {
        instances_per_view: 600,
        ..default()
    });
    let (kept, counts) = kept_and_counts(&mut app);
    let unplaced = counts[MAX_FIELD_VIEWS as usize];
    assert!(counts[0] > 600, "asked for {}", counts[0]);
    assert!(
        unplaced > 0 && unplaced <= counts[0],
        "{unplaced} unplaced of {}",
        counts[0]
    );
    // The chunks that fitted took the room from its start, in turn; the first that did
    // not fit, and each after it, drew nothing (and wrote nothing).
    let placed = counts[0] - unplaced;
    assert!(placed <= 600);
    let world = app.world();
    let layout = world.get::<FieldLayout>(field).expect("built");
    let slots = world.get::<FieldSlots>(field).expect("slots");
    let per_chunk = layout.spec.blades_per_chunk();
    let (cx, cz) = layout.spec.grid();
    let in_use: Vec<u32> = (0..cz)
        .flat_map(|z| (0..cx).map(move |x| (x, z)))
        .filter_map(|cell| slots.slot(cell))
        .collect();
    let mut seen = BTreeSet::new();
    for &k in &kept[..placed as usize] {
        assert!(
            in_use.contains(&(k / per_chunk)),
            "a kept blade of a slot in use: {k}"
        );
        assert!(seen.insert(k), "each placed blade once");
    }
    for _ in 0..=COUNTS_EVERY + 5 {
        app.update();
    }
    // Which chunks fit depends on the order the GPU reaches them in, which may differ
    // from frame to frame; how many blades were asked for does not.
    let stats = app.world().resource::<FieldStats>().clone();
    assert_eq!(
        stats.drawn_blades + stats.undrawn_blades,
        u64::from(counts[0])
    );
    assert!(
        stats.drawn_blades <= 600 && stats.undrawn_blades > 0,
        "{stats:?}"
    );
    eprintln!(
        "{test}: {} asked for, room for 600: {placed} drawn, {unplaced} not",
        counts[0]
    );
}
