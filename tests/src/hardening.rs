//! Hard to break: poses after four months of play match the formulas as well as after a
//! second; the same inputs give the same bits whatever the spawn order or the threads;
//! blades and winds changed, despawned and re-parented while the app runs leave nothing
//! stale behind.

use crate::common::*;
use bevy::prelude::*;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::{GrassWindSettings, Solver};

/// Random blades (height, segments, curve, root) for the tests below.
fn blades(count: usize, seed: u64) -> Vec<(f32, u32, Influence, Vec3)> {
    let mut rng = Rng(seed);
    (0..count)
        .map(|_| {
            let h = rng.range(0.1, 3.0) as f32;
            let n = rng.range(1.0, 33.0) as u32;
            let p = rng.range(0.5, 4.0) as f32;
            let influence = match (rng.unit() * 3.0) as u32 {
                0 => Influence::Linear,
                1 => Influence::Power(p),
                _ => Influence::PowerPlusLinear(p),
            };
            let root = Vec3::new(
                rng.range(-50.0, 50.0) as f32,
                rng.range(-2.0, 2.0) as f32,
                rng.range(-50.0, 50.0) as f32,
            );
            (h, n, influence, root)
        })
        .collect()
}

#[test]
fn poses_after_four_months_match_the_formulas_as_after_a_second() {
    for solver in [Solver::Reference, Solver::Fast] {
        let mut app = headless_app(1.0 / 60.0, GrassWindPlugin::default());
        app.insert_resource(GrassWindSettings { solver });
        app.world_mut().spawn(Wind::default());
        let blades = blades(60, 5);
        let entities: Vec<Entity> = blades
            .iter()
            .map(|&(h, n, influence, root)| {
                app.world_mut()
                    .spawn((
                        Blade::new(h, n).with_influence(influence),
                        Transform::from_translation(root),
                    ))
                    .id()
            })
            .collect();
        for t in [
            1.0,
            1.37,
            1e7,
            1e7 + 0.37,
            -1e7,
            -1e7 - 0.61,
            86_400.0 * 120.0,
        ] {
            app.insert_resource(GrassClock::Manual(t));
            app.update();
            let w = omega(t);
            for (&e, &(h, n, influence, root)) in entities.iter().zip(&blades) {
                let want = joints_world(
                    root,
                    Vec3::X,
                    Vec3::Y,
                    &joints_2d(f64::from(h), n, &*influence_curve(influence), 1.0, w),
                );
                let pose = app.world().get::<BladePose>(e).expect("posed");
                // The same tolerance as the plugin's test at t = 0 to 3 s.
                assert_joints(
                    pose.joints(),
                    &want,
                    1e-5 * h.max(1.0),
                    &format!("{solver:?} at t = {t}"),
                );
            }
        }
    }
}

/// Every blade's pose, by the blade's own index, after the clock has shown `times`.
fn poses_of(
    order: &[usize],
    blades: &[(f32, u32, Influence, Vec3)],
    times: &[f64],
) -> Vec<Vec<Vec3>> {
    let mut app = headless_app(1.0 / 60.0, GrassWindPlugin::default());
    app.world_mut().spawn(Wind::default().with_wave_speed(5.0));
    app.world_mut().spawn((
        Wind::steady(0.7).with_region(WindRegion::sphere(20.0, 5.0).with_radial(true)),
        Transform::from_xyz(3.0, 0.0, -4.0),
    ));
    let mut entities = vec![Entity::PLACEHOLDER; blades.len()];
    for &i in order {
        let (h, n, influence, root) = blades[i];
        entities[i] = app
            .world_mut()
            .spawn((
                Blade::new(h, n).with_influence(influence),
                Transform::from_translation(root),
            ))
            .id();
    }
    for &t in times {
        app.insert_resource(GrassClock::Manual(t));
        app.update();
    }
    entities
        .iter()
        .map(|&e| {
            app.world()
                .get::<BladePose>(e)
                .expect("posed")
                .joints()
                .to_vec()
        })
        .collect()
}

#[test]
fn the_same_inputs_give_the_same_bits_whatever_the_spawn_order_or_the_threads() {
    // Enough blades that the poses are written by several tasks (four threads, at least
    // 1,024 blades a task).
    let blades = blades(5_000, 9);
    let times = [0.5, 3.25, 1e6 + 0.1];
    let forward: Vec<usize> = (0..blades.len()).collect();
    let reverse: Vec<usize> = forward.iter().rev().copied().collect();
    let mut shuffled = forward.clone();
    let mut rng = Rng(3);
    for i in (1..shuffled.len()).rev() {
        shuffled.swap(i, (rng.unit() * (i + 1) as f64) as usize % (i + 1));
    }
    let a = poses_of(&forward, &blades, &times);
    assert_eq!(
        a,
        poses_of(&reverse, &blades, &times),
        "reversed spawn order"
    );
    assert_eq!(
        a,
        poses_of(&shuffled, &blades, &times),
        "shuffled spawn order"
    );
    // Every 17th blade, from the whole range (so from every task of the runs above),
    // posed alone on one thread in one task (under 1,024 of them): the same bits.
    let picked: Vec<usize> = (0..blades.len()).step_by(17).collect();
    assert!(picked.len() < 1_024 && picked.last() > Some(&(blades.len() - 20)));
    let alone: Vec<_> = picked.iter().map(|&k| blades[k]).collect();
    let few = poses_of(&(0..alone.len()).collect::<Vec<_>>(), &alone, &times);
    for (j, &k) in picked.iter().enumerate() {
        assert_eq!(few[j], a[k], "blade {k}: one thread against several tasks");
    }
}

#[test]
fn changing_despawning_and_reparenting_while_running_leaves_nothing_stale() {
    let mut app = headless_app(1.0 / 60.0, GrassWindPlugin::default());
    app.insert_resource(GrassClock::Manual(2.0));
    let wind = app.world_mut().spawn(Wind::default()).id();
    let parent = app
        .world_mut()
        .spawn(Transform::from_xyz(5.0, 0.0, 0.0))
        .id();
    let a = app
        .world_mut()
        .spawn((Blade::new(1.0, 8), Transform::IDENTITY))
        .id();
    let b = app
        .world_mut()
        .spawn((Blade::new(1.0, 4), Transform::from_xyz(1.0, 0.0, 0.0)))
        .id();
    let flower = app.world_mut().spawn(BladeAttachment::tip(a)).id();
    app.update();
    let tip_of = |app: &App, e: Entity| {
        app.world()
            .get::<BladePose>(e)
            .and_then(BladePose::tip)
            .expect("posed")
    };
    let fresh = |app: &mut App, blade: Blade, at: Vec3| {
        // What a blade spawned anew with these values poses to, in a fresh app.
        let mut other = headless_app(1.0 / 60.0, GrassWindPlugin::default());
        let t = app
            .world()
            .resource::<GrassClock>()
            .seconds(0.0)
            .unwrap_or(0.0);
        other.insert_resource(GrassClock::Manual(t));
        for w in app
            .world_mut()
            .query::<(&Wind, Option<&GlobalTransform>)>()
            .iter(app.world())
        {
            let t = w.1.map_or(Transform::IDENTITY, |g| g.compute_transform());
            other.world_mut().spawn((w.0.clone(), t));
        }
        let e = other
            .world_mut()
            .spawn((blade, Transform::from_translation(at)))
            .id();
        other.update();
        other
            .world()
            .get::<BladePose>(e)
            .expect("posed")
            .joints()
            .to_vec()
    };

    // A blade changed: its pose follows at once, as a blade spawned so would.
    app.world_mut().get_mut::<Blade>(a).expect("a").segments = 3;
    app.update();
    let want = fresh(&mut app, Blade::new(1.0, 3), Vec3::ZERO);
    assert_eq!(
        app.world().get::<BladePose>(a).expect("posed").joints(),
        &want[..]
    );
    let at = app
        .world()
        .get::<GlobalTransform>(flower)
        .expect("placed")
        .translation();
    assert!(
        at.distance(tip_of(&app, a)) < 1e-6,
        "the attachment follows the changed blade"
    );

    // A wind changed: every pose follows.
    app.world_mut()
        .get_mut::<Wind>(wind)
        .expect("wind")
        .strength = 0.3;
    app.update();
    let want = fresh(&mut app, Blade::new(1.0, 4), Vec3::X);
    assert_eq!(
        app.world().get::<BladePose>(b).expect("posed").joints(),
        &want[..]
    );

    // Re-parented: the blade stands where its new parent puts it.
    app.world_mut().entity_mut(b).insert(ChildOf(parent));
    app.update();
    app.update();
    let want = fresh(&mut app, Blade::new(1.0, 4), Vec3::new(6.0, 0.0, 0.0));
    assert_eq!(
        app.world().get::<BladePose>(b).expect("posed").joints(),
        &want[..]
    );

    // The wind despawned and another spawned: the table is the new wind's.
    app.world_mut().despawn(wind);
    app.world_mut().spawn(Wind::steady(0.4));
    app.update();
    let want = fresh(&mut app, Blade::new(1.0, 3), Vec3::ZERO);
    assert_eq!(
        app.world().get::<BladePose>(a).expect("posed").joints(),
        &want[..]
    );

    // The blade despawned: its attachment goes with it; a blade respawned poses anew.
    app.world_mut().despawn(a);
    app.update();
    assert!(
        app.world().get_entity(flower).is_err(),
        "the attachment is despawned"
    );
    let again = app
        .world_mut()
        .spawn((Blade::new(0.8, 5), Transform::from_xyz(-2.0, 0.0, 0.0)))
        .id();
    app.update();
    let want = fresh(&mut app, Blade::new(0.8, 5), Vec3::new(-2.0, 0.0, 0.0));
    assert_eq!(
        app.world().get::<BladePose>(again).expect("posed").joints(),
        &want[..]
    );
    // No wind at all: every blade stands straight.
    let mut winds = app.world_mut().query_filtered::<Entity, With<Wind>>();
    let all: Vec<Entity> = winds.iter(app.world()).collect();
    for w in all {
        app.world_mut().despawn(w);
    }
    app.update();
    let joints = app
        .world()
        .get::<BladePose>(again)
        .expect("posed")
        .joints()
        .to_vec();
    for (i, j) in joints.iter().enumerate() {
        let want = Vec3::new(-2.0, 0.8 * i as f32 / 5.0, 0.0);
        assert!(j.distance(want) < 1e-6, "joint {i}: {j}, want {want}");
    }
}
