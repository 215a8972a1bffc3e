//! The render feature's CPU work per tick: rewriting the patch meshes from the blades'
//! poses, for 1k and 10k blades. A headless app without a GPU: the plugin alone against
//! the plugin and the mesh rewrite, so the difference is the meshes' cost.

use bevy::prelude::*;
use bevy_grass_wind::patch::{GrassPatch, GrassPatchPlugin, Scatter};
use bevy_grass_wind::prelude::*;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

fn field_app(blades: usize, meshes: bool) -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        TransformPlugin,
        AssetPlugin::default(),
        GrassWindPlugin::default(),
    ))
    .init_asset::<Mesh>()
    .init_asset::<StandardMaterial>();
    if meshes {
        app.add_plugins(GrassPatchPlugin);
    }
    app.world_mut().spawn(Wind::default());
    let patch = app.world_mut().spawn(GrassPatch::default()).id();
    let scatter = Scatter {
        count: blades,
        segments: 8..=8,
        half_size: Vec2::splat((blades as f32).sqrt() * 0.05),
        ..Scatter::default()
    };
    let mut commands = app.world_mut().commands();
    scatter.spawn(&mut commands, patch, Vec3::ZERO);
    app.world_mut().flush();
    app.finish();
    app.cleanup();
    app.update();
    app
}

fn render(c: &mut Criterion) {
    let mut group = c.benchmark_group("render");
    group.sample_size(20);
    for blades in [1_000usize, 10_000] {
        group.throughput(Throughput::Elements(blades as u64 * 8));
        for (name, meshes) in [("poses_only", false), ("poses_and_meshes", true)] {
            let mut app = field_app(blades, meshes);
            group.bench_function(BenchmarkId::new(name, blades), |b| b.iter(|| app.update()));
        }
    }
    group.finish();
}

criterion_group!(benches, render);
criterion_main!(benches);
