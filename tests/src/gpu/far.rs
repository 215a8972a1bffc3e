//! Fields far from the world origin, read back through the field pass: docs/model.md's GPU
//! section takes each blade's felt time from a local origin (its chunk's center), so a
//! wind with spatial waves of 1 m/s, whose (r·d)/c at 16 km is 16,000 s (over 100,000
//! steps of its 0.15 s layer), bends a blade there as exactly as one beside the origin:
//! every drawn joint within 1e-4 · H of the oracle crate (docs/model.md's formulas in f64).

use bevy::prelude::*;
use bevy_grass_wind::field::{FieldLayout, GrassField, HeightFn};
use bevy_grass_wind::grass_wind::scatter::FieldSpec;
use bevy_grass_wind::prelude::*;

use super::Gpu;
use crate::common::oracle;

/// The wind of the test: the default noise along (1, 0, 0.35) with waves of 1 m/s.
fn wind() -> (Wind, oracle::ModelWind) {
    let direction = Vec3::new(1.0, 0.0, 0.35);
    (
        Wind::default()
            .with_direction(direction)
            .with_wave_speed(1.0),
        oracle::ModelWind {
            direction: crate::common::oracle_point(direction),
            wave_speed: 1.0,
            ..oracle::ModelWind::default()
        },
    )
}

/// Blade `blade`'s joints relative to its root, from the oracle in f64 (docs/model.md's
/// formulas, the hash computed), so that nothing is rounded to the field's f32 world
/// position.
fn oracle_offsets(
    winds: &[oracle::ModelWind],
    blade: &bevy_grass_wind::grass_wind::gpu::FieldBlade,
    segments: u32,
    curve: bevy_grass_wind::field::FieldCurve,
    t: f64,
) -> Vec<Vec3> {
    let root = crate::common::oracle_point(blade.root);
    super::oracle_joints_f64(winds, blade, segments, curve, t)
        .into_iter()
        .map(|j| crate::common::from_oracle([j[0] - root[0], j[1] - root[1], j[2] - root[2]]))
        .collect()
}

/// A small sloped field of 5 segments centerd at `at`.
fn field() -> GrassField {
    GrassField {
        spec: FieldSpec {
            half_size: Vec2::new(6.0, 4.0),
            density: 8.0,
            seed: 77,
            segments: 5,
            chunk_size: 4.0,
            ..FieldSpec::default()
        },
        heights: Some(HeightFn::new(|p: Vec2| 0.3 * p.x - 0.2 * p.y)),
        ..GrassField::default()
    }
}

#[test]
fn a_field_16_km_from_the_origin_is_drawn_as_exactly_as_one_beside_it() {
    let Some(gpu) =
        Gpu::for_test("gpu::a_field_16_km_from_the_origin_is_drawn_as_exactly_as_one_beside_it")
    else {
        return;
    };
    let (wind, model) = wind();
    let models = [model];
    for at in [
        Vec3::new(3.0, 0.0, -2.0),
        Vec3::new(3_800.0, 12.0, 1_300.0),
        Vec3::new(-15_500.0, -4.0, 4_000.0),
    ] {
        for t in [1.25, 86_400.0] {
            let mut app = crate::gpu::shader_app(t);
            app.world_mut().spawn(wind.clone());
            let entity = app
                .world_mut()
                .spawn((field(), Transform::from_translation(at)))
                .id();
            app.update();
            let world = app.world();
            let layout = world.get::<FieldLayout>(entity).expect("built");
            let (segments, curve) = (layout.spec.segments, field().curve);
            let blades = layout.blades();
            assert!(blades.len() > 200, "{} blades", blades.len());
            let drawn = gpu.field_joints(&app, entity);
            let (mut worst, mut bent) = (0.0f32, 0);
            for (id, blade) in &blades {
                let want = oracle_offsets(&models, blade, segments, curve, t);
                let got = drawn.offsets(*id).expect("drawn");
                let tip = segments as usize;
                if want[tip].normalize().dot(blade.up) < 0.999 {
                    bent += 1;
                }
                assert_eq!(got[0], Vec3::ZERO, "joint 0 is the root");
                for (i, want) in want.iter().enumerate() {
                    // Relative to the root: the root itself is an f32 world position.
                    let error = (got[i] - *want).length() / blade.height;
                    worst = worst.max(error);
                    assert!(
                        error <= 1e-4,
                        "field at {at}, t = {t}, blade {id:?} at {}, joint {i}: drawn {}, \
                         model {}, {error:e} · H",
                        blade.root,
                        got[i],
                        want,
                    );
                }
            }
            assert!(bent > blades.len() / 2, "{bent} of {} bent", blades.len());
            eprintln!(
                "field at {at} ({:.0} m out), t = {t}: worst joint {worst:e} · H over {} \
                 blades on {}",
                at.length(),
                blades.len(),
                gpu.adapter
            );
        }
    }
}
