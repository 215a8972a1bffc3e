//! Trampling and cutting through the running plugin, held to MODEL.md's "Interaction"
//! section: its test vectors, random walks against the oracle crate's version of the
//! section (written from MODEL.md, not from the crates), determinism, bad input, and a
//! long session whose map returns to empty.

use bevy::prelude::*;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::trample::{GrassCutter, GrassTrampler, TrampleMap, TrampleSettings};

use crate::bad_input::Warnings;
use crate::common::*;

const STEP: f64 = 1.0 / 60.0;

/// A headless app on a manual clock at `t`.
fn app() -> App {
    let mut app = headless_app(STEP, GrassWindPlugin::default());
    app.insert_resource(GrassClock::Manual(0.0));
    app
}

/// Runs one tick at wind time `t`.
pub(crate) fn tick(app: &mut App, t: f64) {
    app.insert_resource(GrassClock::Manual(t));
    app.update();
}

/// Puts `entity` at (x, 0, z).
pub(crate) fn place(app: &mut App, entity: Entity, x: f32, z: f32) {
    app.world_mut()
        .entity_mut(entity)
        .insert(Transform::from_xyz(x, 0.0, z));
}

fn v3(v: Vec3) -> V3 {
    oracle_point(v)
}

/// MODEL.md's walk, ticked through the plugin: a trampler of radius 0.4 and strength 1
/// from (0, 0) to (2, 0) over 60 ticks of 1/60 s, and a blade at (1.0, 0.1) under the
/// steady wind (0.6, 0).
#[test]
fn model_md_walk_gives_its_vectors_and_its_blade() {
    let mut app = app();
    let walker = app
        .world_mut()
        .spawn((
            GrassTrampler {
                radius: 0.4,
                strength: 1.0,
            },
            Transform::default(),
        ))
        .id();
    app.world_mut().spawn(Wind::steady(0.6));
    let blade = app
        .world_mut()
        .spawn((Blade::new(1.0, 4), Transform::from_xyz(1.0, 0.0, 0.1)))
        .id();
    tick(&mut app, 0.0);
    for n in 1..=60 {
        place(&mut app, walker, n as f32 / 30.0, 0.0);
        tick(&mut app, f64::from(n) / 60.0);
    }
    let map = app.world().resource::<TrampleMap>();
    assert_eq!(map.time(), 1.0);
    let close = |got: Vec2, want: [f64; 2]| {
        assert!(
            (f64::from(got.x) - want[0]).abs() < 1e-6 && (f64::from(got.y) - want[1]).abs() < 1e-6,
            "a = {got}, MODEL.md {want:?}"
        );
    };
    close(map.trample_at(Vec3::new(1.0, 0.0, 0.1)), [0.0, 0.569882411]);
    close(map.trample_at(Vec3::new(1.0, 0.0, 0.3)), [0.0, 0.220996993]);

    let want = [
        [0.0, 0.0, 0.0],
        [0.023184116, 0.187411270, 0.163827693],
        [0.069305877, 0.371307552, 0.326784559],
        [0.137874911, 0.549387059, 0.488296097],
        [0.228162049, 0.719409852, 0.647796826],
    ];
    let pose = app.world().get::<BladePose>(blade).expect("a pose");
    assert_eq!(pose.time(), 1.0);
    let root = Vec3::new(1.0, 0.0, 0.1);
    for (got, want) in pose.joints().iter().zip(want) {
        let got = (*got - root).as_dvec3();
        let want = bevy::math::DVec3::from(want);
        assert!(
            (got - want).abs().max_element() < 2e-6,
            "joint {got} against {want}"
        );
    }
    // Gameplay's question gives the same pose.
    let asked = app.world().resource::<TrampleMap>().pose_at(
        app.world().resource::<WindFrame>(),
        &Blade::new(1.0, 4),
        &GlobalTransform::from(Transform::from_xyz(1.0, 0.0, 0.1)),
        1.0,
    );
    assert_eq!(asked.joints(), pose.joints(), "TrampleMap::pose_at");
    // Segments follow the joints: each starts at its joint, its +Y along the segment.
    for (i, segment) in pose.segments().iter().enumerate() {
        let along = (pose.joints()[i + 1] - pose.joints()[i]).normalize();
        assert!(
            (segment.rotation * Vec3::Y - along).length() < 1e-5,
            "segment {i}"
        );
    }

    // Later: the other vectors of MODEL.md, as the clock goes on with no more stamps.
    tick(&mut app, 2.5);
    let map = app.world().resource::<TrampleMap>();
    close(
        map.trample_at(Vec3::new(0.5, 0.0, -0.2)),
        [0.0, -0.086534021],
    );
    tick(&mut app, 4.5);
    let map = app.world().resource::<TrampleMap>();
    close(map.trample_at(Vec3::new(1.0, 0.0, 0.1)), [0.0, 0.0]);
}

/// Random tramplers and a cutter wander through a grid of blades under the seed's wind
/// with waves; every joint of every blade at every tick is held to the oracle.
#[test]
fn random_walks_pose_every_blade_as_the_oracle() {
    let mut rng = Rng(0x5eed_7a3b);
    for solver in [Solver::Fast, Solver::Reference] {
        let mut app = app();
        app.insert_resource(GrassWindSettings { solver });
        let wind = oracle::ModelWind {
            wave_speed: 4.0,
            direction: [1.0, 0.0, 0.5],
            ..oracle::ModelWind::default()
        };
        app.world_mut().spawn(
            Wind::default()
                .with_wave_speed(4.0)
                .with_direction(Vec3::new(1.0, 0.0, 0.5)),
        );
        let mut blades = Vec::new();
        for i in 0..24 {
            for k in 0..24 {
                let h = 0.3 + 0.7 * rng.unit() as f32;
                let n = 2 + (rng.unit() * 7.0) as u32;
                let root = Vec3::new(i as f32 * 0.13, 0.0, k as f32 * 0.13);
                let e = app
                    .world_mut()
                    .spawn((Blade::new(h, n), Transform::from_translation(root)))
                    .id();
                blades.push((e, h, n, root));
            }
        }
        let mut walkers: Vec<(Entity, Vec2, Vec2, f32, f32, bool)> = (0..4)
            .map(|w| {
                let start = Vec2::new(rng.unit() as f32 * 3.0, rng.unit() as f32 * 3.0);
                let velocity = Vec2::new(rng.unit() as f32 - 0.5, rng.unit() as f32 - 0.5);
                let radius = 0.2 + 0.4 * rng.unit() as f32;
                let amount = 0.3 + 0.7 * rng.unit() as f32;
                let cutter = w == 3;
                let e = if cutter {
                    app.world_mut().spawn((
                        GrassCutter {
                            radius,
                            keep: amount * 0.9,
                        },
                        Transform::from_xyz(start.x, 0.0, start.y),
                    ))
                } else {
                    app.world_mut().spawn((
                        GrassTrampler {
                            radius,
                            strength: amount,
                        },
                        Transform::from_xyz(start.x, 0.0, start.y),
                    ))
                }
                .id();
                (e, start, velocity * 3.0, radius, amount, cutter)
            })
            .collect();
        let mut model = oracle::TrampleOracle::new(0.25, 3.0, 30.0);
        let mut last: Vec<Option<Vec2>> = vec![None; walkers.len()];
        let mut worst = 0.0f32;
        let mut trampled_seen = 0;
        for step in 0..150 {
            let t = 10.0 + f64::from(step) * STEP;
            for (w, (e, at, velocity, radius, amount, cutter)) in walkers.iter_mut().enumerate() {
                if step > 0 {
                    *at += *velocity * STEP as f32;
                }
                let (e, at, radius, amount, cutter) = (*e, *at, *radius, *amount, *cutter);
                place(&mut app, e, at.x, at.y);
                // The oracle stamps from the same f32 positions the plugin reads.
                let from = last[w].unwrap_or(at);
                let (c0, c1) = (
                    [f64::from(from.x), f64::from(from.y)],
                    [f64::from(at.x), f64::from(at.y)],
                );
                if cutter {
                    model.cut(c0, c1, f64::from(radius), f64::from(amount * 0.9), t);
                } else {
                    model.stamp(c0, c1, f64::from(radius), f64::from(amount), t);
                }
                last[w] = Some(at);
            }
            tick(&mut app, t);
            for &(e, h, n, root) in &blades {
                let r = [f64::from(root.x), f64::from(root.z)];
                let a = model.trample(r, t);
                let share = model.height_share(r, t);
                if a != [0.0, 0.0] || share != 1.0 {
                    trampled_seen += 1;
                }
                let w = oracle::wind_sum(std::slice::from_ref(&wind), v3(root), t);
                let want = oracle::trampled_joints_3d(
                    v3(root),
                    [0.0, 1.0, 0.0],
                    f64::from(h),
                    n,
                    &|s| s,
                    1.0,
                    w,
                    [a[0], 0.0, a[1]],
                    share,
                    0.8,
                );
                let pose = app.world().get::<BladePose>(e).expect("a pose");
                assert_eq!(pose.joints().len(), want.len());
                for (got, want) in pose.joints().iter().zip(&want) {
                    let d = (*got - from_oracle(*want)).abs().max_element() / h;
                    worst = worst.max(d);
                    assert!(
                        d < 1e-4,
                        "{solver:?}, t = {t}: blade at {root} joint {got} against the oracle's {want:?} ({d} H)"
                    );
                }
            }
        }
        assert!(trampled_seen > 2_000, "{trampled_seen} trampled poses seen");
        println!("{solver:?}: worst joint {worst:e} H over {trampled_seen} trampled poses");
    }
}

/// The same paths give the same map, bit for bit, and the same poses, whatever the
/// order of spawning.
#[test]
fn the_same_paths_give_the_same_map_bits() {
    let run = |reverse: bool| {
        let mut app = app();
        let mut tramplers: Vec<(f32, f32)> = (0..6)
            .map(|i| (i as f32 * 0.37, 0.2 + 0.1 * i as f32))
            .collect();
        if reverse {
            tramplers.reverse();
        }
        let entities: Vec<(Entity, f32)> = tramplers
            .iter()
            .map(|&(z, r)| {
                let e = app
                    .world_mut()
                    .spawn((
                        GrassTrampler {
                            radius: r,
                            strength: 0.9,
                        },
                        Transform::from_xyz(0.0, 0.0, z),
                    ))
                    .id();
                (e, z)
            })
            .collect();
        for n in 0..90 {
            for &(e, z) in &entities {
                // Crossing paths, so footprints meet in the same cells.
                place(
                    &mut app,
                    e,
                    n as f32 * 0.03,
                    z + (n as f32 * 0.1).sin() * 0.8,
                );
            }
            tick(&mut app, f64::from(n) * STEP);
        }
        app.world().resource::<TrampleMap>().save()
    };
    let a = run(false);
    assert!(a.len() > 1_000, "{} bytes saved", a.len());
    assert_eq!(a, run(true));
}

/// The same paths give the same map bits and the same poses with one thread or four:
/// each run is a process of its own (the compute pool is one per process), and prints
/// a digest of the saved map and of every joint's bits.
#[test]
fn the_same_paths_give_the_same_map_and_poses_on_one_thread_or_four() {
    const NAME: &str = "trample::the_same_paths_give_the_same_map_and_poses_on_one_thread_or_four";
    if !grass_wind_tests::alone_here(NAME) {
        let digest = |threads: usize| {
            let text = grass_wind_tests::run_alone_on(NAME, threads);
            // The pool really had that many threads.
            assert!(
                text.contains(&format!("pool of {threads} threads")),
                "the run meant for {threads} threads said:\n{text}"
            );
            // The harness may print the test's name on the same line.
            text.lines()
                .find_map(|l| l.find("digest ").map(|at| l[at..].to_owned()))
                .unwrap_or_else(|| panic!("no digest on {threads} threads:\n{text}"))
        };
        let (one, four) = (digest(1), digest(4));
        println!("1 thread: {one}; 4 threads: {four}");
        assert_eq!(one, four);
        return;
    }
    let mut app = app();
    println!(
        "pool of {} threads",
        bevy::tasks::ComputeTaskPool::get().thread_num()
    );
    // 2,500 blades: past the threshold where poses are computed in parallel.
    let blades: Vec<Entity> = (0..2_500)
        .map(|n| {
            let at = Vec3::new((n % 50) as f32 * 0.08, 0.0, (n / 50) as f32 * 0.08);
            app.world_mut()
                .spawn((Blade::new(0.6, 5), Transform::from_translation(at)))
                .id()
        })
        .collect();
    app.world_mut().spawn(Wind::default());
    let walkers: Vec<Entity> = (0..5)
        .map(|i| {
            app.world_mut()
                .spawn((
                    GrassTrampler {
                        radius: 0.3 + 0.05 * i as f32,
                        strength: 0.9,
                    },
                    Transform::default(),
                ))
                .id()
        })
        .collect();
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            hash = (hash ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    };
    for n in 0..120 {
        for (i, &e) in walkers.iter().enumerate() {
            let s = n as f32 * 0.03;
            place(
                &mut app,
                e,
                s + i as f32 * 0.4,
                2.0 + (s * 2.0 + i as f32).sin() * 1.5,
            );
        }
        tick(&mut app, f64::from(n) * STEP);
        for &b in &blades {
            let pose = app.world().get::<BladePose>(b).expect("a pose");
            for j in pose.joints() {
                eat(&j.x.to_bits().to_le_bytes());
                eat(&j.y.to_bits().to_le_bytes());
                eat(&j.z.to_bits().to_le_bytes());
            }
        }
    }
    let map = app.world().resource::<TrampleMap>();
    assert!(map.len() > 100, "{} cells", map.len());
    eat(&map.save());
    println!("digest {hash:016x} over {} cells", map.len());
}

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

/// Bad values: each reported once, with what it is and its limit; nothing stamped,
/// nothing panics, no NaN in any pose, and a bounded amount of work.
#[test]
fn bad_tramplers_and_settings_are_reported_once_and_do_nothing() {
    // Its warnings are counted: alone.
    if !in_own_process("trample::bad_tramplers_and_settings_are_reported_once_and_do_nothing") {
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
