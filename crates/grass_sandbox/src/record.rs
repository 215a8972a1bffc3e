//! `--record DIR`: render `--frames` frames once the pipelines are compiled, 1/15 s of
//! wind time apart, save each as a PNG in the folder as it comes and add it to an
//! animated GIF written as it goes (`record.gif`, at most 640 pixels wide, looping at
//! the wind's own pace), and exit. Only the frames captured but not yet written are held
//! in memory, whatever `--frames` is. The folder is checked before anything renders: one
//! that holds an earlier recording is refused unless `--force` is given.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};

use crate::camera::OffscreenTarget;
use crate::rgba::Rgba;
use crate::screenshot::{RenderReady, step_when_ready, warming};

/// Frames a second of the recording, in wind time and in the GIF.
pub const RECORD_FPS: u32 = 15;

/// The widest the GIF's frames are, in pixels (the PNGs are the view's size).
pub const GIF_WIDTH: u32 = 640;

/// The GIF's name in the recording's folder.
const GIF_NAME: &str = "record.gif";

/// Records `frames` frames with `recorder` (made, and its folder checked, before the app
/// starts).
pub struct RecordPlugin {
    pub recorder: Mutex<Option<Recorder>>,
    pub frames: u32,
    /// Whether time starts paused.
    pub paused: bool,
}

impl Plugin for RecordPlugin {
    fn build(&self, app: &mut App) {
        step_when_ready(app, 1.0 / f64::from(RECORD_FPS));
        let recorder = self.recorder.lock().ok().and_then(|mut r| r.take());
        let dir = recorder.as_ref().map(|r| r.dir.clone()).unwrap_or_default();
        app.insert_resource(RecordPlan {
            dir,
            frames: self.frames,
            asked: 0,
            warming: 0,
            waited: 0,
            paused: self.paused,
            recorder: Arc::new(Mutex::new(recorder)),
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
    /// Where the captured frames go, as they come.
    recorder: Arc<Mutex<Option<Recorder>>>,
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
        let (recorder, k) = (plan.recorder.clone(), plan.asked);
        commands
            .spawn(shot)
            .observe(move |captured: On<ScreenshotCaptured>| {
                let Ok(mut recorder) = recorder.lock() else {
                    return;
                };
                let Some(rec) = recorder.as_mut() else {
                    return;
                };
                if let Err(e) = Rgba::of_image(&captured.image).and_then(|f| rec.add(k, f)) {
                    error!("the recording was not written: {e}");
                    *recorder = None;
                }
            });
        plan.asked += 1;
        return;
    }
    let Ok(mut recorder) = plan.recorder.lock() else {
        exit.write(AppExit::from_code(3));
        return;
    };
    let Some(rec) = recorder.as_ref() else {
        // Said where it failed.
        exit.write(AppExit::from_code(3));
        return;
    };
    let done = rec.written();
    if done < plan.frames {
        drop(recorder);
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
    let rec = recorder.take().expect("checked above");
    match rec.finish() {
        Ok(gif) => {
            println!(
                "recorded {done} frames ({:.1} s of wind) into {}: {}",
                done as f32 / RECORD_FPS as f32,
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

/// The GIF's delay before frame `k`'s successor, in hundredths of a second, so that the
/// frames keep the wind's own pace of [`RECORD_FPS`] a second: 1/15 s is 6.67 cs, so
/// the delays go 7, 6, 7, 7, 6, 7, … (each frame ends at the hundredth nearest its
/// time).
pub fn gif_delay(k: u32) -> u16 {
    let end = |k: u32| (200 * u64::from(k) + u64::from(RECORD_FPS)) / (2 * u64::from(RECORD_FPS));
    (end(k + 1) - end(k)) as u16
}

/// A recording being written into a folder, frame by frame as they come: each frame's
/// PNG at once, and the GIF (at most [`GIF_WIDTH`] wide, [`RECORD_FPS`] a second,
/// looping) as soon as every frame before it has come.
pub struct Recorder {
    dir: PathBuf,
    gif: Option<gif::Encoder<BufWriter<File>>>,
    /// Frames captured before an earlier one, waiting for their turn in the GIF.
    waiting: BTreeMap<u32, Rgba>,
    /// The next frame the GIF takes.
    next: u32,
    /// The GIF's frame size, from the first frame.
    size: Option<(u16, u16)>,
}

impl Recorder {
    /// A recording into `dir`, made if missing. Refused, with nothing written, when
    /// `dir` is not a folder that can be written, or holds an earlier recording (a
    /// `record.gif` or a `frame_*.png`) and `force` is false.
    pub fn new(dir: &Path, force: bool) -> Result<Self, String> {
        let named = |e: &dyn std::fmt::Display| format!("{}: {e}", dir.display());
        std::fs::create_dir_all(dir).map_err(|e| named(&e))?;
        let earlier = std::fs::read_dir(dir)
            .map_err(|e| named(&e))?
            .filter_map(Result::ok)
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|name| {
                name == GIF_NAME || (name.starts_with("frame_") && name.ends_with(".png"))
            })
            .count();
        if earlier > 0 && !force {
            return Err(named(&format!(
                "holds an earlier recording ({earlier} files); give --force to write over it, \
                 or another folder"
            )));
        }
        let probe = dir.join(".grass-record-probe");
        File::create(&probe).map_err(|e| named(&e))?;
        let _ = std::fs::remove_file(&probe);
        Ok(Self {
            dir: dir.to_path_buf(),
            gif: None,
            waiting: BTreeMap::new(),
            next: 0,
            size: None,
        })
    }

    /// Takes frame `k`: its PNG is written now, and it joins the GIF once every frame
    /// before it has.
    pub fn add(&mut self, k: u32, frame: Rgba) -> Result<(), String> {
        frame.save_png(&self.dir.join(format!("frame_{k:04}.png")))?;
        self.waiting.insert(k, frame.at_most(GIF_WIDTH));
        while let Some(small) = self.waiting.remove(&self.next) {
            self.gif_frame(small)?;
            self.next += 1;
        }
        Ok(())
    }

    /// How many frames the GIF holds so far (every one before them written too).
    pub fn written(&self) -> u32 {
        self.next
    }

    fn gif_frame(&mut self, mut small: Rgba) -> Result<(), String> {
        let path = self.dir.join(GIF_NAME);
        let named = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let clamp = |v: u32| u16::try_from(v).unwrap_or(u16::MAX);
        let size = *self
            .size
            .get_or_insert((clamp(small.width), clamp(small.height)));
        if self.gif.is_none() {
            let file = File::create(&path).map_err(|e| named(&e))?;
            let mut gif = gif::Encoder::new(BufWriter::new(file), size.0, size.1, &[])
                .map_err(|e| named(&e))?;
            gif.set_repeat(gif::Repeat::Infinite)
                .map_err(|e| named(&e))?;
            self.gif = Some(gif);
        }
        if (clamp(small.width), clamp(small.height)) != size {
            return Err(named(&format!(
                "frame {} is {} × {}, the first {} × {}",
                self.next, small.width, small.height, size.0, size.1
            )));
        }
        let mut f = gif::Frame::from_rgba_speed(size.0, size.1, &mut small.data, 10);
        f.delay = gif_delay(self.next);
        self.gif
            .as_mut()
            .expect("made above")
            .write_frame(&f)
            .map_err(|e| named(&e))
    }

    /// Ends the GIF and gives its path; an error when no frame came.
    pub fn finish(self) -> Result<PathBuf, String> {
        let path = self.dir.join(GIF_NAME);
        let Some(gif) = self.gif else {
            return Err(format!("{}: no frame was captured", path.display()));
        };
        let mut file = gif
            .into_inner()
            .map_err(|e| format!("{}: {e}", path.display()))?;
        std::io::Write::flush(&mut file).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Writes `frames` into `dir` as a recording does (`frame_0000.png`, … and
    /// `record.gif`), over any earlier one; gives the GIF's path.
    fn write_recording(dir: &Path, frames: &[Rgba]) -> Result<PathBuf, String> {
        let mut recorder = Recorder::new(dir, true)?;
        for (k, frame) in frames.iter().enumerate() {
            recorder.add(k as u32, frame.clone())?;
        }
        recorder.finish()
    }

    #[test]
    fn a_recording_is_png_frames_and_a_looping_gif_at_the_winds_pace() {
        let dir = std::env::temp_dir().join(format!("grass-record-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let frames: Vec<Rgba> = (0..6u8)
            .map(|k| Rgba {
                width: 8,
                height: 4,
                data: vec![k * 40; 8 * 4 * 4],
            })
            .collect();
        // Captures may come out of order: the GIF still takes them in order.
        let mut recorder = Recorder::new(&dir, false).expect("an empty folder");
        for k in [1, 0, 2, 5, 3, 4] {
            recorder
                .add(k, frames[k as usize].clone())
                .expect("written");
        }
        assert_eq!(recorder.written(), 6);
        let gif = recorder.finish().expect("written");
        for k in 0..6 {
            assert!(dir.join(format!("frame_{k:04}.png")).is_file());
        }
        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::RGBA);
        let mut decoder = options
            .read_info(std::fs::File::open(&gif).expect("the GIF"))
            .expect("a GIF");
        let (mut delays, mut shades) = (Vec::new(), Vec::new());
        while let Some(frame) = decoder.read_next_frame().expect("a frame") {
            assert_eq!((frame.width, frame.height), (8, 4));
            delays.push(frame.delay);
            shades.push(frame.buffer[0]);
        }
        // It loops, forever.
        assert_eq!(decoder.repeat(), gif::Repeat::Infinite);
        // 1/15 s a frame: 7 and 6 hundredths, 20 every three frames.
        assert_eq!(delays, [7, 6, 7, 7, 6, 7]);
        assert_eq!(delays.iter().map(|&d| u32::from(d)).sum::<u32>(), 40);
        let mut sorted = shades.clone();
        sorted.sort();
        assert_eq!(shades, sorted, "in order: {shades:?}");
        assert!(write_recording(&dir, &[]).is_err(), "no frames, no GIF");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_folder_with_an_earlier_recording_is_refused_unless_forced() {
        let dir = std::env::temp_dir().join(format!("grass-record-again-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let frame = Rgba {
            width: 4,
            height: 4,
            data: vec![9; 4 * 4 * 4],
        };
        write_recording(&dir, std::slice::from_ref(&frame)).expect("written");
        let before = std::fs::read(dir.join(GIF_NAME)).expect("the GIF");
        let error = Recorder::new(&dir, false).err().expect("refused");
        assert!(
            error.contains("earlier recording") && error.contains("--force"),
            "{error}"
        );
        assert_eq!(std::fs::read(dir.join(GIF_NAME)).expect("kept"), before);
        assert!(Recorder::new(&dir, true).is_ok(), "forced");
        // A path that is a file, not a folder.
        let file = dir.join(GIF_NAME);
        assert!(Recorder::new(&file, true).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_gif_delays_keep_fifteen_frames_a_second() {
        let total: u32 = (0..15).map(|k| u32::from(gif_delay(k))).sum();
        assert_eq!(total, 100, "15 frames are one second");
        assert!((0..300).all(|k| (6..=7).contains(&gif_delay(k))));
    }
}
