//! The model's solvers: the reference (f64, the formulas) against the fast one (f32,
//! polynomial), in lanes and per blade, for 4, 8, 16 and 32 segments a blade.
//!
//! - `reference`: the formulas in `f64`, joints in the bending plane;
//! - `fast_lanes`: [`solve_lanes`], the same in `f32` lanes;
//! - `fast_world_pose`: one blade at a time, world joints;
//! - `pose_lanes_*`: [`PoseLanes`], world joints eight blades at a time (what the
//!   plugin runs), with each instruction set this CPU has.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::{DVec2, Quat, Vec3};
use grass_wind::batch::{FastBlade, LANES, PoseLanes, Simd, influence_coefficients, solve_lanes};
use grass_wind::{BendPlane, Influence, WindNoise};
use grass_wind_benches::shapes;

const BLADES: usize = 100_000;

fn model(c: &mut Criterion) {
    let omega = WindNoise::default().omega(1.25);
    let mut group = c.benchmark_group("model");
    group.sample_size(20);
    for segments in [4u32, 8, 16, 32] {
        let blades = shapes(BLADES, segments);
        group.throughput(Throughput::Elements(BLADES as u64 * u64::from(segments)));

        let mut joints = vec![DVec2::ZERO; segments as usize + 1];
        group.bench_with_input(
            BenchmarkId::new("reference", segments),
            &blades,
            |b, blades| {
                b.iter(|| {
                    for blade in blades {
                        blade.reference_joints_into(black_box(omega), &mut joints);
                        black_box(&joints);
                    }
                });
            },
        );

        let coefficients = influence_coefficients(Influence::Linear, segments);
        let bends: Vec<f32> = blades
            .iter()
            .map(|b| b.stiffness() * omega as f32)
            .collect();
        let lengths: Vec<f32> = blades.iter().map(|b| b.segment_length()).collect();
        let mut xs = vec![0.0f32; BLADES * segments as usize];
        let mut ys = xs.clone();
        group.bench_with_input(BenchmarkId::new("fast_lanes", segments), &(), |b, ()| {
            b.iter(|| {
                solve_lanes(&coefficients, black_box(&bends), &lengths, &mut xs, &mut ys);
                black_box((&xs, &ys));
            });
        });

        let fast: Vec<FastBlade> = blades.iter().map(FastBlade::new).collect();
        let plane = BendPlane::new(Quat::IDENTITY, Vec3::X * omega as f32);
        let mut world = vec![Vec3::ZERO; segments as usize + 1];
        group.bench_with_input(
            BenchmarkId::new("fast_world_pose", segments),
            &(),
            |b, ()| {
                b.iter(|| {
                    for blade in &fast {
                        blade.world_pose_with(Vec3::ZERO, black_box(&plane), |i, end, _| {
                            world[i + 1] = end;
                        });
                        black_box(&world);
                    }
                });
            },
        );

        let (up, x_axis) = BendPlane::axes(Quat::IDENTITY);
        let wind = Vec3::X * omega as f32;
        let mut world = vec![[Vec3::ZERO; LANES]; segments as usize];
        for simd in [Simd::Baseline, Simd::Avx2, Simd::Avx512] {
            if !simd.is_available() {
                continue;
            }
            let name = format!("pose_lanes_{simd:?}").to_lowercase();
            let mut lanes = PoseLanes::new();
            group.bench_with_input(BenchmarkId::new(name, segments), &(), |b, ()| {
                b.iter(|| {
                    for window in fast.chunks(LANES) {
                        lanes.clear();
                        for blade in window {
                            lanes.push(blade, Vec3::ZERO, up, x_axis, black_box(wind));
                        }
                        lanes.pose_with_simd(simd, window[0].coefficients(), |first, block| {
                            for (out, segment) in world[first..].iter_mut().zip(block) {
                                for (lane, joint) in out.iter_mut().enumerate() {
                                    *joint = segment.end(lane);
                                }
                            }
                        });
                        black_box(&world);
                    }
                });
            });
        }
    }
    group.finish();
}

criterion_group!(benches, model);
criterion_main!(benches);
