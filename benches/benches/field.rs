//! GPU fields on the CPU, for a 200 m and a 4 km field at the sandbox meadow's density
//! (10M and 4G blades): building one (nothing per blade is made or stored, so only the
//! spec is checked), the blade nearest a point (made from the strata around it), making
//! one chunk's blades, the per-frame work of packing the winds (which does not grow with
//! the field: the shader makes and bends the blades), and a whole update of a Bevy app
//! drawing such a field (`frame`): every main-world system, from the clock to the
//! chunks' streaming and their frustum and distance culling, with a camera inside the
//! field. The app has no GPU (Bevy's `backends: None`), so the render world's extraction
//! is not in it.

use std::hint::black_box;

use bevy::prelude::*;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use grass_wind::gpu::GpuWinds;
use grass_wind::scatter::{FieldSpec, Ground};
use grass_wind::{WindModel, WindRegion, WindSet};

/// The sandbox's meadow density, over a square of side `side`.
fn spec(side: f32) -> FieldSpec {
    FieldSpec {
        half_size: Vec2::splat(side * 0.5),
        density: 250.0,
        chunk_size: 6.0,
        ..FieldSpec::default()
    }
}

/// The sides measured: a 200 m field and a 4 km one.
const SIDES: [f32; 2] = [200.0, 4000.0];

fn field(c: &mut Criterion) {
    let mut group = c.benchmark_group("field");
    group.sample_size(10);
    let hills = |p: Vec2| 0.3 * (p.x * 0.2).sin() * (p.y * 0.15).cos();
    for side in SIDES {
        let spec = spec(side);
        let name = format!("{side}m");
        // Building a field: nothing per blade is made, so only the spec is checked.
        group.bench_with_input(BenchmarkId::new("build", &name), &spec, |b, spec| {
            b.iter(|| {
                let spec = black_box(spec);
                black_box((spec.validate().is_ok(), spec.grid(), spec.strata()))
            });
        });
        // The blade nearest a point, from the strata around it.
        let mut k = 0u32;
        group.bench_with_input(
            BenchmarkId::new("nearest_blade", &name),
            &spec,
            |b, spec| {
                b.iter(|| {
                    k = k.wrapping_add(1);
                    let t = k as f32 * 0.618_034;
                    let p = Vec2::new(t.sin(), (t * 1.3).cos()) * side * 0.45;
                    black_box(spec.nearest(p, Vec3::ZERO, &Ground::Flat, &|_| 1.0))
                });
            },
        );
    }
    // Making one chunk's blades on the CPU (what a query of a whole chunk costs).
    let spec = spec(200.0);
    group.throughput(Throughput::Elements(u64::from(spec.blades_per_chunk())));
    group.bench_function("chunk_flat", |b| {
        b.iter(|| black_box(spec.chunk((3, 4), Vec3::ZERO, &Ground::Flat)))
    });
    group.bench_function("chunk_hills", |b| {
        b.iter(|| black_box(spec.chunk((3, 4), Vec3::ZERO, &Ground::Heights(&hills))))
    });
    // The per-frame upload of a field: the winds alone, whatever its size.
    let mut set = WindSet::default();
    let half = spec.half_size;
    let t = 86_400.0;
    let waves = WindModel::default().with_wave_speed(6.0);
    let range = waves.resolve(Vec3::ZERO).expect("a wind").felt_time_range(
        Vec3::new(-half.x, 0.0, -half.y),
        Vec3::new(half.x, 0.0, half.y),
        t,
    );
    set.push(&waves, Vec3::ZERO, range).expect("a wind");
    set.push(
        &WindModel::default().with_region(WindRegion::sphere(1.0, 0.5).with_radial(true)),
        Vec3::new(1.0, 0.0, 1.0),
        (t, t),
    )
    .expect("a wind");
    let mut packed = GpuWinds::default();
    group.throughput(Throughput::Elements(1));
    group.bench_function("frame_winds", |b| {
        b.iter(|| {
            packed.repack(black_box(&set), t);
            black_box((
                packed.wind_bytes(),
                packed.layer_bytes(),
                packed.hash_bytes(),
            ))
        });
    });
    group.finish();
}

/// A Bevy app without a GPU drawing a square field of side `side` at the meadow's
/// density, with the sandbox's level of detail and fade, seen by a camera inside it.
fn frame_app(side: f32) -> App {
    use bevy::render::RenderPlugin;
    use bevy::render::settings::WgpuSettings;
    use bevy::time::TimeUpdateStrategy;
    use bevy::window::ExitCondition;
    use bevy_grass_wind::field::{FieldLod, FieldStream, GrassField, GrassFieldPlugin};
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
    let spec = spec(side);
    app.world_mut().spawn((
        Camera3d::default(),
        Transform::from_xyz(0.0, 3.0, 0.0).looking_at(Vec3::new(0.0, 0.0, -30.0), Vec3::Y),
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
    let chunks: usize = world
        .query::<&FieldStream>()
        .iter(world)
        .map(|s| s.chunk_count())
        .sum();
    assert!(chunks > 100, "{chunks} chunks drawn");
    app
}

fn frame(c: &mut Criterion) {
    let mut group = c.benchmark_group("frame");
    group.sample_size(20);
    for side in SIDES {
        let mut app = frame_app(side);
        group.bench_function(BenchmarkId::new("update", format!("{side}m")), |b| {
            b.iter(|| app.update())
        });
    }
    group.finish();
}

criterion_group!(benches, field, frame);
criterion_main!(benches);
