//! Sessions: a map saved and loaded answers the same, and a long walk keeps the map
//! bounded and leaves it empty once it ends.

use super::*;

#[test]
fn a_map_saved_and_loaded_answers_the_same_and_trails_recover_to_an_empty_map() {
    let mut app = app();
    let walker = app
        .world_mut()
        .spawn((GrassTrampler::default(), Transform::default()))
        .id();
    for n in 0..30 {
        place(&mut app, walker, n as f32 * 0.05, 0.0);
        tick(&mut app, f64::from(n) * STEP);
    }
    let probe = Vec3::new(0.7, 0.0, 0.15);
    let (saved, before) = {
        let map = app.world().resource::<TrampleMap>();
        (map.save(), map.trample_at(probe))
    };
    assert!(before.length() > 0.1);
    let settings = *app.world().resource::<TrampleSettings>();
    let mut map = app.world_mut().resource_mut::<TrampleMap>();
    map.clear();
    assert_eq!(map.trample_at(probe), Vec2::ZERO);
    map.load(&saved, &settings).expect("loads");
    assert_eq!(map.trample_at(probe), before);
    assert!(map.load(b"not a map", &settings).is_err());
    assert!(map.load(&saved[..saved.len() - 3], &settings).is_err());
    assert_eq!(map.trample_at(probe), before, "a failed load keeps the map");

    // The walker leaves; paused grass keeps its trail; then it recovers in T_r.
    app.world_mut().entity_mut(walker).despawn();
    let t = 29.0 * STEP;
    tick(&mut app, t);
    tick(&mut app, t);
    assert!(!app.world().resource::<TrampleMap>().is_empty());
    tick(&mut app, t + 3.0 + STEP);
    assert!(
        app.world().resource::<TrampleMap>().is_empty(),
        "recovered: no cell left"
    );
}

/// A walker for 10⁵ ticks: the map's cells stay bounded by what it walked over in T_r,
/// and the blades it passed stand again.
#[test]
fn a_long_walk_keeps_the_map_bounded() {
    let mut app = app();
    let walker = app
        .world_mut()
        .spawn((
            GrassTrampler {
                radius: 0.5,
                strength: 1.0,
            },
            Transform::default(),
        ))
        .id();
    let blade = app
        .world_mut()
        .spawn((Blade::new(0.8, 6), Transform::from_xyz(3.0, 0.0, 0.0)))
        .id();
    let mut most = 0;
    for n in 0..100_000u32 {
        // A circle of 3 m at 1.5 m/s.
        let a = n as f32 * (STEP as f32) * 0.5;
        place(&mut app, walker, 3.0 * a.cos(), 3.0 * a.sin());
        tick(&mut app, f64::from(n) * STEP);
        most = most.max(app.world().resource::<TrampleMap>().len());
    }
    // In T_r = 3 s it walks 4.5 m: a strip 4.5 m by 1 m is about 72 cells, and its
    // rounded ends add a few more.
    assert!(most < 200, "{most} cells at most");
    app.world_mut().entity_mut(walker).despawn();
    let end = 100_000.0 * STEP + 3.1;
    tick(&mut app, end);
    assert!(app.world().resource::<TrampleMap>().is_empty());
    let pose = app.world().get::<BladePose>(blade).expect("a pose");
    let tip = pose.tip().expect("a tip");
    assert!(
        (tip - Vec3::new(3.0, 0.8, 0.0)).length() < 1e-6,
        "stands straight again: {tip}"
    );
}
