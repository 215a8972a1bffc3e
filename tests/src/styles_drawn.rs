//! Every shipped style drawn through the real renderer, offscreen: each draws grass that
//! the wind moves, and every two of them differ in at least a fifth of the picture at the
//! same camera and wind time.

use std::time::Duration;

use bevy::camera::RenderTarget;
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_grass_wind::field::{FieldSoil, FieldStyle, GrassField};
use bevy_grass_wind::prelude::*;
use grass_wind_tests::render_env::{NO_DRIVER, not_run, vulkan_driver};
use grass_wind_tests::{first_screenshot, render_target, windowless_plugins};

const WIDTH: u32 = 256;
const HEIGHT: u32 = 160;

/// The shipped styles: every `*.style.ron` in `assets/styles`, by name.
fn shipped() -> Vec<(String, FieldStyle)> {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/styles");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("the styles folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().ends_with(".style.ron"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|path| {
            let style = FieldStyle::load_file(&path).unwrap_or_else(|e| panic!("{e}"));
            (style.name.clone(), style)
        })
        .collect()
}

/// The share of pixels where two pictures differ by more than 12 (of 255) in a channel.
fn differing(a: &[u8], b: &[u8]) -> f32 {
    let n = a
        .chunks_exact(4)
        .zip(b.chunks_exact(4))
        .filter(|(p, q)| (0..3).any(|c| p[c].abs_diff(q[c]) > 12))
        .count();
    n as f32 / (WIDTH * HEIGHT) as f32
}

/// The share of a picture's pixels that are the sky's clear colour.
fn sky(data: &[u8]) -> f32 {
    let n = data
        .chunks_exact(4)
        .filter(|p| p[0] == 0 && p[1] == 0 && p[2] == 0)
        .count();
    n as f32 / (WIDTH * HEIGHT) as f32
}

#[test]
fn every_shipped_style_draws_moving_grass_and_every_two_differ_by_a_fifth() {
    let styles = shipped();
    assert!(styles.len() >= 12, "{} styles ship", styles.len());
    if !vulkan_driver() {
        return not_run(
            "every_shipped_style_draws_moving_grass_and_every_two_differ_by_a_fifth",
            NO_DRIVER,
        );
    }
    crate::common::init_pools();
    let mut app = App::new();
    app.add_plugins((windowless_plugins(), GrassWindPlugin::default()))
        .insert_resource(ClearColor(Color::BLACK))
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(
            16,
        )));
    let target = render_target(app.world_mut(), WIDTH, HEIGHT);
    app.finish();
    app.cleanup();
    let world = app.world_mut();
    world.spawn((
        Camera3d::default(),
        RenderTarget::Image(target.clone().into()),
        Transform::from_xyz(0.0, 1.6, 4.5).looking_at(Vec3::new(0.0, 0.2, 0.0), Vec3::Y),
    ));
    world.spawn((
        DirectionalLight::default(),
        Transform::from_xyz(4.0, 8.0, 2.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    world.spawn(Wind::default());
    let field = world.spawn(FieldSoil::default()).id();

    // Each style on the same 8 m field, drawn at wind time 3 s and at 3.4 s.
    let at = |app: &mut App, t: f64| {
        *app.world_mut().resource_mut::<GrassClock>() = GrassClock::Manual(t);
        // A few frames for the field to be built and its chunks drawn, then a picture.
        // (the first waits for the renderer's pipelines).
        first_screenshot(app, &target, 600, 8, |data| {
            (sky(data) < 0.95).then(|| data.to_vec())
        })
        .expect("the field draws")
    };
    let mut pictures = Vec::new();
    for (name, style) in &styles {
        let dressed = GrassField::from_style(Vec2::splat(8.0), style)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        app.world_mut().entity_mut(field).insert(dressed);
        let still = at(&mut app, 3.0);
        let later = at(&mut app, 3.4);
        let grass = 1.0 - sky(&still);
        let moved = differing(&still, &later);
        println!(
            "{name}: {:.1}% of the picture drawn, {:.1}% moved by 0.4 s of wind",
            grass * 100.0,
            moved * 100.0
        );
        assert!(grass > 0.3, "{name} draws {:.1}%", grass * 100.0);
        assert!(moved > 0.002, "{name}: a still picture");
        pictures.push((name.clone(), still));
    }
    let mut least = (1.0f32, String::new());
    for (i, (a, pa)) in pictures.iter().enumerate() {
        for (b, pb) in &pictures[i + 1..] {
            let d = differing(pa, pb);
            if d < least.0 {
                least = (d, format!("{a} and {b}"));
            }
            assert!(
                d >= 0.2,
                "{a} and {b} differ in {:.1}% of the picture",
                d * 100.0
            );
        }
    }
    println!(
        "the two styles most alike, {}, differ in {:.1}% of the picture",
        least.1,
        least.0 * 100.0
    );
}
