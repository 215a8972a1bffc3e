//! Every drawn joint of trampled and cut field blades, read back, is the oracle's, and
//! so are the anchors' poses and gameplay's.

use super::*;

#[test]
fn every_drawn_joint_of_trampled_and_cut_field_blades_is_the_model() {
    let Some(gpu) = Gpu::for_test(
        "gpu_trample::drawn::every_drawn_joint_of_trampled_and_cut_field_blades_is_the_model",
    ) else {
        return;
    };
    let t0 = 86_400.0;
    let (mut app, fields, mut walkers) = scene(t0);
    let models: Vec<oracle::ModelWind> = winds().into_iter().map(|(_, _, w)| w).collect();
    let mut model = oracle::TrampleOracle::new(0.25, 3.0, 200.0);
    // CPU twins of a few blades of the first field.
    // (Which draws are blades depends on the rim and the density alone, not the ground,
    // so the field's ids are known before it is built.)
    let first: Vec<BladeId> = {
        let spec = &app
            .world()
            .get::<GrassField>(fields[0])
            .expect("a field")
            .spec;
        let chunks = spec.chunks(Vec3::ZERO, &Ground::Flat);
        chunks
            .iter()
            .flat_map(|c| (0..c.blades.len()).map(|k| c.id(k)))
            .collect()
    };
    let anchors: Vec<(Entity, BladeId)> = (0..40)
        .step_by(7)
        .map(|k| {
            let anchor = FieldBladeAnchor::new(fields[0], first[k]);
            (app.world_mut().spawn(anchor).id(), first[k])
        })
        .collect();
    let (mut worst, mut touched_seen, mut cut_seen) = (0.0f32, 0, 0);
    let mut t = t0;
    for step in 0..=200 {
        // The last tick comes 70 s later: the records' times are rebased.
        t = if step == 200 {
            t + 70.0
        } else {
            t0 + f64::from(step) * STEP
        };
        tick(&mut app, &mut walkers, &mut model, t, step == 0);
        if ![60, 140, 199, 200].contains(&step) {
            continue;
        }
        let world = app.world();
        assert_eq!(world.resource::<WindFrame>().time(), t);
        let trample = world.resource::<FieldTrample>();
        assert!(trample.window(0).is_some() && trample.window(1).is_some());
        for &field in &fields {
            let spec = world.get::<GrassField>(field).expect("a field");
            let (segments, curve) = (spec.spec.segments, spec.curve);
            let layout = world.get::<FieldLayout>(field).expect("built");
            let drawn = gpu.field_joints(&app, field);
            for (k, blade) in layout.blades() {
                let joints = drawn.joints(k).expect("drawn");
                let (want, touched) = oracle_joints(&model, &models, &blade, segments, curve, t);
                touched_seen += usize::from(touched);
                // Cut: the tip below 90 % of the blade's height.
                if (want[segments as usize] - want[0]).length() < 0.9 * blade.height {
                    cut_seen += 1;
                }
                for (i, want) in want.iter().enumerate() {
                    let got = joints[i];
                    let error = (got - *want).length() / blade.height;
                    worst = worst.max(error);
                    assert!(
                        error <= 1e-4,
                        "t = {t}, blade {k:?} at {} (touched: {touched}), joint {i}: drawn {got}, \
                         model {want}, {error:e} · H",
                        blade.root
                    );
                }
            }
            if field == fields[0] {
                // The anchors' poses are the drawn ones.
                for &(anchor, id) in &anchors {
                    let pose = world.get::<BladePose>(anchor).expect("the twin's pose");
                    let h = layout.blade(id).expect("a blade").height;
                    let joints = drawn.joints(id).expect("drawn");
                    for (i, twin) in pose.joints().iter().enumerate() {
                        let error = (joints[i] - *twin).length() / h;
                        assert!(
                            error <= 1e-4,
                            "t = {t}, anchor of blade {id:?}, joint {i}: {error:e} · H"
                        );
                    }
                }
            }
        }
    }
    assert!(
        touched_seen > 500,
        "{touched_seen} trampled or cut blades seen"
    );
    assert!(cut_seen > 50, "{cut_seen} cut blades seen");
    eprintln!(
        "trampled fields: worst drawn joint {worst:e} · H from the model over {touched_seen} \
         trampled or cut blades ({cut_seen} cut) on {}",
        gpu.adapter
    );
    // Gameplay's pose of a drawn blade is the drawn one.
    let field = fields[0];
    let drawn = gpu.field_joints(&app, field);
    let count = first.len();
    for k in (0..count).step_by(count / 9) {
        let id = first[k];
        let pose = app
            .world_mut()
            .run_system_once(move |fields: FieldBlades| {
                let blade = fields.blade(field, id).expect("a blade");
                (fields.pose(&blade).joints().to_vec(), blade.data.height)
            })
            .expect("the system runs");
        let (joints, h) = pose;
        let drawn = drawn.joints(id).expect("drawn");
        for (i, j) in joints.iter().enumerate() {
            let error = (drawn[i] - *j).length() / h;
            assert!(
                error <= 1e-4,
                "FieldBlades::pose, blade {id:?}, joint {i}: {error:e} · H"
            );
        }
    }
    let _ = t;
}
