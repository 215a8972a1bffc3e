//! Property tests: the invariants of the model hold for any valid input.

use glam::{DVec2, Quat, Vec3};
use grass_wind::{BladeShape, Influence, NoiseLayer, WindNoise, WindTable, noise, wind_value};
use proptest::prelude::*;

fn influence() -> impl Strategy<Value = Influence> {
    prop_oneof![
        Just(Influence::Linear),
        (0.1f32..6.0).prop_map(Influence::Power),
        (0.1f32..6.0).prop_map(Influence::PowerPlusLinear),
    ]
}

fn blade() -> impl Strategy<Value = BladeShape> {
    (0.01f32..50.0, 1u32..=64, influence(), 0.05f32..=1.0).prop_map(|(h, n, i, k)| {
        BladeShape::from_parts(h, n, i, k).expect("strategy gives valid blades")
    })
}

fn time() -> impl Strategy<Value = f64> {
    prop_oneof![-1e4f64..1e4, -1e4f64..1e7]
}

fn bend_at(t: f64, strength: f64) -> f64 {
    wind_value(WindNoise::default().omega(t), 0.0, strength)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn root_is_fixed_and_segments_keep_their_length(b in blade(), t in time(), s in 0.0f64..=1.0) {
        let joints = b.reference_joints(bend_at(t, s));
        prop_assert_eq!(joints.len(), b.segments() as usize + 1);
        prop_assert_eq!(joints[0], DVec2::ZERO);
        let length = f64::from(b.height()) / f64::from(b.segments());
        for w in joints.windows(2) {
            let seg = (w[1] - w[0]).length();
            prop_assert!((seg - length).abs() <= 1e-9 * length, "segment {} vs L {}", seg, length);
        }
    }

    #[test]
    fn no_part_of_a_blade_goes_below_its_root(b in blade(), t in time(), s in 0.0f64..=1.0) {
        let joints = b.reference_joints(bend_at(t, s));
        for w in joints.windows(2) {
            prop_assert!(w[1].y >= w[0].y, "{} then {}", w[0], w[1]);
        }
    }

    #[test]
    fn no_wind_is_a_vertical_line(b in blade()) {
        let joints = b.reference_joints(0.0);
        let h = f64::from(b.height());
        for (i, j) in joints.iter().enumerate() {
            prop_assert_eq!(j.x, 0.0);
            let want = h * i as f64 / f64::from(b.segments());
            prop_assert!((j.y - want).abs() <= 1e-9 * h);
        }
    }

    #[test]
    fn angles_depend_only_on_their_inputs(b in blade(), t in time(), other in time(), s in 0.0f64..=1.0) {
        let first = b.reference_joints(bend_at(t, s));
        let _ = b.reference_joints(bend_at(other, s));
        let again = b.reference_joints(bend_at(t, s));
        prop_assert_eq!(first, again);
        for i in 1..=b.segments() {
            let a = b.angle(i, bend_at(t, s));
            prop_assert!(a.abs() <= core::f64::consts::FRAC_PI_2);
        }
    }

    #[test]
    fn omega_stays_in_range_for_any_layers(
        layers in prop::collection::vec((-2.0f64..2.0, 0.01f64..10.0), 0..6),
        t in time(),
    ) {
        let wind = WindNoise {
            layers: layers.iter().map(|&(w, s)| NoiseLayer::new(w, s).expect("valid")).collect(),
        };
        let w = wind.omega(t);
        prop_assert!((-1.0..=1.0).contains(&w), "ω = {}", w);
    }

    #[test]
    fn weights_within_one_need_no_clamp(
        a in -1.0f64..1.0, t in time(), s1 in 0.05f64..3.0, s2 in 0.05f64..3.0,
    ) {
        let b = (1.0 - a.abs()) * 0.999;
        let sum = a * noise(t, s1) + b * noise(t, s2);
        prop_assert!(sum.abs() <= 1.0);
    }

    #[test]
    fn noise_is_continuous_and_flat_at_step_boundaries(j in -100_000i64..10_000_000, step in 0.05f64..5.0) {
        let t = j as f64 * step;
        let eps = 1e-7 * step.max(1.0);
        let before = noise(t - eps, step);
        let at = noise(t, step);
        let after = noise(t + eps, step);
        // A jump would show as a difference of order 1; a slope as one of order eps.
        prop_assert!((at - before).abs() < 1e-6, "left jump {} → {}", before, at);
        prop_assert!((after - at).abs() < 1e-6, "right jump {} → {}", at, after);
        // Zero slope: the difference quotient on both sides is small compared with the
        // largest slope the noise can have, 1.5 · 2 / step.
        let slope_limit = 1e-3 * 3.0 / step;
        prop_assert!(((after - at) / eps).abs() < slope_limit);
        prop_assert!(((at - before) / eps).abs() < slope_limit);
    }

    #[test]
    fn table_gives_the_direct_values(t0 in time(), span in 0.0f64..30.0, k in 0.0f64..1.0) {
        let wind = WindNoise::default();
        let mut table = WindTable::default();
        table.rebuild(&wind, t0, t0 + span);
        let t = t0 + k * span;
        prop_assert_eq!(table.omega(t), wind.omega(t));
        prop_assert_eq!(table.omega(t + 100.0), wind.omega(t + 100.0));
    }

    #[test]
    fn world_pose_keeps_root_lengths_and_stays_above_the_root(
        b in blade(), t in time(), yaw in -3.2f32..3.2, tilt in -1.0f32..1.0,
        dx in -1.0f32..1.0, dz in -1.0f32..1.0, x in -100.0f32..100.0, z in -100.0f32..100.0,
    ) {
        let rotation = Quat::from_rotation_y(yaw) * Quat::from_rotation_x(tilt);
        let wind = grass_wind::combine([Vec3::new(dx, 0.0, dz) * bend_at(t, 1.0) as f32]);
        let n = b.segments() as usize;
        let (mut joints, mut rotations) = (vec![Vec3::ZERO; n + 1], vec![Quat::IDENTITY; n]);
        let root = Vec3::new(x, 0.5, z);
        b.reference_world_pose(root, rotation, wind, &mut joints, &mut rotations);
        prop_assert_eq!(joints[0], root);
        let up = rotation * Vec3::Y;
        let l = b.segment_length();
        for w in joints.windows(2) {
            let seg = w[1] - w[0];
            prop_assert!((seg.length() - l).abs() <= 1e-4 * l.max(1.0));
            prop_assert!(seg.dot(up) >= -1e-5 * l.max(1.0));
        }
    }
}

mod fast {
    use super::*;
    use grass_wind::BendPlane;
    use grass_wind::batch::{
        FastBlade, LANES, PoseLanes, SEGMENT_ERROR_BOUND, Simd, influence_coefficients, solve_lanes,
    };

    /// A blade of the lanes' curve and N, placed: height, stiffness, root, yaw, tilt and
    /// its wind (zero for some, to cover blades standing straight).
    type Placed = (f32, f32, Vec3, f32, f32, Vec3);

    fn placed() -> impl Strategy<Value = Placed> {
        (
            0.01f32..20.0,
            0.05f32..=1.0,
            (-500.0f32..500.0, -5.0f32..5.0, -500.0f32..500.0),
            -3.2f32..3.2,
            -0.8f32..0.8,
            prop_oneof![
                Just(Vec3::ZERO),
                (-1.0f32..1.0, -0.3f32..0.3, -1.0f32..1.0)
                    .prop_map(|(x, y, z)| { grass_wind::combine([Vec3::new(x, y, z)]) }),
            ],
        )
            .prop_map(|(h, k, (x, y, z), yaw, tilt, wind)| {
                (h, k, Vec3::new(x, y, z), yaw, tilt, wind)
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        #[test]
        fn fast_world_pose_is_held_to_the_reference(
            b in blade(), t in time(), yaw in -3.2f32..3.2, tilt in -0.8f32..0.8,
            dx in -1.0f32..1.0, dz in -1.0f32..1.0, x in -100.0f32..100.0, z in -100.0f32..100.0,
        ) {
            let rotation = Quat::from_rotation_y(yaw) * Quat::from_rotation_x(tilt);
            let wind = grass_wind::combine([Vec3::new(dx, 0.0, dz) * bend_at(t, 1.0) as f32]);
            let n = b.segments() as usize;
            let root = Vec3::new(x, 0.0, z);
            let (mut joints, mut rotations) = (vec![Vec3::ZERO; n + 1], vec![Quat::IDENTITY; n]);
            b.reference_world_pose(root, rotation, wind, &mut joints, &mut rotations);
            let fast = FastBlade::new(&b);
            let plane = BendPlane::new(rotation, wind);
            let l = b.segment_length();
            // Segment steps within the bound each; f32 positions add their own rounding
            // of the root's magnitude.
            let tol = |i: usize| SEGMENT_ERROR_BOUND * l * i as f32 + 2e-7 * (root.length() + b.height()) * 4.0;
            let mut count = 0;
            fast.world_pose_with(root, &plane, |i, end, step| {
                let rot = plane.segment_rotation(rotation, step);
                let d = (end - joints[i + 1]).abs().max_element();
                assert!(d <= tol(i + 1), "joint {}: {} vs {} ({d})", i + 1, end, joints[i + 1]);
                for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
                    let (got, want) = (rot * axis, rotations[i] * axis);
                    assert!((got - want).length() < 4e-6, "segment {i}: {axis} → {got} vs {want}");
                }
                count += 1;
            });
            prop_assert_eq!(count, n);
        }

        #[test]
        fn pose_lanes_give_each_blade_the_bits_it_gets_alone_and_stay_within_the_bound(
            blades in prop::collection::vec(placed(), 1..=LANES), n in 1u32..=40, curve in influence(),
        ) {
            let coefficients = influence_coefficients(curve, n);
            let mut lanes = PoseLanes::new();
            let mut alone = Vec::new();
            for &(h, k, root, yaw, tilt, wind) in &blades {
                let shape = BladeShape::from_parts(h, n, curve, k).expect("valid");
                let fast = FastBlade::new(&shape);
                let rotation = Quat::from_rotation_y(yaw) * Quat::from_rotation_x(tilt);
                let (up, x_axis) = BendPlane::axes(rotation);
                let lane = lanes.push(&fast, root, up, x_axis, wind);
                prop_assert_eq!(lane, Some(alone.len()));
                // The blade alone, by the single-blade kernel and by the reference.
                let plane = BendPlane::from_axes(up, x_axis, wind);
                let mut fast_out = Vec::new();
                fast.world_pose_with(root, &plane, |_, end, step| fast_out.push((end, step)));
                let mut reference = Vec::new();
                shape.reference_world_pose_with(root, &plane, |_, end, step| reference.push((end, step)));
                alone.push((shape, fast_out, reference));
            }
            prop_assert_eq!(lanes.len(), blades.len());
            prop_assert_eq!(lanes.is_full(), blades.len() == LANES);
            for simd in [Simd::Baseline, Simd::Avx2, Simd::Avx512] {
                let mut segments = 0;
                lanes.pose_with_simd(simd, &coefficients, |first, block| {
                    assert_eq!(first, segments);
                    for (k, segment) in block.iter().enumerate() {
                    let i = first + k;
                    for (lane, (shape, fast_out, reference)) in alone.iter().enumerate() {
                        let (end, step) = (segment.end(lane), segment.step(lane));
                        // Bit for bit the single-blade kernel, whatever the instruction set.
                        assert_eq!((end, step), fast_out[i], "{simd:?}, lane {lane}, segment {i}");
                        let l = shape.segment_length();
                        let (want_end, want_step) = reference[i];
                        let tol = SEGMENT_ERROR_BOUND * l * (i + 1) as f32
                            + 2e-7 * (blades[lane].2.length() + shape.height()) * 4.0;
                        assert!((end - want_end).abs().max_element() <= tol, "joint {}: {end} vs {want_end}", i + 1);
                        assert!((step - want_step).abs().max_element() <= SEGMENT_ERROR_BOUND);
                    }
                    segments += 1;
                    }
                });
                prop_assert_eq!(segments, n as usize);
            }
        }

        #[test]
        fn lanes_are_held_to_the_reference(
            shapes in prop::collection::vec((0.01f32..10.0, 0.05f32..=1.0), 1..20),
            n in 1u32..=64, curve in influence(), t in time(),
        ) {
            let w = bend_at(t, 1.0);
            let c = influence_coefficients(curve, n);
            let blades: Vec<BladeShape> = shapes
                .iter()
                .map(|&(h, k)| BladeShape::from_parts(h, n, curve, k).expect("valid"))
                .collect();
            let bends: Vec<f32> = blades.iter().map(|b| b.stiffness() * w as f32).collect();
            let lengths: Vec<f32> = blades.iter().map(BladeShape::segment_length).collect();
            let mut xs = vec![0.0; n as usize * blades.len()];
            let mut ys = xs.clone();
            solve_lanes(&c, &bends, &lengths, &mut xs, &mut ys);
            for (bi, b) in blades.iter().enumerate() {
                let want = b.reference_joints(w);
                let l = f64::from(b.segment_length());
                for (i, joint) in want.iter().enumerate().skip(1) {
                    let k = (i - 1) * blades.len() + bi;
                    let tol = f64::from(SEGMENT_ERROR_BOUND) * l * i as f64 + 1e-7 * f64::from(b.height());
                    prop_assert!((f64::from(xs[k]) - joint.x).abs() <= tol, "x of joint {}", i);
                    prop_assert!((f64::from(ys[k]) - joint.y).abs() <= tol, "y of joint {}", i);
                }
            }
        }
    }
}
