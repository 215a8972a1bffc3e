//! The trample records' uploads: only the cells that changed each tick, window settings
//! out of range refused, and the GPU's buffer the CPU's copy after every change.

use super::*;

/// Mean and largest bytes a tick uploads for the trample map with `walkers` tramplers of
/// `radius` walking at `speed` m/s about one camera, over `ticks` ticks.
fn upload_per_tick(walkers: usize, radius: f32, speed: f32, ticks: u32) -> (f64, usize, usize) {
    let mut app = crate::gpu::shader_app(0.0);
    app.world_mut()
        .spawn((Camera3d::default(), Transform::from_xyz(0.0, 3.0, 0.0)));
    let side = (walkers as f32).sqrt().ceil() as usize;
    let entities: Vec<(Entity, Vec2, Vec2)> = (0..walkers)
        .map(|n| {
            // Spread over 50 m, each walking its own way.
            let at = Vec2::new((n % side) as f32, (n / side) as f32) / side as f32 * 50.0
                - Vec2::splat(25.0);
            let angle = n as f32 * 2.399;
            let velocity = Vec2::new(angle.cos(), angle.sin()) * speed;
            let e = app
                .world_mut()
                .spawn((
                    GrassTrampler {
                        radius,
                        strength: 1.0,
                    },
                    Transform::from_xyz(at.x, 0.0, at.y),
                ))
                .id();
            (e, at, velocity)
        })
        .collect();
    let (mut total, mut largest) = (0usize, 0usize);
    for tick in 0..ticks {
        let t = f64::from(tick) * STEP;
        for &(e, at, velocity) in &entities {
            // Back and forth, so trails stay in the window.
            let phase = (t as f32 * speed / 10.0).sin() * 10.0 / speed.max(1e-3);
            let here = at + velocity * phase;
            app.world_mut()
                .entity_mut(e)
                .insert(Transform::from_xyz(here.x, 0.0, here.y));
        }
        app.insert_resource(GrassClock::Manual(t));
        app.update();
        if tick >= 60 {
            let upload = app.world().resource::<FieldTrample>().last_upload;
            total += upload;
            largest = largest.max(upload);
        }
    }
    let buffer = app.world().resource::<FieldTrample>().gpu_bytes();
    (total as f64 / f64::from(ticks - 60), largest, buffer)
}

#[test]
fn a_tick_uploads_only_the_cells_that_changed() {
    // Nothing trampled: nothing uploaded.
    let (mean, largest, _) = upload_per_tick(0, 0.35, 6.6, 120);
    assert_eq!((mean, largest), (0.0, 0));
    // The sandbox's walker: radius 0.35 m at 6.6 m/s.
    let (walker, walker_max, buffer) = upload_per_tick(1, 0.35, 6.6, 360);
    // A thousand tramplers of radius 0.5 m at 1.5 m/s.
    let (crowd, crowd_max, _) = upload_per_tick(1000, 0.5, 1.5, 240);
    println!(
        "trample upload a tick: walker {walker:.0} B (at most {walker_max}), 1,000 tramplers \
         {crowd:.0} B (at most {crowd_max}); the GPU's copy is {buffer} B"
    );
    assert!(walker > 0.0 && crowd > walker);
    // Far less than the whole copy, every tick.
    assert!(walker_max * 100 < buffer, "{walker_max} of {buffer}");
    assert!(crowd_max * 4 < buffer, "{crowd_max} of {buffer}");
}

#[test]
fn window_settings_out_of_range_are_refused_and_the_copy_kept() {
    let mut app = crate::gpu::shader_app(0.0);
    app.world_mut()
        .spawn((Camera3d::default(), Transform::default()));
    app.world_mut().spawn((
        GrassTrampler {
            radius: 0.5,
            strength: 1.0,
        },
        Transform::default(),
    ));
    app.update();
    let size = app.world().resource::<FieldTrample>().gpu_bytes();
    for bad in [
        FieldTrampleSettings {
            window_cells: 0,
            cameras: 1,
        },
        FieldTrampleSettings {
            window_cells: u32::MAX,
            cameras: 1,
        },
        FieldTrampleSettings {
            window_cells: 64,
            cameras: 100,
        },
    ] {
        app.insert_resource(bad);
        app.update();
        let trample = app.world().resource::<FieldTrample>();
        assert_eq!(trample.gpu_bytes(), size, "{bad:?} kept the copy");
        assert!(
            trample.records().iter().any(|r| r[2] != 0),
            "the trail is kept"
        );
    }
    // A good one takes a new copy, the trail in it.
    app.insert_resource(FieldTrampleSettings {
        window_cells: 64,
        cameras: 1,
    });
    app.update();
    let trample = app.world().resource::<FieldTrample>();
    assert_eq!(trample.records().len(), 64 * 64);
    assert!(
        trample.records().iter().any(|r| r[2] != 0),
        "the trail is copied"
    );
}

/// The trample buffer the field pass reads, read back from the real render world, against
/// the copy the main world says the GPU holds: equal after a trail is stamped, after the
/// windows change size (2 × 256² cells to 3 × 128²), and after a change that keeps the
/// buffer's byte size (256² × 2 to 128² × 8 cells), where the old buffer is reused and
/// must not keep the old trail's records.
#[test]
fn the_gpu_trample_buffer_is_the_cpus_copy_after_every_settings_change() {
    use crate::common::render_env::{NO_DRIVER, not_run, vulkan_driver};
    use bevy_grass_wind::field::FieldPassSettings;
    if !vulkan_driver() {
        return not_run(
            "gpu_trample::uploads::the_gpu_trample_buffer_is_the_cpus_copy_after_every_settings_change",
            NO_DRIVER,
        );
    }
    let (mut app, _camera, _field) =
        crate::field_cull::app_with(FieldPassSettings::default(), None);
    let walker = app
        .world_mut()
        .spawn((
            GrassTrampler::default(),
            Transform::from_xyz(-1.0, 0.0, 0.5),
        ))
        .id();
    let mut t = 2.0;
    let mut step = |app: &mut App, n: u32| {
        for _ in 0..n {
            t += STEP;
            app.insert_resource(GrassClock::Manual(t));
            let x = (t - 2.0) as f32;
            app.world_mut()
                .entity_mut(walker)
                .insert(Transform::from_xyz(-1.0 + x, 0.0, 0.5));
            app.update();
        }
    };
    let check = |app: &mut App, what: &str| {
        let trample = app.world().resource::<FieldTrample>();
        let (handle, want) = (trample.buffer.clone(), trample.buffer_bytes());
        let want: Vec<u32> = want
            .chunks_exact(4)
            .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
            .collect();
        let got = crate::field_cull::read_words(app, &[handle]).remove(0);
        assert_eq!(got.len(), want.len(), "{what}: the buffer's size");
        let differ = got.iter().zip(&want).filter(|(a, b)| a != b).count();
        assert_eq!(
            differ, 0,
            "{what}: {differ} words differ from the CPU's copy"
        );
        let records = app.world().resource::<FieldTrample>().records();
        assert!(
            records.iter().any(|r| *r != [0u32; 8]),
            "{what}: the window holds the trail"
        );
    };
    step(&mut app, 30);
    check(&mut app, "stamped");
    for (settings, what) in [
        (
            FieldTrampleSettings {
                window_cells: 128,
                cameras: 3,
            },
            "a smaller buffer",
        ),
        (
            FieldTrampleSettings {
                window_cells: 256,
                cameras: 2,
            },
            "back to the defaults",
        ),
        (
            FieldTrampleSettings {
                window_cells: 128,
                cameras: 8,
            },
            "the same byte size",
        ),
    ] {
        let before = app.world().resource::<FieldTrample>().gpu_bytes();
        app.insert_resource(settings);
        step(&mut app, 3);
        let after = app.world().resource::<FieldTrample>().gpu_bytes();
        if what == "the same byte size" {
            assert_eq!(before, after, "{what}");
        }
        check(&mut app, what);
    }
}
