//! Trampling: a tick of 1,000 tramplers of radius 0.5 m (the map alone, and a whole
//! `App::update` with them as entities), and the cost of posing trampled blades against
//! untrampled ones in a full update of 10k blades of 8 segments: no map, a map whose
//! cells lie away from the blades, and every blade trampled.

use std::hint::black_box;

use bevy::prelude::*;
use bevy_grass_wind::Solver;
use bevy_grass_wind::grass_wind::trample::{TrampleCells, TrampleParams};
use bevy_grass_wind::headless::{GridOptions, grid_app};
use bevy_grass_wind::trample::{GrassTrampler, TrampleSettings};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

/// Where trampler `i` is at tick `n`: spread over 100 m × 100 m, walking at 1.2 m/s.
fn walker(i: usize, n: u32) -> Vec2 {
    let start = Vec2::new((i % 32) as f32 * 3.1, (i / 32) as f32 * 3.1);
    let heading = Vec2::from_angle(i as f32 * 0.7);
    start + heading * (n as f32 * 0.02)
}

fn stamping(c: &mut Criterion) {
    let mut group = c.benchmark_group("trample");
    group.throughput(Throughput::Elements(1_000));
    group.bench_function("stamp_1000_tramplers_map", |b| {
        let mut map = TrampleCells::new(TrampleParams::default()).expect("defaults");
        let mut n = 0u32;
        b.iter(|| {
            let t = f64::from(n) / 60.0;
            for i in 0..1_000 {
                map.stamp(walker(i, n), walker(i, n + 1), 0.5, 1.0, t);
            }
            map.sweep(t);
            n += 1;
            black_box(map.len())
        });
    });

    #[derive(Component)]
    struct Index(usize);
    fn walk(mut tramplers: Query<(&Index, &mut Transform)>, mut n: Local<u32>) {
        *n += 1;
        for (index, mut transform) in &mut tramplers {
            let at = walker(index.0, *n);
            transform.translation = Vec3::new(at.x, 0.0, at.y);
        }
    }
    for tramplers in [0usize, 1_000] {
        let mut app = grid_app(&GridOptions {
            blades: 0,
            ..GridOptions::default()
        });
        app.add_systems(Update, walk);
        for i in 0..tramplers {
            app.world_mut().spawn((
                Index(i),
                GrassTrampler {
                    radius: 0.5,
                    strength: 1.0,
                },
                Transform::default(),
            ));
        }
        app.update();
        group.bench_function(BenchmarkId::new("app_update_tramplers", tramplers), |b| {
            b.iter(|| app.update())
        });
    }
    group.finish();
}

fn poses(c: &mut Criterion) {
    let mut group = c.benchmark_group("trample_pose");
    group.sample_size(20);
    let blades = 10_000;
    group.throughput(Throughput::Elements(blades as u64 * 8));
    // The grid is 10 m square, 0.1 m apart, from the origin.
    for (name, trampler) in [
        ("untrampled", None),
        ("map_elsewhere", Some(Vec3::new(500.0, 0.0, 500.0))),
        ("all_trampled", Some(Vec3::new(5.0, 0.0, 5.0))),
    ] {
        for (solver_name, solver) in [("fast", Solver::Fast), ("reference", Solver::Reference)] {
            let mut app = grid_app(&GridOptions {
                blades,
                solver,
                ..GridOptions::default()
            });
            if let Some(at) = trampler {
                // One stamp, which does not recover for the length of the bench, so
                // what is measured is the poses (every blade is posed again each tick
                // while the map holds cells), not the stamping.
                app.insert_resource(TrampleSettings {
                    recovery: 1e9,
                    ..TrampleSettings::default()
                });
                let stamp = app
                    .world_mut()
                    .spawn((
                        GrassTrampler {
                            radius: 9.0,
                            strength: 0.8,
                        },
                        Transform::from_translation(at),
                    ))
                    .id();
                app.update();
                app.world_mut().despawn(stamp);
            }
            app.update();
            group.bench_function(BenchmarkId::new(name, solver_name), |b| {
                b.iter(|| app.update())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, stamping, poses);
criterion_main!(benches);
