//! Determinism: the same paths give the same map and poses, bit for bit, whatever the
//! order of spawning or the threads of the compute pool.

use super::*;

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
    const NAME: &str =
        "trample::determinism::the_same_paths_give_the_same_map_and_poses_on_one_thread_or_four";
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
