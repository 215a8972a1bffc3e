//! Bad tramplers, cutters and settings: each reported once, nothing stamped, no NaN in
//! any pose.

use super::*;

/// Bad values: each reported once, with what it is and its limit; nothing stamped,
/// nothing panics, no NaN in any pose, and a bounded amount of work.
#[test]
fn bad_tramplers_and_settings_are_reported_once_and_do_nothing() {
    // Its warnings are counted: alone.
    if !in_own_process(
        "trample::refused::bad_tramplers_and_settings_are_reported_once_and_do_nothing",
    ) {
        return;
    }
    let mut app = app();
    let (warnings, _guard) = Warnings::capture(&mut app);
    app.world_mut().spawn(Wind::default());
    let blade = app
        .world_mut()
        .spawn((Blade::new(1.0, 5), Transform::from_xyz(0.1, 0.0, 0.1)))
        .id();
    let bad = [
        GrassTrampler {
            radius: f32::NAN,
            strength: 1.0,
        },
        GrassTrampler {
            radius: -1.0,
            strength: 1.0,
        },
        GrassTrampler {
            radius: 1e6,
            strength: 1.0,
        },
        GrassTrampler {
            radius: f32::INFINITY,
            strength: 1.0,
        },
        GrassTrampler {
            radius: 0.5,
            strength: f32::NAN,
        },
        GrassTrampler {
            radius: 0.5,
            strength: 2.0,
        },
        GrassTrampler {
            radius: 0.5,
            strength: 0.0,
        },
    ];
    for trampler in bad {
        app.world_mut().spawn((trampler, Transform::default()));
    }
    app.world_mut().spawn((
        GrassCutter {
            radius: 0.5,
            keep: 1.5,
        },
        Transform::default(),
    ));
    app.world_mut().spawn((
        GrassTrampler::default(),
        Transform::from_xyz(f32::NAN, 0.0, 0.0),
    ));
    for n in 0..5 {
        tick(&mut app, f64::from(n) * STEP);
    }
    assert!(
        app.world().resource::<TrampleMap>().is_empty(),
        "nothing stamped"
    );
    let logged = warnings.logged();
    let ours: Vec<_> = logged
        .iter()
        .filter(|w| w.contains("GrassTrampler") || w.contains("GrassCutter"))
        .collect();
    assert_eq!(ours.len(), 9, "one warning each: {ours:#?}");
    assert!(
        ours.iter()
            .any(|w| w.contains("radius = 1000000") && w.contains("(0, 64]")),
        "{ours:#?}"
    );
    assert!(
        ours.iter()
            .any(|w| w.contains("strength = 2") && w.contains("(0, 1]"))
    );
    assert!(
        ours.iter()
            .any(|w| w.contains("keep = 1.5") && w.contains("[0, 1)"))
    );
    assert!(ours.iter().any(|w| w.contains("not finite")));

    // Settings out of range are reported once and not taken.
    for bad in [
        TrampleSettings {
            cell_size: f32::NAN,
            ..default()
        },
        TrampleSettings {
            recovery: -1.0,
            ..default()
        },
        TrampleSettings {
            flatten: 2.0,
            ..default()
        },
        TrampleSettings {
            regrow: f32::INFINITY,
            ..default()
        },
    ] {
        app.insert_resource(bad);
        for n in 0..3 {
            tick(&mut app, f64::from(n) * STEP);
        }
    }
    let settings: Vec<_> = warnings
        .logged()
        .into_iter()
        .filter(|w| w.contains("TrampleSettings"))
        .collect();
    assert_eq!(settings.len(), 4, "{settings:#?}");
    assert!(settings.iter().all(|w| w.contains("kept")));

    // A teleport of 10 km in one tick: reported, and only where it arrived is stamped.
    app.insert_resource(TrampleSettings::default());
    let jumper = app
        .world_mut()
        .spawn((GrassTrampler::default(), Transform::default()))
        .id();
    tick(&mut app, 10.0);
    place(&mut app, jumper, 10_000.0, 0.0);
    tick(&mut app, 10.0 + STEP);
    let map = app.world().resource::<TrampleMap>();
    assert!(map.trample_at(Vec3::new(5_000.0, 0.0, 0.1)) == Vec2::ZERO);
    assert!(map.trample_at(Vec3::new(10_000.0, 0.0, 0.1)).length() > 0.1);
    assert!(map.len() < 100, "{} cells", map.len());
    assert_eq!(
        warnings
            .logged()
            .iter()
            .filter(|w| w.contains("in one tick"))
            .count(),
        1
    );
    let pose = app.world().get::<BladePose>(blade).expect("a pose");
    assert!(pose.joints().iter().all(|j| j.is_finite()));
}
