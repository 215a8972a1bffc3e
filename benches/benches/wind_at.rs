//! Gameplay's wind queries: `WindFrame::wind_at` at many points, with one global wind,
//! with spatial waves, and with a local radial wind on top.

use std::hint::black_box;

use bevy::prelude::*;
use bevy_grass_wind::headless::{GridOptions, grid_app};
use bevy_grass_wind::{Wind, WindFrame, WindRegion};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

const QUERIES: usize = 10_000;

fn wind_at(c: &mut Criterion) {
    let mut group = c.benchmark_group("wind_at");
    group.throughput(Throughput::Elements(QUERIES as u64));
    let points: Vec<Vec3> = (0..QUERIES)
        .map(|i| Vec3::new((i % 100) as f32 * 0.1, 0.0, (i / 100) as f32 * 0.1))
        .collect();
    let cases: [(&str, Vec<Wind>); 3] = [
        ("global", vec![]),
        ("waves", vec![Wind::default().with_wave_speed(5.0)]),
        (
            "waves_and_radial",
            vec![
                Wind::default().with_wave_speed(5.0),
                Wind::steady(1.0).with_region(WindRegion::sphere(8.0, 2.0).with_radial(true)),
            ],
        ),
    ];
    for (name, extra) in cases {
        // A field over the queried points: the wind tables cover the field.
        let mut app = grid_app(&GridOptions {
            blades: QUERIES,
            ..GridOptions::default()
        });
        for wind in extra {
            app.world_mut().spawn(wind);
        }
        app.update();
        let frame = app.world().resource::<WindFrame>();
        let t = frame.time();
        group.bench_with_input(BenchmarkId::new(name, QUERIES), &points, |b, points| {
            b.iter(|| {
                for p in points {
                    black_box(frame.wind_at(*p, black_box(t)));
                }
            });
        });
    }
    group.finish();
}

criterion_group!(benches, wind_at);
criterion_main!(benches);
