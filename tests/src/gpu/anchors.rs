//! The anchors' CPU twins against the drawing: where their blades are drawn before and
//! after their field moves, and alike where a felt time lies beyond the wind table.

use bevy::prelude::*;
use bevy_grass_wind::field::{BladeId, FieldBladeAnchor, FieldLayout, GrassField};
use bevy_grass_wind::grass_wind::scatter::FieldSpec;
use bevy_grass_wind::prelude::*;

use super::{Gpu, field_app};

#[test]
fn an_anchor_is_where_its_blade_is_drawn_before_and_after_its_field_moves() {
    let Some(gpu) = Gpu::for_test(
        "gpu::anchors::an_anchor_is_where_its_blade_is_drawn_before_and_after_its_field_moves",
    ) else {
        return;
    };
    let (mut app, fields) = field_app(1.25);
    let field = fields[2];
    let ids: Vec<BladeId> = {
        let layout = app.world().get::<FieldLayout>(field).expect("built");
        let all = layout.blades();
        [0, 17, 101].map(|k| all[k].0).to_vec()
    };
    let anchors: Vec<(Entity, BladeId)> = ids
        .into_iter()
        .map(|id| {
            let anchor = app.world_mut().spawn(FieldBladeAnchor::new(field, id)).id();
            (anchor, id)
        })
        .collect();
    let check = |app: &App, what: &str| {
        let world = app.world();
        let drawn = gpu.field_joints(app, field);
        let layout = world.get::<FieldLayout>(field).expect("built");
        for &(anchor, id) in &anchors {
            let pose = world.get::<BladePose>(anchor).expect("the twin's pose");
            let h = layout.blade(id).expect("a blade").height;
            assert_eq!(pose.joints().len(), layout.spec.segments as usize + 1);
            let joints = drawn.joints(id).expect("drawn");
            for (i, twin) in pose.joints().iter().enumerate() {
                let got = joints[i];
                let error = (got - *twin).length() / h;
                assert!(
                    error <= 1e-4,
                    "{what}: blade {id:?}, joint {i}: drawn {got}, anchor {twin}, {error:e} · H"
                );
            }
        }
        layout.blade(anchors[0].1).expect("a blade").root
    };
    // The twins take their blades this tick and are posed the next.
    app.update();
    let before = check(&app, "in place");
    app.world_mut()
        .get_mut::<Transform>(field)
        .expect("placed")
        .translation += Vec3::new(-6.0, 0.5, 9.0);
    app.update();
    app.update();
    let after = check(&app, "moved");
    assert!(
        (after - before - Vec3::new(-6.0, 0.5, 9.0)).xz().length() < 1e-3,
        "the field moved its blade from {before} to {after}"
    );
}

#[test]
fn a_felt_time_beyond_the_table_is_held_alike_on_the_cpu_and_the_gpu() {
    let Some(gpu) = Gpu::for_test(
        "gpu::anchors::a_felt_time_beyond_the_table_is_held_alike_on_the_cpu_and_the_gpu",
    ) else {
        return;
    };
    // A wave of 1 mm/s over a field 80 m long: 80,000 s of felt time, 100,000 steps of
    // 0.8 s and 533,334 of 0.15 s, more than a table holds. The short layer weighs
    // most, so a wrong lookup past its table's edge shows.
    let mut app = crate::gpu::shader_app(500.0);
    app.world_mut().spawn(
        Wind::default()
            .with_wave_speed(0.001)
            .with_noise(WindNoise {
                layers: vec![
                    NoiseLayer::new(0.2, 0.8).expect("a layer"),
                    NoiseLayer::new(0.8, 0.15).expect("a layer"),
                ],
            }),
    );
    let field = app
        .world_mut()
        .spawn(GrassField {
            spec: FieldSpec {
                half_size: Vec2::new(40.0, 1.0),
                density: 2.0,
                segments: 5,
                chunk_size: 80.0,
                ..FieldSpec::default()
            },
            ..GrassField::default()
        })
        .id();
    app.update();
    let blades = app
        .world()
        .get::<FieldLayout>(field)
        .expect("built")
        .blades();
    let count = blades.len();
    let anchors: Vec<Entity> = blades
        .iter()
        .map(|(id, _)| {
            app.world_mut()
                .spawn(FieldBladeAnchor::new(field, *id))
                .id()
        })
        .collect();
    app.update();
    app.update();
    let world = app.world();
    let held: Vec<_> = world
        .resource::<WindFrame>()
        .winds()
        .iter()
        .flat_map(|(_, table)| table.held().collect::<Vec<_>>())
        .collect();
    assert_eq!(held.len(), 2, "both layers are held: {held:?}");
    let drawn = gpu.field_joints(&app, field);
    let (mut far, mut worst) = (0, 0.0f32);
    for (index, &anchor) in anchors.iter().enumerate() {
        let (id, blade) = &blades[index];
        let joints = drawn.joints(*id).expect("drawn");
        // Beyond ±26 m the 0.8 s layer's felt time is held at the table's edge.
        if blade.root.x.abs() > 30.0 {
            far += 1;
        }
        let pose = world.get::<BladePose>(anchor).expect("the twin's pose");
        for (i, twin) in pose.joints().iter().enumerate() {
            let got = joints[i];
            let error = (got - *twin).length() / blade.height;
            worst = worst.max(error);
            // Felt times here lie up to 54,000 steps from the table's start. The shader
            // forms them in f32 (its wave speed 0.001 is off by 5e-8 of itself, and an
            // f32 holds a step there to 1/256), so ω is good to a few thousandths here
            // (4e-3 · H seen): a looser bound than a field's 1e-4 · H, and still far
            // below what a lookup that kept its fraction past the edge (the old
            // defect) is off by, 2.6e-2 · H and more.
            assert!(
                error <= 1e-2,
                "blade {index} at {}, joint {i}: drawn {got}, CPU {twin}, {error:e} · H",
                blade.root
            );
        }
    }
    assert!(far > 10, "only {far} blades stand where the table is held");
    eprintln!("held tables: worst drawn joint {worst:e} · H from the CPU over {count} blades");
}
