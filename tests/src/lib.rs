//! Helpers for the integration tests (and the sandbox's): headless apps, windowless
//! render apps, whether a driver is there. The oracle, the model written again from
//! docs/model.md's formulas, is the test binary's (`common`), so this library builds without
//! it.

/// The pages of `docs/`, each a doctest: every Rust block on them compiles (and those not
/// marked `no_run` run), so a page cannot show code the crates no longer take.
#[cfg(doctest)]
pub mod docs {
    #[doc = include_str!("../../docs/getting-started.md")]
    pub struct GettingStarted;
    #[doc = include_str!("../../docs/blades-and-winds.md")]
    pub struct BladesAndWinds;
    #[doc = include_str!("../../docs/fields.md")]
    pub struct Fields;
    #[doc = include_str!("../../docs/queries.md")]
    pub struct Queries;
    #[doc = include_str!("../../docs/trampling.md")]
    pub struct Trampling;
    #[doc = include_str!("../../docs/styles.md")]
    pub struct Styles;
    #[doc = include_str!("../../docs/panel.md")]
    pub struct Panel;
    #[doc = include_str!("../../docs/rendering.md")]
    pub struct Rendering;
    #[doc = include_str!("../../docs/performance.md")]
    pub struct Performance;
    #[doc = include_str!("../../docs/determinism.md")]
    pub struct Determinism;
    #[doc = include_str!("../../docs/multiplayer.md")]
    pub struct Multiplayer;
    #[doc = include_str!("../../docs/testing.md")]
    pub struct Testing;
    #[doc = include_str!("../../docs/cli.md")]
    pub struct Cli;
    #[doc = include_str!("../../docs/model.md")]
    pub struct Model;
}

use std::time::Duration;

use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;

/// World joints of an upright blade at `root` bent by `b` along the unit horizontal `d`.
pub fn joints_world(root: Vec3, d: Vec3, up: Vec3, joints: &[(f64, f64)]) -> Vec<Vec3> {
    joints
        .iter()
        .map(|&(x, y)| root + d * x as f32 + up * y as f32)
        .collect()
}

/// Asserts two joint lists agree to `tol` per coordinate.
pub fn assert_joints(got: &[Vec3], want: &[Vec3], tol: f32, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: joint count");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (*g - *w).abs().max_element() <= tol,
            "{what}: joint {i}: got {g}, want {w}"
        );
    }
}

/// The environment variable that sets the compute pool's threads (default 4).
pub const POOL_THREADS: &str = "GRASS_WIND_TEST_THREADS";

/// Starts Bevy's compute pool with four threads (or [`POOL_THREADS`]) unless something
/// started it already.
///
/// The pool is one per process and the first app to start it sets its size; every app
/// of these tests calls this first, so the plugin's parallel paths run whatever the
/// machine's cores or the order the tests run in.
pub fn init_pools() {
    let threads = std::env::var(POOL_THREADS)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(4);
    bevy::tasks::ComputeTaskPool::get_or_init(|| {
        bevy::tasks::TaskPoolBuilder::new()
            .num_threads(threads)
            .build()
    });
}

/// Runs the test `name` alone in a process of its own (this test binary again) whose
/// compute pool has `threads` threads, and returns what it printed; panics if it failed.
/// The test tells it is that process by [`alone_here`].
pub fn run_alone_on(name: &str, threads: usize) -> String {
    let out = std::process::Command::new(std::env::current_exe().expect("this test binary"))
        .args([name, "--exact", "--test-threads=1", "--nocapture"])
        .env("GRASS_WIND_TEST_ALONE", name)
        .env(POOL_THREADS, threads.to_string())
        .output()
        .expect("the test binary runs");
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && text.contains("1 passed"),
        "{name} failed or did not run on {threads} threads:\n{text}"
    );
    text
}

/// Whether this process was made by [`run_alone_on`] (or [`in_own_process`]) for the
/// test `name`.
pub fn alone_here(name: &str) -> bool {
    std::env::var("GRASS_WIND_TEST_ALONE").is_ok_and(|v| v == name)
}

/// Whether the test `name` (its path in this binary, `module::test`) is to run here:
/// true in a process of its own, made for it; elsewhere it makes that process (this test
/// binary again, that test alone, on one thread), fails if the test failed there, and
/// returns false. For a test that counts what the whole process does (allocations,
/// warnings), which other tests running beside it would add to.
pub fn in_own_process(name: &str) -> bool {
    const ALONE: &str = "GRASS_WIND_TEST_ALONE";
    if std::env::var(ALONE).is_ok_and(|v| v == name) {
        return true;
    }
    let out = std::process::Command::new(std::env::current_exe().expect("this test binary"))
        .args([name, "--exact", "--test-threads=1", "--nocapture"])
        .env(ALONE, name)
        .output()
        .expect("the test binary runs");
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    eprintln!("{text}");
    assert!(
        out.status.success(),
        "{name} failed in its own process:\n{text}"
    );
    assert!(
        text.contains("1 passed"),
        "{name} did not run in its own process:\n{text}"
    );
    false
}

/// A headless app: `MinimalPlugins`, `TransformPlugin` and `plugins`, time stepped by
/// `step` seconds per update.
pub fn headless_app<M>(step: f64, plugins: impl bevy::app::Plugins<M>) -> App {
    init_pools();
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, TransformPlugin))
        .add_plugins(plugins)
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
            step,
        )));
    app.finish();
    app.cleanup();
    app
}

/// The default `Time`'s elapsed seconds after the last update.
pub fn elapsed(app: &App) -> f64 {
    app.world().resource::<Time>().elapsed_secs_f64()
}

/// Updates `app` up to `frames` times, taking a screenshot of `target` every `every`
/// frames, until `accept` takes one (it returns `Some`): what it returned, or `None`.
pub fn first_screenshot<T>(
    app: &mut App,
    target: &Handle<Image>,
    frames: u32,
    every: u32,
    mut accept: impl FnMut(&[u8]) -> Option<T>,
) -> Option<T> {
    use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
    use std::sync::{Arc, Mutex};
    let shot: Arc<Mutex<Option<Image>>> = Arc::default();
    for frame in 0..frames {
        app.update();
        if frame % every == every - 1 {
            let slot = shot.clone();
            app.world_mut()
                .spawn(Screenshot::image(target.clone()))
                .observe(move |captured: On<ScreenshotCaptured>| {
                    *slot.lock().expect("slot") = Some(captured.image.clone());
                });
        }
        let taken = shot.lock().expect("slot").take();
        if let Some(image) = taken
            && let Some(found) = accept(image.data.as_deref().unwrap_or_default())
        {
            return Some(found);
        }
    }
    None
}

/// A `width` × `height` RGBA image a camera can render to (sRGB when viewed), added to
/// `world`'s images.
pub fn render_target(world: &mut World, width: u32, height: u32) -> Handle<Image> {
    let image = Image::new_target_texture(
        width,
        height,
        bevy::render::render_resource::TextureFormat::Rgba8Unorm,
        Some(bevy::render::render_resource::TextureFormat::Rgba8UnormSrgb),
    );
    world.resource_mut::<Assets<Image>>().add(image)
}

/// A 3D camera rendering to `target` through an orthographic projection `width` ×
/// `height` units across.
pub fn ortho_camera(target: &Handle<Image>, width: f32, height: f32) -> impl Bundle {
    use bevy::camera::{Projection, RenderTarget, ScalingMode};
    (
        Camera3d::default(),
        RenderTarget::Image(target.clone().into()),
        Projection::Orthographic(OrthographicProjection {
            scaling_mode: ScalingMode::Fixed { width, height },
            ..OrthographicProjection::default_3d()
        }),
    )
}

/// Bevy's default plugins without a window or winit, for headless apps: those that render
/// into an image, and, with `RenderPlugin` given no backend, those that build render
/// assets without a GPU.
pub fn windowless_plugins() -> bevy::app::PluginGroupBuilder {
    DefaultPlugins
        .set(WindowPlugin {
            primary_window: None,
            exit_condition: bevy::window::ExitCondition::DontExit,
            ..default()
        })
        .disable::<bevy::winit::WinitPlugin>()
}

/// Whether the render tests can run here, and what to say when they cannot.
pub mod render_env {
    /// Whether rendering is required (`GRASS_WIND_REQUIRE_RENDER=1`, set by `.ci/run`):
    /// a render test that cannot run then fails instead of saying so.
    pub fn required() -> bool {
        std::env::var("GRASS_WIND_REQUIRE_RENDER").is_ok_and(|v| v == "1")
    }

    use std::collections::BTreeMap;
    use std::sync::{Mutex, Once};

    /// The render tests that did not run in this process, by why.
    static NOT_RUN: Mutex<BTreeMap<String, usize>> = Mutex::new(BTreeMap::new());

    /// Reports a test that cannot run here; fails instead where rendering is required.
    /// When the test binary exits, one line sums up how many did not run, and why.
    pub fn not_run(test: &str, why: &str) {
        assert!(
            !required(),
            "{test} must run (GRASS_WIND_REQUIRE_RENDER=1) but {why}"
        );
        eprintln!("{test} did not run: {why}");
        static AT_EXIT: Once = Once::new();
        AT_EXIT.call_once(|| {
            // SAFETY: `summary` is an `extern "C"` function with no arguments that never
            // unwinds, as `atexit` requires; registering it has no other effect.
            #[allow(unsafe_code)]
            unsafe {
                libc::atexit(summary);
            }
        });
        if let Ok(mut counts) = NOT_RUN.lock() {
            *counts.entry(why.to_owned()).or_default() += 1;
        }
    }

    /// The line printed at exit: how many render tests did not run, and why.
    pub fn summary_line() -> Option<String> {
        let counts = NOT_RUN.lock().ok()?;
        let total: usize = counts.values().sum();
        (total > 0).then(|| {
            let why: Vec<String> = counts.iter().map(|(w, n)| format!("{n}: {w}")).collect();
            format!(
                "{total} render tests did not run here (they passed without checking \
                 anything; GRASS_WIND_REQUIRE_RENDER=1 makes them fail instead): {}",
                why.join("; ")
            )
        })
    }

    extern "C" fn summary() {
        let _ = std::panic::catch_unwind(|| {
            if let Some(line) = summary_line() {
                eprintln!("\n{line}");
            }
        });
    }

    /// Whether a Vulkan driver is installed (its ICD manifest).
    pub fn vulkan_driver() -> bool {
        [
            "/usr/share/vulkan/icd.d",
            "/etc/vulkan/icd.d",
            "/usr/local/share/vulkan/icd.d",
        ]
        .iter()
        .filter_map(|d| std::fs::read_dir(d).ok())
        .flatten()
        .flatten()
        .any(|e| e.path().extension().is_some_and(|x| x == "json"))
    }

    /// What to install for a Vulkan driver.
    pub const NO_DRIVER: &str =
        "no Vulkan driver is installed (Debian: apt-get install mesa-vulkan-drivers libvulkan1)";
}
