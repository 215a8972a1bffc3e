//! A full update of the headless app (the plugin and Bevy's own systems) with 1k, 10k
//! and 100k blades of 8 segments, with each solver.

use bevy_grass_wind::Solver;
use bevy_grass_wind::headless::{GridOptions, grid_app};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

fn plugin(c: &mut Criterion) {
    let mut group = c.benchmark_group("plugin");
    group.sample_size(20);
    for blades in [1_000usize, 10_000, 100_000] {
        group.throughput(Throughput::Elements(blades as u64 * 8));
        for (name, solver) in [("fast", Solver::Fast), ("reference", Solver::Reference)] {
            let mut app = grid_app(&GridOptions {
                blades,
                solver,
                ..GridOptions::default()
            });
            app.update();
            group.bench_function(BenchmarkId::new(name, blades), |b| b.iter(|| app.update()));
        }
    }
    group.finish();
}

criterion_group!(benches, plugin);
criterion_main!(benches);
