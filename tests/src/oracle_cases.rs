//! CPU blades in a headless app held to the oracle crate (docs/model.md's formulas in f64,
//! written apart from the crates) in the cases the other tests leave out: a steady part
//! whose sum with the gusts crosses ±1 under a strength below 1, stiffness below 1 with
//! a curve that reaches the angle clamp, falloffs at a quarter and three quarters of
//! their band, box regions, the size of a radial wind's push, and tilted blades under
//! waves and local winds. Both solvers.

use crate::common::{headless_app, influence_curve, oracle};
use bevy::prelude::*;
use bevy_grass_wind::prelude::*;

/// A wind of the test, as the plugin's component at a place and as the oracle's.
struct TestWind {
    wind: Wind,
    at: Vec3,
    model: oracle::ModelWind,
}

/// A blade of the test: the plugin's, its transform, and its influence curve in f64.
struct TestBlade {
    blade: Blade,
    transform: Transform,
    influence: Box<dyn Fn(f64) -> f64>,
}

use crate::common::oracle_point as v;

fn blade(h: f32, n: u32, influence: Influence, k: f32, transform: Transform) -> TestBlade {
    TestBlade {
        blade: Blade::new(h, n).with_influence(influence).with_stiffness(k),
        transform,
        influence: influence_curve(influence),
    }
}

/// The most any joint of a blade of height 1 or so may be off: the fast solver's bound
/// and f32 positions.
const TOLERANCE: f32 = 3e-5;

/// Poses `blades` under `winds` at each of `times` with each solver, and holds every
/// joint to the oracle. Returns, for each time, each blade's wind vector as the oracle
/// has it, for a test's own checks of the cases it means to reach.
fn hold_to_oracle(winds: &[TestWind], blades: &[TestBlade], times: &[f64]) -> Vec<Vec<oracle::V3>> {
    let models: Vec<oracle::ModelWind> = winds.iter().map(|w| w.model.clone()).collect();
    let mut felt = Vec::new();
    for solver in [Solver::Fast, Solver::Reference] {
        let mut app = headless_app(1.0 / 60.0, GrassWindPlugin::default());
        app.insert_resource(GrassWindSettings { solver });
        for w in winds {
            app.world_mut()
                .spawn((w.wind.clone(), Transform::from_translation(w.at)));
        }
        let entities: Vec<Entity> = blades
            .iter()
            .map(|b| app.world_mut().spawn((b.blade.clone(), b.transform)).id())
            .collect();
        felt.clear();
        for &t in times {
            app.insert_resource(GrassClock::Manual(t));
            app.update();
            let frame = app.world().resource::<WindFrame>();
            let mut at_t = Vec::new();
            for (b, &e) in blades.iter().zip(&entities) {
                let root = b.transform.translation;
                let up = b.transform.rotation * Vec3::Y;
                let w = oracle::wind_sum(&models, v(root), t);
                at_t.push(w);
                // The wind the plugin says the blade feels is the model's.
                let asked = frame.wind_at(root, t);
                let want_w = Vec3::new(w[0] as f32, w[1] as f32, w[2] as f32);
                assert!(
                    (asked - want_w).length() <= 2e-6,
                    "{solver:?}, t = {t}: wind at {root}: {asked}, model {want_w}"
                );
                let want = oracle::joints_3d(
                    v(root),
                    v(up),
                    f64::from(b.blade.height),
                    b.blade.segments,
                    &*b.influence,
                    f64::from(b.blade.stiffness),
                    w,
                );
                let pose = app.world().get::<BladePose>(e).expect("posed");
                assert_eq!(pose.joints().len(), want.len());
                for (i, (got, want)) in pose.joints().iter().zip(&want).enumerate() {
                    let want = Vec3::new(want[0] as f32, want[1] as f32, want[2] as f32);
                    assert!(
                        (*got - want).length() <= TOLERANCE * b.blade.height,
                        "{solver:?}, t = {t}, {:?} at {root} up {up}, joint {i}: {got}, model {want}",
                        b.blade
                    );
                }
            }
            felt.push(at_t);
        }
    }
    felt
}

fn times(from: f64, to: f64, count: usize) -> Vec<f64> {
    (0..count)
        .map(|i| from + (to - from) * i as f64 / (count - 1) as f64)
        .collect()
}

#[test]
fn a_steady_part_and_gusts_crossing_one_are_clamped_then_scaled() {
    for mean in [0.6, -0.6] {
        let winds = [TestWind {
            wind: Wind::default().with_mean(mean).with_strength(0.7),
            at: Vec3::ZERO,
            model: oracle::ModelWind {
                mean,
                strength: 0.7,
                ..oracle::ModelWind::default()
            },
        }];
        let blades = [blade(1.0, 8, Influence::Linear, 1.0, Transform::default())];
        let ts = times(0.0, 12.0, 121);
        hold_to_oracle(&winds, &blades, &ts);
        // The case is reached: m + ω beyond ±1 at some ticks, inside at others.
        let sums: Vec<f64> = ts.iter().map(|&t| mean + oracle::omega(t)).collect();
        assert!(
            sums.iter().any(|s| s.abs() > 1.0),
            "m = {mean}: never past ±1"
        );
        assert!(
            sums.iter().any(|s| s.abs() < 0.9),
            "m = {mean}: always past ±1"
        );
    }
}

#[test]
fn a_soft_blade_with_power_plus_linear_reaches_the_angle_clamp() {
    // k = 0.8 and S^2 + S = 2 at the tip: α would be 0.8 · π/2 · 2 · b, past π/2 once
    // b > 0.625, which a steady 0.9 is.
    let winds = [TestWind {
        wind: Wind::steady(0.9),
        at: Vec3::ZERO,
        model: oracle::ModelWind {
            mean: 0.9,
            layers: vec![],
            ..oracle::ModelWind::default()
        },
    }];
    let blades = [
        blade(
            1.0,
            6,
            Influence::PowerPlusLinear(2.0),
            0.8,
            Transform::default(),
        ),
        blade(
            0.7,
            11,
            Influence::PowerPlusLinear(1.5),
            0.5,
            Transform::from_xyz(1.0, 0.0, 0.0),
        ),
    ];
    hold_to_oracle(&winds, &blades, &[0.0, 3.7]);
    // The tip's segment is horizontal: clamped at π/2.
    let pose = {
        let mut app = headless_app(1.0 / 60.0, GrassWindPlugin::default());
        app.world_mut().spawn(Wind::steady(0.9));
        let e = app
            .world_mut()
            .spawn((blades[0].blade.clone(), Transform::default()))
            .id();
        app.update();
        app.world().get::<BladePose>(e).expect("posed").clone()
    };
    let j = pose.joints();
    let last = j[j.len() - 1] - j[j.len() - 2];
    assert!(last.y.abs() < 1e-5, "the tip's segment is flat: {last}");
}

#[test]
fn a_falloff_is_linear_across_its_band_in_spheres_and_boxes() {
    // A sphere of radius 4 with a band of 2 at the origin, and a box far from it.
    let fan = Vec3::new(30.0, 0.0, 0.0);
    let winds = [
        TestWind {
            wind: Wind::steady(1.0).with_region(WindRegion::sphere(4.0, 2.0)),
            at: Vec3::ZERO,
            model: oracle::ModelWind {
                mean: 1.0,
                layers: vec![],
                region: Some(oracle::ModelRegion {
                    shape: oracle::ModelShape::Sphere(4.0),
                    falloff: 2.0,
                    radial: false,
                }),
                ..oracle::ModelWind::default()
            },
        },
        TestWind {
            wind: Wind::steady(0.8)
                .with_direction(Vec3::new(0.0, 0.0, -1.0))
                .with_region(WindRegion::cuboid(Vec3::new(6.0, 4.0, 10.0), 1.0)),
            at: fan,
            model: oracle::ModelWind {
                direction: [0.0, 0.0, -1.0],
                mean: 0.8,
                layers: vec![],
                origin: v(fan),
                region: Some(oracle::ModelRegion {
                    shape: oracle::ModelShape::Box([3.0, 2.0, 5.0]),
                    falloff: 1.0,
                    radial: false,
                }),
                ..oracle::ModelWind::default()
            },
        },
    ];
    // Depths 0.5 and 1.5 into the sphere's band of 2 (a quarter, three quarters), the
    // middle, past the band, outside; into the box's band along X, along Z, in a
    // corner, deep inside, and outside along each axis.
    let places = [
        (Vec3::new(3.5, 0.0, 0.0), 0.25),
        (Vec3::new(0.0, 0.0, -2.5), 0.75),
        (Vec3::new(-3.0, 0.0, 0.0), 0.5),
        (Vec3::new(1.0, 0.0, 1.0), 1.0),
        (Vec3::new(4.5, 0.0, 0.0), 0.0),
        (fan + Vec3::new(2.75, 0.0, 0.0), 0.25),
        (fan + Vec3::new(0.0, 0.0, -4.25), 0.75),
        (fan + Vec3::new(2.5, 0.0, 4.75), 0.25),
        (fan + Vec3::new(0.5, 0.0, 1.0), 1.0),
        (fan + Vec3::new(3.2, 0.0, 0.0), 0.0),
        (fan + Vec3::new(0.0, 0.0, 5.1), 0.0),
        (fan + Vec3::new(0.0, 2.1, 0.0), 0.0),
    ];
    let blades: Vec<TestBlade> = places
        .iter()
        .map(|(p, _)| {
            blade(
                1.0,
                5,
                Influence::Linear,
                1.0,
                Transform::from_translation(*p),
            )
        })
        .collect();
    let felt = hold_to_oracle(&winds, &blades, &[0.0]);
    // The weights are the band's linear ramp (where a smooth one would give 0.156 and
    // 0.844), the box's fan blowing at 0.8.
    for (i, (p, weight)) in places.iter().enumerate() {
        let strength = if i < 5 { 1.0 } else { 0.8 };
        let got = felt[0][i];
        let length = (got[0] * got[0] + got[2] * got[2]).sqrt();
        assert!(
            (length - strength * weight).abs() < 1e-9,
            "at {p}: the wind is {length}, want {}",
            strength * weight
        );
    }
}

#[test]
fn a_radial_wind_pushes_away_from_its_center_by_its_value() {
    let center = Vec3::new(2.0, 0.0, -1.0);
    let winds = [TestWind {
        wind: Wind::steady(0.9)
            .with_strength(0.5)
            .with_region(WindRegion::sphere(6.0, 2.0).with_radial(true)),
        at: center,
        model: oracle::ModelWind {
            mean: 0.9,
            strength: 0.5,
            layers: vec![],
            origin: v(center),
            region: Some(oracle::ModelRegion {
                shape: oracle::ModelShape::Sphere(6.0),
                falloff: 2.0,
                radial: true,
            }),
            ..oracle::ModelWind::default()
        },
    }];
    let offsets = [
        Vec3::new(2.0, 0.0, 1.0),
        Vec3::new(-1.0, 0.0, -3.0),
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::new(0.0, 0.0, 0.0),
    ];
    let blades: Vec<TestBlade> = offsets
        .iter()
        .map(|o| {
            blade(
                0.8,
                6,
                Influence::Power(1.5),
                1.0,
                Transform::from_translation(center + *o),
            )
        })
        .collect();
    let felt = hold_to_oracle(&winds, &blades, &[0.0, 10.0]);
    let app_frame = {
        let mut app = headless_app(1.0 / 60.0, GrassWindPlugin::default());
        app.world_mut()
            .spawn((winds[0].wind.clone(), Transform::from_translation(center)));
        app.update();
        app.world().resource::<WindFrame>().clone()
    };
    for (i, o) in offsets.iter().enumerate() {
        // s · m · weight, away from the center: 0.45 well inside, 0.45 · 0.5 at depth 1.
        let weight = ((6.0 - o.length()) / 2.0).min(1.0);
        let want = if o.length() > 0.0 {
            o.normalize() * 0.45 * weight
        } else {
            Vec3::ZERO
        };
        let got = app_frame.wind_at(center + *o, 0.0);
        assert!(
            (got - want).length() < 1e-6,
            "offset {o}: {got}, want {want}"
        );
        let model = felt[0][i];
        assert!((Vec3::new(model[0] as f32, 0.0, model[2] as f32) - want).length() < 1e-6);
    }
}

#[test]
fn tilted_blades_under_waves_and_local_winds_are_the_model() {
    let walker = Vec3::new(1.0, 0.0, 2.0);
    let winds = [
        TestWind {
            wind: Wind::default()
                .with_direction(Vec3::new(0.3, 0.0, -1.0))
                .with_wave_speed(4.0)
                .with_strength(0.9),
            at: Vec3::ZERO,
            model: oracle::ModelWind {
                direction: [0.3, 0.0, -1.0],
                wave_speed: 4.0,
                strength: 0.9,
                ..oracle::ModelWind::default()
            },
        },
        TestWind {
            wind: Wind::default()
                .with_mean(0.4)
                .with_wave_speed(2.0)
                .with_region(WindRegion::sphere(5.0, 1.5).with_radial(true)),
            at: walker,
            model: oracle::ModelWind {
                mean: 0.4,
                wave_speed: 2.0,
                origin: v(walker),
                region: Some(oracle::ModelRegion {
                    shape: oracle::ModelShape::Sphere(5.0),
                    falloff: 1.5,
                    radial: true,
                }),
                ..oracle::ModelWind::default()
            },
        },
    ];
    let mut rng = oracle::Rng(77);
    let curves = [
        Influence::Linear,
        Influence::Power(2.5),
        Influence::PowerPlusLinear(1.2),
    ];
    let blades: Vec<TestBlade> = (0..60)
        .map(|i| {
            let root = Vec3::new(
                rng.range(-8.0, 8.0) as f32,
                rng.range(-1.0, 1.0) as f32,
                rng.range(-8.0, 8.0) as f32,
            );
            let tilt = Quat::from_rotation_y(rng.range(0.0, 6.3) as f32)
                * Quat::from_rotation_x(rng.range(-0.6, 0.6) as f32);
            blade(
                rng.range(0.3, 1.5) as f32,
                1 + (i % 12),
                curves[i as usize % 3],
                rng.range(0.2, 1.0) as f32,
                Transform::from_translation(root).with_rotation(tilt),
            )
        })
        .collect();
    let felt = hold_to_oracle(&winds, &blades, &[0.0, 1.25, 86_400.5, 1e7]);
    // The blades feel different winds: the waves and the walker reach them.
    let lengths: Vec<f64> = felt[1]
        .iter()
        .map(|w| (w[0] * w[0] + w[2] * w[2]).sqrt())
        .collect();
    let spread = lengths.iter().cloned().fold(0.0, f64::max)
        - lengths.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(
        spread > 0.3,
        "the winds differ from blade to blade: {lengths:?}"
    );
}

/// The oracle itself against docs/model.md's tilted trampled blade, so that a test holding the
/// crates to the oracle under trampling holds them to docs/model.md: a = min(‖a⃗‖, 1) = 0.5,
/// taken before the projection across û.
#[test]
fn the_oracle_gives_model_mds_tilted_trampled_blade() {
    let l = (0.4f64 * 0.4 + 1.0).sqrt();
    let up = [0.4 / l, 1.0 / l, 0.0];
    let joints = oracle::trampled_joints_3d(
        [0.0; 3],
        up,
        1.0,
        4,
        &|s| s,
        1.0,
        [0.5, 0.0, 0.0],
        [0.3, 0.0, 0.4],
        1.0,
        0.8,
    );
    let want = [
        [0.0, 0.0, 0.0],
        [0.168462227, 0.141217633, 0.119071651],
        [0.350825454, 0.265721873, 0.236299411],
        [0.545493169, 0.372324631, 0.351366056],
        [0.750764563, 0.459989336, 0.463965143],
    ];
    assert_eq!(joints.len(), want.len());
    for (i, (got, want)) in joints.iter().zip(want).enumerate() {
        for c in 0..3 {
            assert!(
                (got[c] - want[c]).abs() < 1e-9,
                "joint {i}: oracle {got:?}, docs/model.md {want:?}"
            );
        }
    }
}
