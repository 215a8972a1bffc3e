//! What a field reports and asks for without a renderer: a wind the tables cannot hold,
//! said once, and the cull's counters, asked for once.

use super::*;

#[test]
fn a_field_the_wind_tables_cannot_hold_is_reported_once() {
    // Its warnings are counted: alone, so no other test's land among them.
    if !grass_wind_tests::in_own_process(
        "field::reports::a_field_the_wind_tables_cannot_hold_is_reported_once",
    ) {
        return;
    }
    let mut app = windless_app(3.0, ());
    let (warnings, _guard) = crate::bad_input::Warnings::capture(&mut app);
    // 1 mm/s waves over 80 m: 100,000 steps of 0.8 s, more than a table's 65,536.
    let wind = app
        .world_mut()
        .spawn(Wind::default().with_wave_speed(0.001))
        .id();
    app.world_mut().spawn(GrassField {
        spec: FieldSpec {
            half_size: Vec2::new(40.0, 1.0),
            density: 1.0,
            ..FieldSpec::default()
        },
        ..GrassField::default()
    });
    for _ in 0..10 {
        app.update();
    }
    let logged = warnings.logged();
    let held: Vec<_> = logged.iter().filter(|w| w.contains("wind table")).collect();
    assert_eq!(held.len(), 1, "{logged:?}");
    assert!(
        held[0].contains(&format!("Wind on {wind}")) && held[0].contains("65536"),
        "{}",
        held[0]
    );
    // Faster waves fit: nothing more is said.
    app.world_mut()
        .get_mut::<Wind>(wind)
        .expect("the wind")
        .wave_speed = 6.0;
    for _ in 0..3 {
        app.update();
    }
    assert_eq!(warnings.logged().len(), logged.len());
}

#[test]
fn without_a_renderer_the_cull_counters_are_asked_for_once() {
    use bevy::render::gpu_readback::Readback;
    let mut app = app(1.0);
    app.world_mut().spawn(small_field());
    for _ in 0..(3 * bevy_grass_wind::field::COUNTS_EVERY + 2) {
        app.update();
    }
    let world = app.world_mut();
    assert!(
        world
            .get_resource::<bevy_grass_wind::field::FieldDrawn>()
            .is_some(),
        "a field has its kept blades' buffer"
    );
    // No answer comes without a GPU: one readback waits, and no other is asked for.
    let waiting = world.query::<&Readback>().iter(world).count();
    assert_eq!(waiting, 1);
}
