//! GPU fields read back through the plugin's own path: the wind buffers `upload_winds`
//! wrote, each field's settings and ground from its material, the trample map, the field
//! pass's compute shader (`field_pass.wgsl`, which poses each blade once a frame) and the
//! shader function the field draws with (`field_vertex` of `bevy_grass_wind::field`),
//! run in compute passes ([`readback`]). No CPU blade stands anywhere: every joint of
//! every field blade (1 to 32 segments, all three curves, on slopes, under a wind with
//! spatial waves, a radial local wind and a box wind) is held to the oracle crate
//! (docs/model.md's formulas in f64, the hash computed, no table) within 1e-4 · H, at t = 0,
//! 1.25, 86,400 and 10⁷ s, and so is every joint of the previous frame's pose (the motion
//! vectors'). The anchors' CPU twins are held to the same readback, before and after
//! their field moves.
//!
//! It runs on whatever Vulkan driver the machine has (in CI the software one,
//! lavapipe). Without one the test says it did not run; with
//! `GRASS_WIND_REQUIRE_RENDER=1` (which `.ci/run` sets) that is a failure.

mod anchors;
mod colors;
mod drawn;
mod far;
mod flat;
mod joints;
mod look;
mod readback;
mod shaders;
mod thinning;

use crate::common::oracle;
use bevy::prelude::*;
use bevy_grass_wind::field::{FieldCurve, FieldPassSettings, GrassField, HeightFn};
use bevy_grass_wind::grass_wind::gpu::FieldBlade;
use bevy_grass_wind::grass_wind::scatter::{FieldClumps, FieldSpec, FieldVariation};
use bevy_grass_wind::prelude::*;

pub(crate) use readback::{FrameBytes, Gpu, same_blade};

/// The winds of the test: a global wind with spatial waves, a walker's radial sphere
/// and a fan's box; as the plugin's components, and as the oracle's.
pub(crate) fn winds() -> Vec<(Wind, Vec3, oracle::ModelWind)> {
    let direction = Vec3::new(1.0, 0.0, 0.35);
    let walker = Vec3::new(4.0, 0.0, -3.0);
    let fan = Vec3::new(-12.0, 0.0, 10.0);
    let v = crate::common::oracle_point;
    vec![
        (
            Wind::default()
                .with_direction(direction)
                .with_wave_speed(6.0),
            Vec3::ZERO,
            oracle::ModelWind {
                direction: v(direction),
                wave_speed: 6.0,
                ..oracle::ModelWind::default()
            },
        ),
        (
            Wind::steady(0.9).with_region(WindRegion::sphere(6.0, 2.5).with_radial(true)),
            walker,
            oracle::ModelWind {
                mean: 0.9,
                layers: vec![],
                origin: v(walker),
                region: Some(oracle::ModelRegion {
                    shape: oracle::ModelShape::Sphere(6.0),
                    falloff: 2.5,
                    radial: true,
                }),
                ..oracle::ModelWind::default()
            },
        ),
        (
            Wind::steady(0.7)
                .with_direction(Vec3::Z)
                .with_strength(0.8)
                .with_region(WindRegion::cuboid(Vec3::new(16.0, 6.0, 10.0), 1.5)),
            fan,
            oracle::ModelWind {
                direction: [0.0, 0.0, 1.0],
                strength: 0.8,
                mean: 0.7,
                layers: vec![],
                origin: v(fan),
                region: Some(oracle::ModelRegion {
                    shape: oracle::ModelShape::Box([8.0, 3.0, 5.0]),
                    falloff: 1.5,
                    radial: false,
                }),
                ..oracle::ModelWind::default()
            },
        ),
    ]
}

/// Small fields far apart (80 m, where the waves' felt times span 13 s), with 1 to 32
/// segments and every curve, on sloped ground, two of them under the local winds.
fn fields() -> Vec<(GrassField, Vec3)> {
    let places = [
        Vec3::new(4.0, 0.0, -3.0),
        Vec3::new(-12.0, 1.0, 10.0),
        Vec3::new(40.0, -2.0, 30.0),
        Vec3::new(-40.0, 0.5, -30.0),
        Vec3::new(25.0, 0.0, -35.0),
        Vec3::new(-30.0, 3.0, 38.0),
    ];
    let segments = [1, 32, 7, 2, 13, 4];
    let curves = [
        FieldCurve::Linear,
        FieldCurve::Power,
        FieldCurve::PowerPlusLinear,
    ];
    places
        .iter()
        .zip(segments)
        .enumerate()
        .map(|(i, (&place, segments))| {
            let field = GrassField {
                spec: FieldSpec {
                    half_size: Vec2::new(5.0, 4.0),
                    density: 6.0,
                    seed: 100 + i as u64,
                    segments,
                    height: 0.2..1.8,
                    width: 0.01..0.08,
                    stiffness: 0.05..1.0,
                    exponent: 0.5..4.0,
                    chunk_size: 10.0,
                    follow_normal: true,
                    // Taller, wider, darker and bare patches on every other field.
                    variation: (i % 2 == 0).then_some(FieldVariation {
                        size: 3.0,
                        height: 0.3,
                        shade: 0.25,
                        width: 0.4,
                        bare: 0.2,
                    }),
                    // Clumps on every third (with patches on one of them).
                    clumps: (i % 3 == 1).then_some(FieldClumps {
                        size: 1.5,
                        pull: 0.6,
                    }),
                    ..FieldSpec::default()
                },
                curve: curves[i % 3],
                // Slopes of up to about 0.5 rad.
                heights: Some(HeightFn::new(|p: Vec2| 0.4 * p.x + 0.6 * (0.5 * p.y).sin())),
                ..GrassField::default()
            };
            (field, place)
        })
        .collect()
}

/// A small flat field (12 × 8 units, 30 blades a unit², chunks of 4) of `segments` and
/// seed `seed`, for the tests of what the shader draws of each blade.
pub(crate) fn small_field(seed: u64, segments: u32) -> GrassField {
    GrassField {
        spec: FieldSpec {
            half_size: Vec2::new(6.0, 4.0),
            density: 30.0,
            seed,
            segments,
            chunk_size: 4.0,
            ..FieldSpec::default()
        },
        ..GrassField::default()
    }
}

/// The app the shader tests read the field's own buffers from, at `t`: the instances keep
/// the previous frame's pose (`FieldPassSettings::keep_previous`), which the tests read,
/// although no camera asks for motion vectors.
pub(crate) fn shader_app(t: f64) -> App {
    let mut app = crate::field::windless_app(t, ());
    app.insert_resource(FieldPassSettings {
        keep_previous: true,
        ..default()
    });
    app
}

/// `fields` under the default wind, 30 units apart along X, built at t = 1.
pub(crate) fn row_app(fields: Vec<GrassField>) -> (App, Vec<Entity>) {
    let mut app = crate::gpu::shader_app(1.0);
    app.world_mut().spawn(Wind::default());
    let fields = fields
        .into_iter()
        .enumerate()
        .map(|(i, field)| {
            app.world_mut()
                .spawn((field, Transform::from_xyz(30.0 * i as f32, 0.0, 0.0)))
                .id()
        })
        .collect();
    app.update();
    app.update();
    (app, fields)
}

/// The test's fields under its winds, built at `t`, with no CPU blade but the anchors.
fn field_app(t: f64) -> (App, Vec<Entity>) {
    field_app_in(crate::gpu::shader_app(t))
}

/// [`field_app`] in `app`.
fn field_app_in(mut app: App) -> (App, Vec<Entity>) {
    for (wind, at, _) in winds() {
        app.world_mut()
            .spawn((wind, Transform::from_translation(at)));
    }
    let fields = fields()
        .into_iter()
        .map(|(field, at)| {
            app.world_mut()
                .spawn((field, Transform::from_translation(at)))
                .id()
        })
        .collect();
    app.update();
    (app, fields)
}

/// Every joint the oracle gives blade `blade` of a field of `segments` and `curve` at `t`,
/// in f64.
pub(crate) fn oracle_joints_f64(
    winds: &[oracle::ModelWind],
    blade: &FieldBlade,
    segments: u32,
    curve: FieldCurve,
    t: f64,
) -> Vec<oracle::V3> {
    let v = crate::common::oracle_point;
    let root = v(blade.root);
    let w = oracle::wind_sum(winds, root, t);
    let influence = crate::common::influence_curve(curve.with_exponent(blade.exponent));
    oracle::joints_3d(
        root,
        v(blade.up),
        f64::from(blade.height),
        segments,
        &*influence,
        f64::from(blade.stiffness),
        w,
    )
}

/// [`oracle_joints_f64`] in f32.
fn oracle_joints(
    winds: &[oracle::ModelWind],
    blade: &FieldBlade,
    segments: u32,
    curve: FieldCurve,
    t: f64,
) -> Vec<Vec3> {
    oracle_joints_f64(winds, blade, segments, curve, t)
        .into_iter()
        .map(crate::common::from_oracle)
        .collect()
}
