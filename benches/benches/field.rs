//! GPU fields on the CPU: the one-off build of a field (its blades from the seed, packed
//! for the GPU) for 10k, 100k and 1M blades, and the per-frame work, packing the winds,
//! which does not grow with the blades (the shader bends them).

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::{Vec2, Vec3};
use grass_wind::gpu::GpuWinds;
use grass_wind::scatter::{FieldSpec, Ground};
use grass_wind::{WindModel, WindRegion, WindSet};

fn spec(blades: usize) -> FieldSpec {
    let density = 250.0;
    FieldSpec {
        half_extents: Vec2::splat((blades as f32 / density).sqrt() * 0.5),
        density,
        chunk_size: 6.0,
        ..FieldSpec::default()
    }
}

fn field(c: &mut Criterion) {
    let mut group = c.benchmark_group("field");
    group.sample_size(10);
    let hills = |p: Vec2| 0.3 * (p.x * 0.2).sin() * (p.y * 0.15).cos();
    for blades in [10_000usize, 100_000, 1_000_000] {
        let spec = spec(blades);
        let built: usize = spec
            .chunks(Vec3::ZERO, &Ground::Flat)
            .iter()
            .map(|c| c.blades.len())
            .sum();
        group.throughput(Throughput::Elements(built as u64));
        group.bench_with_input(BenchmarkId::new("build_flat", blades), &spec, |b, spec| {
            b.iter(|| {
                let mut bytes = Vec::with_capacity(built * 32);
                for chunk in spec.chunks(Vec3::ZERO, &Ground::Flat) {
                    for blade in &chunk.blades {
                        blade.write_bytes(&mut bytes);
                    }
                }
                black_box(bytes)
            });
        });
        group.bench_with_input(BenchmarkId::new("build_hills", blades), &spec, |b, spec| {
            b.iter(|| black_box(spec.chunks(Vec3::ZERO, &Ground::Heights(&hills))));
        });
        // The per-frame upload of a field this size: the winds alone.
        let mut set = WindSet::default();
        let half = spec.half_extents;
        let t = 86_400.0;
        let waves = WindModel::default().with_wave_speed(6.0);
        let range = waves.resolve(Vec3::ZERO).expect("a wind").felt_time_range(
            Vec3::new(-half.x, 0.0, -half.y),
            Vec3::new(half.x, 0.0, half.y),
            t,
        );
        set.push(&waves, Vec3::ZERO, range).expect("a wind");
        set.push(
            &WindModel::default().with_region(WindRegion::sphere(1.0, 0.5).radial()),
            Vec3::new(1.0, 0.0, 1.0),
            (t, t),
        )
        .expect("a wind");
        let mut packed = GpuWinds::default();
        group.throughput(Throughput::Elements(1));
        group.bench_function(BenchmarkId::new("frame_winds", blades), |b| {
            b.iter(|| {
                packed.repack(black_box(&set), t);
                black_box((
                    packed.wind_bytes(),
                    packed.layer_bytes(),
                    packed.hash_bytes(),
                ))
            });
        });
    }
    group.finish();
}

criterion_group!(benches, field);
criterion_main!(benches);
