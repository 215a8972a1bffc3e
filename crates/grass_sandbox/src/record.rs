//! `--record DIR`: render `--frames` frames once the pipelines are compiled, 1/15 s of
//! wind time apart, save each as a PNG in the folder and all of them as an animated GIF
//! (`record.gif`, at most 640 pixels wide, looping at the wind's own pace), and exit.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};

use crate::camera::OffscreenTarget;
use crate::screenshot::{RenderReady, step_when_ready, warming};

/// Frames a second of the recording, in wind time and in the GIF.
pub const RECORD_FPS: u32 = 15;

/// The widest the GIF's frames are, in pixels (the PNGs are the view's size).
pub const GIF_WIDTH: u32 = 640;

/// Records `frames` frames into `dir`.
pub struct RecordPlugin {
    pub dir: PathBuf,
    pub frames: u32,
    /// Whether time starts paused.
    pub paused: bool,
}

impl Plugin for RecordPlugin {
    fn build(&self, app: &mut App) {
        step_when_ready(app, 1.0 / f64::from(RECORD_FPS));
        app.insert_resource(RecordPlan {
            dir: self.dir.clone(),
            frames: self.frames,
            asked: 0,
            warming: 0,
            waited: 0,
            paused: self.paused,
            shots: Arc::default(),
        })
        .add_systems(Last, record_frames);
    }
}

#[derive(Resource)]
struct RecordPlan {
    dir: PathBuf,
    frames: u32,
    /// Frames whose capture was asked for.
    asked: u32,
    warming: u32,
    waited: u32,
    paused: bool,
    /// The captured frames, by number.
    shots: Arc<Mutex<Vec<(u32, Image)>>>,
}

fn record_frames(
    mut commands: Commands,
    mut plan: ResMut<RecordPlan>,
    ready: Res<RenderReady>,
    mut time: ResMut<Time<Virtual>>,
    target: Option<Res<OffscreenTarget>>,
    mut exit: MessageWriter<AppExit>,
) {
    let paused = plan.paused;
    if plan.asked == 0 && warming(&mut plan.warming, &ready, &mut time, paused) {
        return;
    }
    if plan.asked < plan.frames {
        let shot = match &target {
            Some(target) => Screenshot::image(target.0.clone()),
            None => Screenshot::primary_window(),
        };
        let (slot, k) = (plan.shots.clone(), plan.asked);
        commands
            .spawn(shot)
            .observe(move |captured: On<ScreenshotCaptured>| {
                if let Ok(mut shots) = slot.lock() {
                    shots.push((k, captured.image.clone()));
                }
            });
        plan.asked += 1;
        return;
    }
    let done = plan.shots.lock().map_or(0, |s| s.len()) as u32;
    if done < plan.frames {
        plan.waited += 1;
        if plan.waited > 600 {
            error!(
                "{done} of {} frames were captured after 600 frames",
                plan.frames
            );
            exit.write(AppExit::from_code(3));
        }
        return;
    }
    let mut shots = plan
        .shots
        .lock()
        .map(|mut s| std::mem::take(&mut *s))
        .unwrap_or_default();
    shots.sort_by_key(|(k, _)| *k);
    let frames: Vec<Rgba> = shots
        .into_iter()
        .filter_map(|(_, image)| image.try_into_dynamic().ok())
        .map(|image| {
            let rgba = image.to_rgba8();
            Rgba {
                width: rgba.width(),
                height: rgba.height(),
                data: rgba.into_raw(),
            }
        })
        .collect();
    match write_recording(&plan.dir, &frames) {
        Ok(gif) => {
            println!(
                "recorded {} frames ({:.1} s of wind) into {}: {}",
                frames.len(),
                frames.len() as f32 / RECORD_FPS as f32,
                plan.dir.display(),
                gif.display()
            );
            exit.write(AppExit::Success);
        }
        Err(e) => {
            error!("the recording was not written: {e}");
            exit.write(AppExit::from_code(3));
        }
    }
}

/// A frame: 8-bit RGBA rows, top first.
#[derive(Clone, Debug, PartialEq)]
pub struct Rgba {
    pub width: u32,
    pub height: u32,
    pub data: Vec<u8>,
}

impl Rgba {
    /// Writes the frame as a PNG.
    pub fn save_png(&self, path: &Path) -> Result<(), String> {
        let named = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let file = std::fs::File::create(path).map_err(|e| named(&e))?;
        let mut png = png::Encoder::new(std::io::BufWriter::new(file), self.width, self.height);
        png.set_color(png::ColorType::Rgba);
        png.set_depth(png::BitDepth::Eight);
        png.write_header()
            .and_then(|mut w| w.write_image_data(&self.data))
            .map_err(|e| named(&e))
    }

    /// Reads a PNG (any 8-bit colour type, as RGBA).
    pub fn load_png(path: &Path) -> Result<Rgba, String> {
        let named = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let file = std::fs::File::open(path).map_err(|e| named(&e))?;
        let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
        decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
        let mut reader = decoder.read_info().map_err(|e| named(&e))?;
        let mut buf = vec![0; reader.output_buffer_size().unwrap_or(0)];
        let info = reader.next_frame(&mut buf).map_err(|e| named(&e))?;
        let pixels = (info.width * info.height) as usize;
        let data = match info.color_type {
            png::ColorType::Rgba => buf[..pixels * 4].to_vec(),
            png::ColorType::Rgb => buf[..pixels * 3]
                .chunks_exact(3)
                .flat_map(|p| [p[0], p[1], p[2], 255])
                .collect(),
            other => return Err(named(&format!("a {other:?} PNG: RGB or RGBA expected"))),
        };
        Ok(Rgba {
            width: info.width,
            height: info.height,
            data,
        })
    }

    /// A grid of `tiles`, `columns` a row, each shrunk to at most `width` wide, in
    /// order, left to right and top to bottom (all shrunk to the first's size).
    pub fn grid(tiles: &[Rgba], columns: u32, width: u32) -> Option<Rgba> {
        let small: Vec<Rgba> = tiles.iter().map(|t| t.at_most(width)).collect();
        let (w, h) = (small.first()?.width, small.first()?.height);
        let columns = columns.max(1);
        let rows = (small.len() as u32).div_ceil(columns);
        let mut out = Rgba {
            width: w * columns,
            height: h * rows,
            data: vec![0; (w * columns * h * rows * 4) as usize],
        };
        for (k, tile) in small.iter().enumerate() {
            let (cx, cy) = (k as u32 % columns, k as u32 / columns);
            for y in 0..h.min(tile.height) {
                let from = (y * tile.width * 4) as usize;
                let to = (((cy * h + y) * out.width + cx * w) * 4) as usize;
                let n = (w.min(tile.width) * 4) as usize;
                out.data[to..to + n].copy_from_slice(&tile.data[from..from + n]);
            }
        }
        Some(out)
    }

    /// The frame shrunk by a whole factor (each pixel the mean of a `k × k` square) to
    /// at most `width` pixels wide.
    pub fn at_most(&self, width: u32) -> Rgba {
        let k = self.width.div_ceil(width.max(1)).max(1);
        if k == 1 {
            return self.clone();
        }
        let (w, h) = ((self.width / k).max(1), (self.height / k).max(1));
        let mut data = Vec::with_capacity((w * h * 4) as usize);
        for y in 0..h {
            for x in 0..w {
                let mut sum = [0u32; 4];
                for dy in 0..k {
                    for dx in 0..k {
                        let (sx, sy) = (
                            (x * k + dx).min(self.width - 1),
                            (y * k + dy).min(self.height - 1),
                        );
                        let at = ((sy * self.width + sx) * 4) as usize;
                        for (c, s) in sum.iter_mut().enumerate() {
                            *s += u32::from(self.data[at + c]);
                        }
                    }
                }
                data.extend(sum.map(|s| (s / (k * k)) as u8));
            }
        }
        Rgba {
            width: w,
            height: h,
            data,
        }
    }
}

/// Writes `frames` into `dir`: `frame_0000.png`, … and `record.gif` (each frame at most
/// [`GIF_WIDTH`] wide, [`RECORD_FPS`] a second, looping); gives the GIF's path.
pub fn write_recording(dir: &Path, frames: &[Rgba]) -> Result<PathBuf, String> {
    let named = |path: &Path, e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    std::fs::create_dir_all(dir).map_err(|e| named(dir, &e))?;
    for (k, frame) in frames.iter().enumerate() {
        frame.save_png(&dir.join(format!("frame_{k:04}.png")))?;
    }
    let path = dir.join("record.gif");
    let Some(first) = frames.first().map(|f| f.at_most(GIF_WIDTH)) else {
        return Err(named(&path, &"no frame was captured"));
    };
    let file = std::fs::File::create(&path).map_err(|e| named(&path, &e))?;
    let size = |v: u32| u16::try_from(v).unwrap_or(u16::MAX);
    let mut gif = gif::Encoder::new(
        std::io::BufWriter::new(file),
        size(first.width),
        size(first.height),
        &[],
    )
    .map_err(|e| named(&path, &e))?;
    gif.set_repeat(gif::Repeat::Infinite)
        .map_err(|e| named(&path, &e))?;
    for frame in frames {
        let mut small = frame.at_most(GIF_WIDTH);
        let mut f =
            gif::Frame::from_rgba_speed(size(small.width), size(small.height), &mut small.data, 10);
        // In hundredths of a second.
        f.delay = (100 / RECORD_FPS) as u16;
        gif.write_frame(&f).map_err(|e| named(&path, &e))?;
    }
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_shrink_by_whole_factors_to_the_gifs_width() {
        let frame = Rgba {
            width: 1280,
            height: 720,
            data: (0..1280 * 720 * 4).map(|i| (i % 251) as u8).collect(),
        };
        let small = frame.at_most(GIF_WIDTH);
        assert_eq!((small.width, small.height), (640, 360));
        assert_eq!(small.data.len(), 640 * 360 * 4);
        // The first pixel is the mean of the first 2 × 2.
        let mean = |c: usize| {
            let at = |x: usize, y: usize| u32::from(frame.data[(y * 1280 + x) * 4 + c]);
            ((at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1)) / 4) as u8
        };
        assert_eq!(&small.data[..4], &[mean(0), mean(1), mean(2), mean(3)]);
        assert_eq!(frame.at_most(2000), frame);
    }

    #[test]
    fn a_grid_lays_tiles_out_in_rows_in_order_and_reads_back() {
        let tile = |v: u8| Rgba {
            width: 4,
            height: 2,
            data: vec![v; 4 * 2 * 4],
        };
        let tiles: Vec<Rgba> = (1..=5).map(|k| tile(k * 40)).collect();
        let grid = Rgba::grid(&tiles, 3, 4).expect("a grid");
        assert_eq!((grid.width, grid.height), (12, 4));
        let at = |x: u32, y: u32| grid.data[((y * 12 + x) * 4) as usize];
        // Row one: tiles 1, 2, 3; row two: tiles 4, 5 and black.
        assert_eq!([at(0, 0), at(5, 1), at(11, 0)], [40, 80, 120]);
        assert_eq!([at(0, 2), at(7, 3), at(8, 3)], [160, 200, 0]);
        assert_eq!(Rgba::grid(&[], 3, 4), None);
        let path = std::env::temp_dir().join(format!("grass-grid-{}.png", std::process::id()));
        grid.save_png(&path).expect("written");
        assert_eq!(Rgba::load_png(&path).expect("read"), grid);
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    fn a_recording_is_png_frames_and_a_looping_gif() {
        let dir = std::env::temp_dir().join(format!("grass-record-{}", std::process::id()));
        let frames: Vec<Rgba> = (0..3u8)
            .map(|k| Rgba {
                width: 8,
                height: 4,
                data: vec![k * 80; 8 * 4 * 4],
            })
            .collect();
        let gif = write_recording(&dir, &frames).expect("written");
        for k in 0..3 {
            assert!(dir.join(format!("frame_{k:04}.png")).is_file());
        }
        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::RGBA);
        let mut decoder = options
            .read_info(std::fs::File::open(&gif).expect("the GIF"))
            .expect("a GIF");
        let mut count = 0;
        while let Some(frame) = decoder.read_next_frame().expect("a frame") {
            assert_eq!((frame.width, frame.height, frame.delay), (8, 4, 6));
            count += 1;
        }
        assert_eq!(count, 3);
        assert!(write_recording(&dir, &[]).is_err(), "no frames, no GIF");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
