//! GPU fields on the CPU: the one-off build of a field (its blades from the seed, packed
//! for the GPU) for 10k, 100k and 1M blades; the per-frame work of packing the winds,
//! which does not grow with the blades (the shader bends them); and a whole update of a
//! Bevy app drawing such a field (`frame`): every main-world system, from the clock to
//! the chunks' frustum and distance culling, with a camera that sees the field. The app
//! has no GPU (Bevy's `backends: None`), so the render world's extraction is not in it.

use std::hint::black_box;

use bevy::prelude::*;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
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

/// A Bevy app without a GPU drawing a field of `blades` blades, with the sandbox's level
/// of detail and fade, seen by a camera from above its edge.
fn frame_app(blades: usize) -> App {
    use bevy::render::RenderPlugin;
    use bevy::render::settings::WgpuSettings;
    use bevy::time::TimeUpdateStrategy;
    use bevy::window::ExitCondition;
    use bevy_grass_wind::field::{FieldBlades, FieldLod, GrassField, GrassFieldPlugin};
    use bevy_grass_wind::prelude::*;

    let mut app = App::new();
    app.add_plugins(
        DefaultPlugins
            .set(RenderPlugin {
                render_creation: WgpuSettings {
                    backends: None,
                    ..default()
                }
                .into(),
                ..default()
            })
            .set(WindowPlugin {
                primary_window: None,
                exit_condition: ExitCondition::DontExit,
                ..default()
            })
            .disable::<bevy::log::LogPlugin>(),
    )
    .add_plugins((GrassWindPlugin::default(), GrassFieldPlugin))
    .insert_resource(TimeUpdateStrategy::ManualDuration(
        std::time::Duration::from_millis(16),
    ));
    let spec = spec(blades);
    let half = spec.half_extents.x;
    app.world_mut().spawn((
        Camera3d::default(),
        Transform::from_xyz(0.0, 12.0, half + 10.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    app.world_mut().spawn(Wind::default().with_wave_speed(6.0));
    app.world_mut().spawn(GrassField {
        spec,
        lod: Some(FieldLod {
            distance: 18.0,
            margin: 6.0,
            blades: 0.4,
            segments: 3,
        }),
        fade_start: Some(60.0),
        fade_distance: 20.0,
        ..GrassField::default()
    });
    app.finish();
    app.cleanup();
    app.update();
    let world = app.world_mut();
    let built: usize = world
        .query::<&FieldBlades>()
        .iter(world)
        .map(|b| b.blades.len())
        .sum();
    assert!(built >= blades * 9 / 10, "{built} blades built of {blades}");
    app
}

fn frame(c: &mut Criterion) {
    let mut group = c.benchmark_group("frame");
    group.sample_size(20);
    for blades in [10_000usize, 100_000, 1_000_000] {
        let mut app = frame_app(blades);
        group.bench_function(BenchmarkId::new("update", blades), |b| {
            b.iter(|| app.update())
        });
    }
    group.finish();
}

criterion_group!(benches, field, frame);
criterion_main!(benches);
