//! Trampled and cut GPU field blades, read back through the plugin's own path: the
//! trample records `upload_trample` keeps for the GPU (each tick only those that
//! changed), the view, and the fields' own `field_vertex` in a compute pass. Walkers
//! and a cutter cross two fields, each under its own camera's window, on sloped ground
//! under waves and local winds; every drawn joint of every blade is held to the oracle
//! crate (docs/model.md's Interaction section from its formulas, in f64) within 1e-4 · H,
//! also after the records' times are rebased. `FieldBlades::pose` gives the same.
//!
//! Without a Vulkan driver the readback says it did not run; with
//! `GRASS_WIND_REQUIRE_RENDER=1` (which `.ci/run` sets) that is a failure. The upload
//! sizes need no GPU.

mod drawn;
mod uploads;

use bevy::ecs::system::RunSystemOnce;
use bevy::prelude::*;
use bevy_grass_wind::field::{
    BladeId, FieldBladeAnchor, FieldBlades, FieldCurve, FieldLayout, FieldTrample,
    FieldTrampleSettings, GrassField, HeightFn,
};
use bevy_grass_wind::grass_wind::scatter::{FieldSpec, Ground};
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::trample::{GrassCutter, GrassTrampler, TrampleSettings};

use crate::common::{influence_curve, oracle, oracle_point};
use crate::gpu::{Gpu, winds};

const STEP: f64 = 1.0 / 60.0;

/// A trampler or cutter walking a straight line, as the plugin and the oracle see it.
pub(crate) struct Walker {
    pub(crate) entity: Entity,
    at: Vec2,
    velocity: Vec2,
    radius: f32,
    amount: f32,
    cutter: bool,
    last: Option<Vec2>,
}

impl Walker {
    /// A trampler (or, with `cutter`, a cutter) of `radius` and `amount` (strength, or
    /// the share a cut keeps) spawned at `at` (on the ground, X and Z) at height `y`,
    /// to walk on at `velocity`.
    pub(crate) fn spawn(
        app: &mut App,
        (at, y): (Vec2, f32),
        velocity: Vec2,
        radius: f32,
        amount: f32,
        cutter: bool,
    ) -> Self {
        let place = Transform::from_xyz(at.x, y, at.y);
        let entity = if cutter {
            app.world_mut().spawn((
                GrassCutter {
                    radius,
                    keep: amount,
                },
                place,
            ))
        } else {
            app.world_mut().spawn((
                GrassTrampler {
                    radius,
                    strength: amount,
                },
                place,
            ))
        }
        .id();
        Self {
            entity,
            at,
            velocity,
            radius,
            amount,
            cutter,
            last: None,
        }
    }
}

/// Moves the walkers on by `dt` seconds (not on their first step), places them at height
/// `y`, and stamps the oracle with the same f32 positions the plugin reads, at `t`.
pub(crate) fn step_walkers(
    app: &mut App,
    walkers: &mut [Walker],
    model: &mut oracle::TrampleOracle,
    (t, dt): (f64, f32),
    y: f32,
) {
    for w in walkers.iter_mut() {
        if w.last.is_some() {
            w.at += w.velocity * dt;
        }
        app.world_mut()
            .entity_mut(w.entity)
            .insert(Transform::from_xyz(w.at.x, y, w.at.y));
        let from = w.last.unwrap_or(w.at);
        let (c0, c1) = (
            [f64::from(from.x), f64::from(from.y)],
            [f64::from(w.at.x), f64::from(w.at.y)],
        );
        if w.cutter {
            model.cut(c0, c1, f64::from(w.radius), f64::from(w.amount), t);
        } else {
            model.stamp(c0, c1, f64::from(w.radius), f64::from(w.amount), t);
        }
        w.last = Some(w.at);
    }
}

/// A small field about `center` on sloped ground.
fn field(seed: u64, segments: u32, curve: FieldCurve) -> GrassField {
    GrassField {
        spec: FieldSpec {
            half_size: Vec2::new(3.0, 2.5),
            density: 14.0,
            seed,
            segments,
            height: 0.3..1.2,
            width: 0.01..0.05,
            stiffness: 0.1..1.0,
            exponent: 0.5..3.0,
            chunk_size: 8.0,
            follow_normal: true,
            ..FieldSpec::default()
        },
        curve,
        heights: Some(HeightFn::new(|p: Vec2| 0.3 * p.x + 0.4 * (0.7 * p.y).sin())),
        ..GrassField::default()
    }
}

/// Two fields, 90 m apart, a camera above each; the test's winds; walkers and a cutter.
fn scene(t: f64) -> (App, Vec<Entity>, Vec<Walker>) {
    let mut app = crate::gpu::shader_app(t);
    // Cuts last the whole test, rebase included.
    app.insert_resource(TrampleSettings {
        regrow: 200.0,
        ..TrampleSettings::default()
    });
    for (wind, at, _) in winds() {
        app.world_mut()
            .spawn((wind, Transform::from_translation(at)));
    }
    let centers = [Vec3::new(4.0, 0.0, -3.0), Vec3::new(94.0, 1.0, -3.0)];
    let fields = [
        field(7, 6, FieldCurve::Linear),
        field(8, 5, FieldCurve::PowerPlusLinear),
    ]
    .into_iter()
    .zip(centers)
    .map(|(f, at)| {
        app.world_mut()
            .spawn((f, Transform::from_translation(at)))
            .id()
    })
    .collect();
    for (order, at) in centers.iter().enumerate() {
        app.world_mut().spawn((
            Camera3d::default(),
            Camera {
                order: order as isize,
                ..default()
            },
            Transform::from_translation(*at + Vec3::new(0.0, 4.0, 9.0)).looking_at(*at, Vec3::Y),
        ));
    }
    let plan = [
        (
            centers[0],
            Vec2::new(-2.5, -1.0),
            Vec2::new(1.6, 0.5),
            0.5,
            1.0,
            false,
        ),
        (
            centers[0],
            Vec2::new(2.0, 2.0),
            Vec2::new(-0.9, -1.4),
            0.35,
            0.7,
            false,
        ),
        (
            centers[0],
            Vec2::new(-1.0, 2.0),
            Vec2::new(0.8, -1.2),
            0.4,
            0.3,
            true,
        ),
        (
            centers[1],
            Vec2::new(-2.0, 1.5),
            Vec2::new(1.5, -0.9),
            0.6,
            0.9,
            false,
        ),
    ];
    let walkers = plan
        .into_iter()
        .map(|(center, start, velocity, radius, amount, cutter)| {
            Walker::spawn(
                &mut app,
                (center.xz() + start, center.y),
                velocity,
                radius,
                amount,
                cutter,
            )
        })
        .collect();
    (app, fields, walkers)
}

/// Moves the walkers on (not on the first tick), stamps the oracle with the same f32
/// positions the plugin reads, and runs the tick at `t`.
fn tick(
    app: &mut App,
    walkers: &mut [Walker],
    model: &mut oracle::TrampleOracle,
    t: f64,
    first: bool,
) {
    if first {
        for w in walkers.iter_mut() {
            w.last = None;
        }
    }
    step_walkers(app, walkers, model, (t, STEP as f32), 0.0);
    app.insert_resource(GrassClock::Manual(t));
    app.update();
}

/// The oracle's joints of field blade `blade` at `t`, trampled and cut, in f64; and
/// whether it is trampled or cut.
pub(crate) fn oracle_joints_f64(
    model: &oracle::TrampleOracle,
    winds: &[oracle::ModelWind],
    blade: &bevy_grass_wind::grass_wind::gpu::FieldBlade,
    segments: u32,
    curve: FieldCurve,
    t: f64,
) -> (Vec<oracle::V3>, bool) {
    let root = oracle_point(blade.root);
    let ground = [root[0], root[2]];
    let a = model.trample(ground, t);
    let share = model.height_share(ground, t);
    let influence = influence_curve(curve.with_exponent(blade.exponent));
    let joints = oracle::trampled_joints_3d(
        root,
        oracle_point(blade.up),
        f64::from(blade.height),
        segments,
        &*influence,
        f64::from(blade.stiffness),
        oracle::wind_sum(winds, root, t),
        [a[0], 0.0, a[1]],
        share,
        0.8,
    );
    (joints, a != [0.0, 0.0] || share != 1.0)
}

/// [`oracle_joints_f64`] in f32.
fn oracle_joints(
    model: &oracle::TrampleOracle,
    winds: &[oracle::ModelWind],
    blade: &bevy_grass_wind::grass_wind::gpu::FieldBlade,
    segments: u32,
    curve: FieldCurve,
    t: f64,
) -> (Vec<Vec3>, bool) {
    let (joints, touched) = oracle_joints_f64(model, winds, blade, segments, curve, t);
    (
        joints.into_iter().map(crate::common::from_oracle).collect(),
        touched,
    )
}
