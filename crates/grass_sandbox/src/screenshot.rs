//! `--screenshot`: render a fixed number of frames once the pipelines are compiled, save
//! the view as a PNG, and exit. The picture is written to a temporary file beside the
//! path and renamed over it, so a save that fails leaves any earlier picture as it was;
//! a path that is not a `.png` is refused at start-up.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::time::Duration;

use bevy::diagnostic::DiagnosticsStore;
use bevy::prelude::*;
use bevy::render::render_resource::PipelineCache;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::render::{Render, RenderApp, RenderSystems};
use bevy::time::TimeUpdateStrategy;

use bevy_grass_wind::field::{FieldFrameStats, FieldLayout, instance_bytes};

use crate::camera::{MainCamera, OffscreenTarget};
use crate::rgba::Rgba;

/// Takes the screenshot to `path` after `frames` frames.
pub struct ScreenshotPlugin {
    pub path: PathBuf,
    pub frames: u32,
    /// Whether time starts paused (it stays so after the pipelines are ready).
    pub paused: bool,
    /// Print the render diagnostics' averages with the frame time (`--gpu-times`).
    pub gpu_times: bool,
    /// Print the `stats` line last (`--stats`).
    pub stats: bool,
}

impl Plugin for ScreenshotPlugin {
    fn build(&self, app: &mut App) {
        // Screenshots step time by exactly 1/60 s a frame, so a picture shows the wind
        // at start-time + frames/60 s whatever the machine's speed. Time stands still
        // until the renderer has compiled its pipelines (slow on a software driver), so
        // the counted frames are drawn in full.
        step_when_ready(app, 1.0 / 60.0);
        app.insert_resource(ScreenshotPlan {
            started: None,
            path: self.path.clone(),
            frames: self.frames,
            frame: 0,
            taken: false,
            saved: Arc::default(),
            waited: 0,
            warming: 0,
            paused: self.paused,
            gpu_times: self.gpu_times,
            stats: self.stats.then(FrameCounts::default),
        })
        .add_systems(Last, take_screenshot);
    }
}

/// The frames still to draw before the screenshot, and what happened since.
#[derive(Resource)]
struct ScreenshotPlan {
    /// When the first counted frame began, for the frame time printed at the end.
    started: Option<std::time::Instant>,
    path: PathBuf,
    frames: u32,
    frame: u32,
    taken: bool,
    /// What became of the picture: [`PENDING`], [`WRITTEN`] or [`FAILED`].
    saved: Arc<AtomicU8>,
    waited: u32,
    warming: u32,
    paused: bool,
    gpu_times: bool,
    /// What `--stats` counts, where it is asked for.
    stats: Option<FrameCounts>,
}

/// What `--stats` counts over the frames after the pipelines were ready: the field's
/// draws when they began (the render world's sums, which lag a few frames; the blades
/// posed and kept among them), and the frame time.
#[derive(Default)]
struct FrameCounts {
    start: Option<FieldFrameStats>,
    frame_ms: f64,
    instance_bytes: u64,
    /// The main opaque pass's fragment shader invocations, summed over the counted
    /// frames that had a measurement (the render diagnostics' latest each frame).
    fragments: f64,
    fragment_frames: u64,
}

/// The render diagnostics' path of the main opaque pass's fragment invocations.
const MAIN_FRAGMENTS: &str = "render/main_opaque_pass_3d/fragment_shader_invocations";

const PENDING: u8 = 0;
const WRITTEN: u8 = 1;
const FAILED: u8 = 2;

/// Checks a screenshot's path at start-up: a `.png` file in a folder that exists.
pub fn check_path(path: &Path) -> Result<(), String> {
    let png = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !png {
        return Err(format!(
            "--screenshot {}: the picture is written as PNG; give a path ending in .png",
            path.display()
        ));
    }
    let folder = path.parent().filter(|p| !p.as_os_str().is_empty());
    if folder.is_some_and(|f| !f.is_dir()) {
        return Err(format!(
            "--screenshot {}: no folder {}",
            path.display(),
            folder
                .map(Path::display)
                .map(|d| d.to_string())
                .unwrap_or_default()
        ));
    }
    if path.is_dir() {
        return Err(format!(
            "--screenshot {}: a folder, not a file",
            path.display()
        ));
    }
    Ok(())
}

/// Set by the render world once no pipeline has been waiting to compile for a few
/// frames.
#[derive(Resource, Clone, Default)]
pub(crate) struct RenderReady(pub(crate) Arc<AtomicBool>);

/// Steps the app's time by `step` seconds a frame, and watches the render world's
/// pipelines for [`RenderReady`] (which [`warming`] waits for).
pub(crate) fn step_when_ready(app: &mut App, step: f64) {
    let ready = RenderReady::default();
    app.sub_app_mut(RenderApp)
        .insert_resource(ready.clone())
        .add_systems(Render, watch_pipelines.in_set(RenderSystems::Cleanup));
    app.insert_resource(ready)
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
            step,
        )));
}

/// Watches the render world's pipelines for [`RenderReady`]; a system in the render
/// app's cleanup.
fn watch_pipelines(cache: Res<PipelineCache>, ready: Res<RenderReady>, mut calm: Local<u32>) {
    if cache.waiting_pipelines().next().is_none() {
        *calm += 1;
    } else {
        *calm = 0;
    }
    ready.0.store(*calm >= 3, Ordering::Relaxed);
}

/// Before the first counted frame: true (the wind's time held) while the renderer is
/// still compiling pipelines, for up to 1,200 frames (`warming` counts them); then the
/// time runs, unless it started `paused`.
pub(crate) fn warming(
    warming: &mut u32,
    ready: &RenderReady,
    time: &mut Time<Virtual>,
    paused: bool,
) -> bool {
    if *warming < 1200 && !ready.0.load(Ordering::Relaxed) {
        *warming += 1;
        time.pause();
        return true;
    }
    if !paused {
        time.unpause();
    }
    false
}

/// After `frames` frames, capture the camera's view and exit once it is written.
#[allow(clippy::too_many_arguments)]
fn take_screenshot(
    mut commands: Commands,
    mut plan: ResMut<ScreenshotPlan>,
    ready: Res<RenderReady>,
    mut time: ResMut<Time<Virtual>>,
    target: Option<Res<OffscreenTarget>>,
    diagnostics: Option<Res<DiagnosticsStore>>,
    mut exit: MessageWriter<AppExit>,
    field: (Option<Res<FieldFrameStats>>, StatsView),
) {
    let paused = plan.paused;
    if plan.frame == 0 && warming(&mut plan.warming, &ready, &mut time, paused) {
        return;
    }
    if plan.frame == 0 {
        plan.started = Some(std::time::Instant::now());
    }
    let (drawn, view) = field;
    let taken = plan.taken;
    if let Some(counts) = plan.stats.as_mut()
        && !taken
    {
        counts
            .start
            .get_or_insert(drawn.as_deref().copied().unwrap_or_default());
        if let Some(fragments) = diagnostics
            .as_deref()
            .and_then(|d| d.iter().find(|d| d.path().as_str() == MAIN_FRAGMENTS))
            .and_then(|d| d.value())
        {
            counts.fragments += fragments;
            counts.fragment_frames += 1;
        }
        counts.instance_bytes = view.instance_bytes();
    }
    plan.frame += 1;
    if !plan.taken && plan.frame >= plan.frames {
        let shot = match &target {
            Some(target) => Screenshot::image(target.0.clone()),
            None => Screenshot::primary_window(),
        };
        let (path, saved) = (plan.path.clone(), plan.saved.clone());
        commands
            .spawn(shot)
            .observe(move |captured: On<ScreenshotCaptured>| {
                let written =
                    Rgba::of_image(&captured.image).and_then(|frame| frame.save_png(&path));
                match written {
                    Ok(()) => saved.store(WRITTEN, Ordering::Release),
                    Err(e) => {
                        error!("the screenshot was not written: {e}");
                        saved.store(FAILED, Ordering::Release);
                    }
                }
            });
        plan.taken = true;
        if let Some(started) = plan.started {
            let seconds = started.elapsed().as_secs_f64();
            let frames = plan.frames.saturating_sub(1).max(1);
            let frame_ms = seconds * 1e3 / f64::from(frames);
            println!(
                "rendered {} frames in {seconds:.2} s after the pipelines were ready: {frame_ms:.0} ms a frame",
                plan.frames,
            );
            if let Some(counts) = plan.stats.as_mut() {
                counts.frame_ms = frame_ms;
            }
        }
        if plan.gpu_times {
            print_render_times(diagnostics.as_deref());
        }
    } else if plan.taken {
        plan.waited += 1;
        match plan.saved.load(Ordering::Acquire) {
            WRITTEN => {
                if let Some(counts) = &plan.stats {
                    let line = stats_line(
                        counts,
                        drawn.as_deref().copied().unwrap_or_default(),
                        view.pixels(),
                    );
                    println!("{line}");
                }
                exit.write(AppExit::Success);
            }
            FAILED => {
                exit.write(AppExit::from_code(3));
            }
            _ => {}
        }
        if plan.saved.load(Ordering::Acquire) == PENDING && plan.waited > 600 {
            error!("the screenshot was not written after 600 frames");
            exit.write(AppExit::from_code(3));
        }
    }
}

/// What `--stats` reads of the world besides the counts: the main camera's target and
/// the field's instance size.
#[derive(bevy::ecs::system::SystemParam)]
struct StatsView<'w, 's> {
    cameras: Query<'w, 's, &'static Camera, With<MainCamera>>,
    fields: Query<'w, 's, &'static FieldLayout>,
}

impl StatsView<'_, '_> {
    /// The main camera's pixels.
    fn pixels(&self) -> u64 {
        self.cameras
            .iter()
            .filter_map(Camera::physical_target_size)
            .map(|s| u64::from(s.x) * u64::from(s.y))
            .next()
            .unwrap_or(0)
    }

    /// The bytes of a blade's instance in the (first) field, at its segments.
    fn instance_bytes(&self) -> u64 {
        self.fields
            .iter()
            .next()
            .map_or(0, |l| instance_bytes(l.spec.segments, l.previous))
    }
}

/// The `--stats` line: each figure a mean a frame over the frames counted.
fn stats_line(counts: &FrameCounts, now: FieldFrameStats, pixels: u64) -> String {
    let start = counts.start.unwrap_or_default();
    let frames = now.frames.saturating_sub(start.frames);
    let mean = |a: u64, b: u64| a.saturating_sub(b).checked_div(frames).unwrap_or(0);
    let fragments = counts.fragments / counts.fragment_frames.max(1) as f64;
    format!(
        "stats {{\"pixels\":{pixels},\"frames\":{frames},\"instance_bytes\":{},\"posed\":{},\
         \"kept\":{},\"main\":{{\"vertices\":{},\"fragments\":{:.0}}},\"shadow\":{{\"vertices\":{},\
         \"fragments\":0}},\"frame_ms\":{:.1}}}",
        counts.instance_bytes,
        mean(now.posed, start.posed),
        mean(now.kept, start.kept),
        mean(now.main_vertices, start.main_vertices),
        fragments,
        mean(now.shadow_vertices, start.shadow_vertices),
        counts.frame_ms
    )
}

/// Prints each render diagnostic's average (`--gpu-times`): the passes' GPU times where
/// the driver has timestamp queries, and what else Bevy recorded.
fn print_render_times(store: Option<&DiagnosticsStore>) {
    let Some(store) = store else {
        println!("render times: no diagnostics recorded");
        return;
    };
    let mut lines: Vec<(String, f64, usize)> = store
        .iter()
        .filter(|d| d.path().as_str().starts_with("render/"))
        .filter_map(|d| Some((d.path().as_str().to_owned(), d.average()?, d.history_len())))
        .collect();
    lines.sort_by(|a, b| a.0.cmp(&b.0));
    if !lines.iter().any(|l| l.0.ends_with("elapsed_gpu")) {
        println!("render times: this driver gave no GPU timestamps (CPU times only)");
    }
    for (path, average, samples) in lines {
        println!("{path}: {average:.3} (average of {samples} frames)");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_save_keeps_the_earlier_picture_and_leaves_no_temporary_file() {
        let dir = std::env::temp_dir().join(format!("grass-shot-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("a folder");
        let path = dir.join("out.png");
        let good = Rgba {
            width: 4,
            height: 2,
            data: vec![200; 4 * 2 * 4],
        };
        good.save_png(&path).expect("written");
        assert_eq!(Rgba::load_png(&path).expect("read"), good);
        // A frame whose pixels are short of its size cannot be encoded.
        let bad = Rgba {
            width: 4,
            height: 2,
            data: vec![7; 5],
        };
        assert!(bad.save_png(&path).is_err());
        assert_eq!(
            Rgba::load_png(&path).expect("kept"),
            good,
            "the earlier picture"
        );
        let left: Vec<_> = std::fs::read_dir(&dir).expect("a folder").collect();
        assert_eq!(left.len(), 1, "no temporary file left: {left:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_stats_line_gives_each_figure_as_a_mean_a_frame_over_the_frames_counted() {
        let counts = FrameCounts {
            start: Some(FieldFrameStats {
                frames: 3,
                kept: 300,
                posed: 3_000,
                main_vertices: 4_200,
                shadow_vertices: 1_000,
            }),

            frame_ms: 12.34,
            instance_bytes: 64,
            fragments: 3.0 * 2_000_000.25,
            fragment_frames: 3,
        };
        // Four frames arrived since the count began: 100 kept, 1,400 and 250 vertices a
        // frame.
        let now = FieldFrameStats {
            frames: 7,
            kept: 700,
            posed: 7_000,
            main_vertices: 9_800,
            shadow_vertices: 2_000,
        };
        assert_eq!(
            stats_line(&counts, now, 1280 * 720),
            "stats {\"pixels\":921600,\"frames\":4,\"instance_bytes\":64,\"posed\":1000,\
             \"kept\":100,\"main\":{\"vertices\":1400,\"fragments\":2000000},\"shadow\":\
             {\"vertices\":250,\"fragments\":0},\"frame_ms\":12.3}"
        );
        // No frame arrived: zeros, not a division by zero.
        let line = stats_line(&counts, counts.start.expect("set"), 0);
        assert!(
            line.contains("\"frames\":0") && line.contains("\"kept\":0"),
            "{line}"
        );
    }

    #[test]
    fn a_path_that_is_not_a_png_in_a_folder_is_refused_at_start_up() {
        assert!(check_path(Path::new("out.png")).is_ok());
        assert!(check_path(Path::new("OUT.PNG")).is_ok());
        for bad in ["out.jpg", "out", "/no/such/folder/out.png"] {
            let error = check_path(Path::new(bad)).expect_err(bad);
            assert!(error.contains(bad), "{error}");
        }
    }
}
