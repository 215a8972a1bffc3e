//! Walks held to docs/model.md: its own walk's vectors and blade, and random walks of
//! tramplers and a cutter against the oracle crate.

use super::*;

/// docs/model.md's walk, ticked through the plugin: a trampler of radius 0.4 and strength 1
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
            "a = {got}, docs/model.md {want:?}"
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

    // Later: the other vectors of docs/model.md, as the clock goes on with no more stamps.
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
