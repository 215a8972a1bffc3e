//! The trample map under hostile but accepted inputs, through the running plugin: the
//! budget of a tick's work and of the map's memory at the worst accepted values (cells
//! counted, not time), a trampler taken off and put back, saved maps on other clocks and
//! under other settings, crafted saves, and recovery times too short for a GPU.

use bevy::prelude::*;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::trample::{
    GrassCutter, GrassTrampler, TrampleLoadError, TrampleMap, TrampleSettings,
};
use grass_wind::trample::{MAX_MAP_CELLS, MAX_RADIUS, MAX_STAMP_CELLS, MAX_SWEEP};

use crate::bad_input::Warnings;
use crate::common::*;
use crate::trample::{place, tick};

const STEP: f64 = 1.0 / 60.0;

/// A headless app on a manual clock at `t`, with `settings`.
fn app_at(t: f64, settings: TrampleSettings) -> App {
    let mut app = headless_app(STEP, GrassWindPlugin::default());
    app.insert_resource(GrassClock::Manual(t));
    app.insert_resource(settings);
    app
}

/// A walk of 30 ticks along X from the origin, ending at `t_end`; the map it left.
fn walked(t_end: f64, settings: TrampleSettings) -> App {
    let mut app = app_at(t_end - 30.0 * STEP, settings);
    let walker = app
        .world_mut()
        .spawn((GrassTrampler::default(), Transform::default()))
        .id();
    for n in 0..=30 {
        place(&mut app, walker, n as f32 * 0.05, 0.0);
        tick(&mut app, t_end - f64::from(30 - n) * STEP);
    }
    app.world_mut().entity_mut(walker).despawn();
    app
}

/// Cells of 0.01 m, a trampler and a cutter of 64 m standing still, and one of 5 m
/// sweeping 256 m a tick: every tick looks at no more than the budget's cells, the map
/// holds no more than its limit, and each is said once, naming the value and the limit.
#[test]
fn the_worst_accepted_values_stay_within_the_budget_and_are_said_once() {
    if !in_own_process(
        "trample_hold::the_worst_accepted_values_stay_within_the_budget_and_are_said_once",
    ) {
        return;
    }
    let fine = TrampleSettings {
        cell_size: 0.01,
        ..default()
    };
    let mut app = app_at(0.0, fine);
    let (warnings, _guard) = Warnings::capture(&mut app);
    app.world_mut().spawn((
        GrassTrampler {
            radius: MAX_RADIUS,
            strength: 1.0,
        },
        GrassCutter {
            radius: MAX_RADIUS,
            keep: 0.2,
        },
        Transform::default(),
    ));
    let sweeper = app
        .world_mut()
        .spawn((
            GrassTrampler {
                radius: 5.0,
                strength: 1.0,
            },
            Transform::from_xyz(1_000.0, 0.0, 0.0),
        ))
        .id();
    for n in 0..6 {
        // Back and forth by exactly MAX_SWEEP.
        let x = 1_000.0 + if n % 2 == 0 { 0.0 } else { MAX_SWEEP };
        place(&mut app, sweeper, x, 0.0);
        tick(&mut app, f64::from(n) * STEP);
        let held = app.world().resource::<TrampleMap>().len();
        assert!(held <= MAX_MAP_CELLS, "{held} cells held");
    }
    let map = app.world().resource::<TrampleMap>();
    // The 64 m discs stamped nothing; the sweeper only the disc where each move ended
    // (a disc of 5 m is under 1e6 cells of 0.01 m).
    assert!(
        !map.is_empty() && map.len() < 2 * 1_000_000,
        "{} cells",
        map.len()
    );
    assert_eq!(map.trample_at(Vec3::new(0.3, 0.0, 0.0)), Vec2::ZERO);
    assert_eq!(map.height_share_at(Vec3::new(0.3, 0.0, 0.0)), 1.0);
    assert_eq!(
        map.trample_at(Vec3::new(1_128.0, 0.0, 0.0)),
        Vec2::ZERO,
        "no sweep between the ends"
    );
    let logged = warnings.logged();
    let budget: Vec<_> = logged
        .iter()
        .filter(|w| w.contains(&MAX_STAMP_CELLS.to_string()))
        .collect();
    assert_eq!(budget.len(), 3, "one warning each: {budget:#?}");
    assert!(
        budget
            .iter()
            .filter(|w| w.contains("radius 64 m") && w.contains("stamps nothing"))
            .count()
            == 2,
        "{budget:#?}"
    );
    assert!(
        budget
            .iter()
            .any(|w| w.contains("sweep of 256 m") && w.contains("only where it arrived")),
        "{budget:#?}"
    );
}

/// A trampler taken off and put back 100 m away (what `avian` suggests for a body in the
/// air) stamps where it lands, and no line from where it left.
#[test]
fn a_trampler_taken_off_and_put_back_stamps_no_line_between() {
    for cutter in [false, true] {
        let mut app = app_at(0.0, TrampleSettings::default());
        let walker = app.world_mut().spawn(Transform::default()).id();
        let put = |app: &mut App| {
            let mut entity = app.world_mut().entity_mut(walker);
            if cutter {
                entity.insert(GrassCutter::default());
            } else {
                entity.insert(GrassTrampler::default());
            }
        };
        put(&mut app);
        tick(&mut app, 0.0);
        if cutter {
            app.world_mut().entity_mut(walker).remove::<GrassCutter>();
        } else {
            app.world_mut().entity_mut(walker).remove::<GrassTrampler>();
        }
        place(&mut app, walker, 100.0, 0.0);
        tick(&mut app, STEP);
        put(&mut app);
        tick(&mut app, 2.0 * STEP);
        let map = app.world().resource::<TrampleMap>();
        let middle = Vec3::new(50.0, 0.0, 0.1);
        assert_eq!(map.trample_at(middle), Vec2::ZERO, "cutter {cutter}");
        assert_eq!(map.height_share_at(middle), 1.0, "cutter {cutter}");
        let landed = Vec3::new(100.2, 0.0, 0.1);
        if cutter {
            assert!(map.height_share_at(landed) < 0.5);
        } else {
            assert!(map.trample_at(landed).length() > 0.1);
        }
    }
}

/// A trail saved at t = 10 and loaded on a clock at 10⁶ (later) or at 2 (earlier) has
/// the age it had when saved, at once and as the clock goes on, and recovers on time.
#[test]
fn a_saved_trail_keeps_its_age_on_an_earlier_or_a_later_clock() {
    let saver = walked(10.0, TrampleSettings::default());
    let probe = Vec3::new(0.7, 0.0, 0.15);
    let map = saver.world().resource::<TrampleMap>();
    let (saved, at_save) = (map.save(), map.trample_at(probe));
    assert!(at_save.length() > 0.1);
    let mut later_there = saver;
    tick(&mut later_there, 11.0);
    let a_second_on = later_there
        .world()
        .resource::<TrampleMap>()
        .trample_at(probe);
    assert!(a_second_on.length() < at_save.length());
    for clock in [1e6, 2.0] {
        let mut app = app_at(clock, TrampleSettings::default());
        tick(&mut app, clock);
        let settings = *app.world().resource::<TrampleSettings>();
        let mut map = app.world_mut().resource_mut::<TrampleMap>();
        map.load(&saved, &settings).expect("loads");
        let close = |a: Vec2, b: Vec2| (a - b).length() < 1e-6;
        assert!(
            close(map.trample_at(probe), at_save),
            "clock {clock}: at load"
        );
        tick(&mut app, clock + 1.0);
        let map = app.world().resource::<TrampleMap>();
        assert!(
            close(map.trample_at(probe), a_second_on),
            "clock {clock}: a second on, {} against {a_second_on}",
            map.trample_at(probe)
        );
        tick(&mut app, clock + 3.1);
        assert!(
            app.world().resource::<TrampleMap>().is_empty(),
            "clock {clock}"
        );
    }
}

/// A map loaded in `Startup` (before the first tick) under settings with cells of 0.5 m
/// loads, is kept on the first tick, and has its age then; one saved with cells of
/// 0.25 m is refused, naming both sizes.
#[test]
fn a_map_loads_in_startup_under_its_settings_cell_size() {
    let half = TrampleSettings {
        cell_size: 0.5,
        ..default()
    };
    let saver = walked(5.0, half);
    let probe = Vec3::new(0.7, 0.0, 0.3);
    let map = saver.world().resource::<TrampleMap>();
    let (saved, at_save) = (map.save(), map.trample_at(probe));
    assert!(at_save.length() > 0.05, "{at_save}");
    let quarter = walked(5.0, TrampleSettings::default())
        .world()
        .resource::<TrampleMap>()
        .save();

    let mut app = app_at(500.0, half);
    let loads = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let (out, bytes, wrong) = (loads.clone(), saved.clone(), quarter.clone());
    app.add_systems(
        Startup,
        move |mut map: ResMut<TrampleMap>, settings: Res<TrampleSettings>| {
            let mut out = out.lock().expect("loads");
            out.push(map.load(&wrong, &settings));
            out.push(map.load(&bytes, &settings));
        },
    );
    app.update();
    let loads = loads.lock().expect("loads").clone();
    assert_eq!(
        loads[0],
        Err(TrampleLoadError::CellSize {
            saved: 0.25,
            current: 0.5
        })
    );
    assert_eq!(loads[1], Ok(()));
    let map = app.world().resource::<TrampleMap>();
    assert!(!map.is_empty(), "kept on the first tick");
    assert!(
        (map.trample_at(probe) - at_save).length() < 1e-6,
        "{} against {at_save}",
        map.trample_at(probe)
    );
}

/// The bytes of a saved map with cell `n`'s value at `offset` (bytes into the cell)
/// replaced by `value`.
fn with_cell_value(saved: &[u8], n: usize, offset: usize, value: &[u8]) -> Vec<u8> {
    let mut bytes = saved.to_vec();
    let at = 24 + n * 44 + offset;
    bytes[at..at + value.len()].copy_from_slice(value);
    bytes
}

/// Crafted saves are refused whole, each naming what is wrong, and the map is left as it
/// was; a map of the first version (absolute times) is still read.
#[test]
fn crafted_saves_are_refused_whole_and_the_first_version_is_read() {
    let mut app = walked(10.0, TrampleSettings::default());
    let settings = TrampleSettings::default();
    let probe = Vec3::new(0.7, 0.0, 0.15);
    let map = app.world().resource::<TrampleMap>();
    let (saved, before) = (map.save(), map.trample_at(probe));
    let count = map.len();
    let mut map = app.world_mut().resource_mut::<TrampleMap>();
    let bad: Vec<(&str, Vec<u8>)> = vec![
        (
            "direction",
            with_cell_value(&saved, 3, 16, &0.5f32.to_le_bytes()),
        ),
        (
            "stamp time",
            with_cell_value(&saved, 5, 24, &f64::NAN.to_le_bytes()),
        ),
        (
            "stamp time",
            with_cell_value(&saved, 0, 24, &10.5f64.to_le_bytes()),
        ),
        (
            "depth",
            with_cell_value(&saved, 1, 8, &1.5f64.to_le_bytes()),
        ),
        // Cell 2 at cell 1's place: out of order.
        (
            "place",
            with_cell_value(&saved, 2, 0, &saved[24 + 44..24 + 52]),
        ),
        ("after its cells", [saved.clone(), vec![0]].concat()),
        ("cut short", saved[..saved.len() - 3].to_vec()),
        ("not a saved", b"GWTRAMP9 and more bytes".to_vec()),
        (
            "more than",
            [&saved[..12], &u32::MAX.to_le_bytes(), &saved[16..]].concat(),
        ),
    ];
    for (what, bytes) in bad {
        let error = map.load(&bytes, &settings).expect_err(what);
        assert!(error.to_string().contains(what), "{what}: {error}");
        assert_eq!(map.trample_at(probe), before, "{what}: the map as it was");
        assert_eq!(map.len(), count, "{what}");
    }
    // A map of the first version: GWTRAMP1, no save time, its times absolute.
    let mut first = b"GWTRAMP1".to_vec();
    first.extend_from_slice(&saved[8..16]);
    first.extend_from_slice(&saved[24..]);
    map.clear();
    map.load(&first, &settings)
        .expect("the first version loads");
    assert_eq!(map.len(), count);
    assert!((map.trample_at(probe) - before).length() < 1e-6);
}

/// Recovery and regrowth shorter than a millisecond (a subnormal among them, which a GPU
/// flushes to zero and then divides by) are refused, and the settings in use kept.
#[test]
fn recovery_and_regrowth_under_a_millisecond_are_refused() {
    for bad in [
        TrampleSettings {
            recovery: 1e-4,
            ..default()
        },
        TrampleSettings {
            regrow: 1e-40,
            ..default()
        },
    ] {
        let error = bad.params().expect_err("refused");
        assert!(error.to_string().contains("at least 0.001"), "{error}");
        let mut app = app_at(0.0, bad);
        app.world_mut()
            .spawn((GrassTrampler::default(), Transform::default()));
        tick(&mut app, 0.0);
        tick(&mut app, 0.5);
        let map = app.world().resource::<TrampleMap>();
        assert_eq!(map.cells().params().recovery, 3.0, "the defaults kept");
        assert_eq!(map.cells().params().regrow, 30.0, "the defaults kept");
        assert!(!map.is_empty(), "still tramples under the kept settings");
    }
}
