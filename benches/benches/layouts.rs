//! The same blades as one entity per segment with child `Transform`s and Bevy's
//! propagation, against this crate's one `BladePose` per blade.

use bevy_grass_wind::headless::{GridOptions, grid_app};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use grass_wind_benches::nodes::node_app;

fn layouts(c: &mut Criterion) {
    let mut group = c.benchmark_group("layouts");
    group.sample_size(20);
    let segments = 8u32;
    // At 1k and 10k the app's fixed cost per update (Bevy's executor waking its
    // threads) is a large share; 100k shows the layouts themselves.
    for blades in [1_000usize, 10_000, 100_000] {
        group.throughput(Throughput::Elements(blades as u64 * u64::from(segments)));
        let mut nodes = node_app(blades, segments);
        nodes.update();
        group.bench_function(BenchmarkId::new("entity_per_segment", blades), |b| {
            b.iter(|| nodes.update())
        });
        let mut poses = grid_app(&GridOptions {
            blades,
            segments,
            ..GridOptions::default()
        });
        poses.update();
        group.bench_function(BenchmarkId::new("blade_pose", blades), |b| {
            b.iter(|| poses.update())
        });
    }
    group.finish();
}

criterion_group!(benches, layouts);
criterion_main!(benches);
