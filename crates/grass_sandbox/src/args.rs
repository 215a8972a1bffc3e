//! The command line: flags, their checks, and what the machine offers (a display, a
//! Vulkan driver).

use std::path::PathBuf;

use bevy_grass_wind::field::FieldQuality;
use clap::Parser;

/// A field of grass in the wind.
#[derive(Debug, Parser)]
#[command(name = "grass-sandbox", version, about)]
pub struct Args {
    /// Number of blades in the meadow, made and bent by the GPU.
    #[arg(long, value_name = "N", default_value = "300000", value_parser = parse_blades)]
    pub blades: usize,
    /// The side of the square meadow, in metres, instead of `--blades` (the blade count
    /// follows from the density, 250 a m²): `--field-size 4000` is a 4 km meadow of
    /// 4 billion blades, of which only those near the camera are drawn.
    #[arg(long, value_name = "METRES", value_parser = parse_field_size, conflicts_with = "blades")]
    pub field_size: Option<f32>,
    /// The wind's time at start, in seconds (may be negative).
    #[arg(long, value_name = "T", default_value = "0", allow_hyphen_values = true,
          value_parser = parse_time)]
    pub start_time: f64,
    /// Start with time paused (P toggles).
    #[arg(long)]
    pub paused: bool,
    /// Render `--frames` frames, save a PNG here and exit. Offscreen when there is no
    /// display (or with `--offscreen`).
    #[arg(long, value_name = "PATH")]
    pub screenshot: Option<PathBuf>,
    /// Render `--frames` frames 1/15 s of wind time apart, save each as a PNG in this
    /// folder as it comes and all of them as an animated GIF (`record.gif`), and exit.
    /// Offscreen as `--screenshot` is. A folder holding an earlier recording is refused
    /// (before anything renders) unless `--force` is given.
    #[arg(long, value_name = "DIR", conflicts_with = "screenshot")]
    pub record: Option<PathBuf>,
    /// With `--record`, write over an earlier recording in its folder.
    #[arg(long, requires = "record")]
    pub force: bool,
    /// Render the meadow in each shipped style (as `--style NAME --screenshot`, with
    /// `--frames`, `--start-time` and `--blades`) and lay the pictures out three a row at
    /// half size into this PNG, in the styles' order by name; then exit.
    #[arg(long, value_name = "PATH", conflicts_with_all = ["screenshot", "record", "style"])]
    pub style_grid: Option<PathBuf>,
    /// Frames to render before the screenshot (1/60 s of wind time each), or to record.
    #[arg(long, value_name = "K", default_value = "10", value_parser = parse_frames)]
    pub frames: u32,
    /// With `--screenshot` or `--record`, render offscreen even when a display is
    /// present.
    #[arg(long)]
    pub offscreen: bool,
    /// With `--screenshot`, record Bevy's render diagnostics and print each pass's
    /// average time over the last frames: GPU time where the driver has timestamp
    /// queries (the grass field pass's among them), else the CPU's time recording it.
    #[arg(long, requires = "screenshot")]
    pub gpu_times: bool,
    /// With `--screenshot`, print as the last line on stdout what the field drew a frame
    /// over the counted frames: `stats {"pixels":P,"frames":K,"instance_bytes":B,
    /// "posed":N,"kept":N,"main":{"vertices":V,"fragments":F},"shadow":{"vertices":V,
    /// "fragments":F},"frame_ms":T}` (vertices from the cull's own indirect draws,
    /// fragments from the render diagnostics' pipeline statistics where the driver has
    /// them; the shadow maps draw depth alone and have no fragment stage, 0).
    #[arg(long, requires = "screenshot")]
    pub stats: bool,
    /// The window's size, or the offscreen image's, as WIDTHxHEIGHT (16 to 8192 each).
    #[arg(long, value_name = "WxH", default_value = "1280x720", value_parser = parse_resolution)]
    pub resolution: (u32, u32),
    /// The main camera's multisampling: 1 (none), 2, 4 (Bevy's default) or 8.
    #[arg(long, value_name = "N", default_value = "4", value_parser = parse_msaa)]
    pub msaa: u32,
    /// Apply this preset (RON, as in `assets/presets/`) at start.
    #[arg(long, value_name = "FILE")]
    pub preset: Option<PathBuf>,
    /// Dress the meadow in this field style, from `assets/styles/NAME.style.ron`
    /// (meadow, lawn, wheat, tall_prairie, dry_savanna, wildflowers, clover_lawn,
    /// alpine_meadow, reeds, autumn_grass, moss, dune_grass), followed on disk as
    /// it changes. The style's density sets how much ground `--blades` covers.
    #[arg(long, value_name = "NAME", value_parser = parse_style)]
    pub style: Option<String>,
    /// The meadow's quality tier (`FieldQuality`): low, medium, high (its own values) or
    /// ultra. The panel's Field section switches it.
    #[arg(long, value_name = "NAME", default_value = "high", value_parser = parse_quality)]
    pub quality: FieldQuality,
    /// Start with the tuning panel closed.
    #[arg(long)]
    pub no_panel: bool,
    /// The walker (the camera's focus) walks on by itself at this speed, in m/s of wind
    /// time, the way the camera faces: a trail for a screenshot.
    #[arg(long, value_name = "SPEED", default_value = "0", value_parser = parse_walk)]
    pub walk: f32,
    /// A minimap in the top right corner: a camera 30 m above the walker looking down,
    /// drawing the fields at half their detail (`FieldCamera { detail: 0.5 }`).
    #[arg(long)]
    pub minimap: bool,
}

/// `WIDTHxHEIGHT`, each 16 to 8192.
fn parse_resolution(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("{s:?}: give WIDTHxHEIGHT, each 16 to 8192 (1920x1080, say)");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let side = |v: &str| v.parse::<u32>().ok().filter(|v| (16..=8192).contains(v));
    Ok((side(w).ok_or_else(bad)?, side(h).ok_or_else(bad)?))
}

/// 1, 2, 4 or 8 samples.
fn parse_msaa(s: &str) -> Result<u32, String> {
    match s.parse::<u32>() {
        Ok(n @ (1 | 2 | 4 | 8)) => Ok(n),
        _ => Err(format!("{s:?}: give 1 (no multisampling), 2, 4 or 8")),
    }
}

/// Whether `s` is a style's name: 1 to 64 letters, digits, `_` and `-`.
pub fn is_style_name(s: &str) -> bool {
    !s.is_empty()
        && s.len() <= 64
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

fn parse_style(s: &str) -> Result<String, String> {
    if is_style_name(s) {
        Ok(s.to_owned())
    } else {
        Err(format!(
            "style = {s:?} is invalid: must be a style's name (letters, digits, _ and -), \
             as in {}",
            styles_dir().display()
        ))
    }
}

/// A quality tier by name.
fn parse_quality(s: &str) -> Result<FieldQuality, String> {
    FieldQuality::from_name(s)
        .ok_or_else(|| format!("quality = {s:?} is invalid: give low, medium, high or ultra"))
}

fn parse_walk(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(v) if (0.0..=50.0).contains(&v) => Ok(v),
        _ => Err(format!(
            "walk = {s} is invalid: must be a speed in [0, 50] m/s"
        )),
    }
}

fn parse_field_size(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(v) if (1.0..=20_000.0).contains(&v) => Ok(v),
        _ => Err(format!(
            "field-size = {s} is invalid: must be a side in [1, 20000] metres"
        )),
    }
}

fn parse_blades(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(n) if n <= 1_000_000 => Ok(n),
        _ => Err(format!(
            "blades = {s} is invalid: must be an integer in 0..=1000000"
        )),
    }
}

fn parse_time(s: &str) -> Result<f64, String> {
    let t: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("start-time = {s} is invalid: must be a finite number"))?;
    bevy_grass_wind::grass_wind::check::check_time(t)
        .map_err(|e| format!("start-time = {s} is invalid: {}", e.limit))
}

fn parse_frames(s: &str) -> Result<u32, String> {
    match s.parse::<u32>() {
        Ok(k) if (1..=100_000).contains(&k) => Ok(k),
        _ => Err(format!(
            "frames = {s} is invalid: must be an integer in 1..=100000"
        )),
    }
}

/// The presets folder: `assets/presets` where run from a folder that has one, else the
/// workspace's; absolute, as Bevy's asset sources need (a relative one is taken from the
/// executable's folder).
pub fn presets_dir() -> PathBuf {
    assets_dir("presets")
}

/// The styles folder, found as [`presets_dir`] is.
pub fn styles_dir() -> PathBuf {
    assets_dir("styles")
}

fn assets_dir(name: &str) -> PathBuf {
    let here = PathBuf::from("assets").join(name);
    let dir = if here.is_dir() {
        here
    } else {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../assets")
            .join(name)
    };
    std::fs::canonicalize(&dir).unwrap_or(dir)
}

/// The names of the styles in the styles folder, sorted: the files `NAME.style.ron`
/// whose NAME is a style's name (a copy such as `meadow.old.style.ron` is not one).
pub fn style_names() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(styles_dir())
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.strip_suffix(".style.ron")
                .filter(|n| is_style_name(n))
                .map(str::to_owned)
        })
        .collect();
    names.sort();
    names
}

pub fn has_display() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}

/// Whether a Vulkan driver is installed (its ICD manifest), or one is named by hand.
pub fn has_vulkan_driver() -> bool {
    if ["VK_ICD_FILENAMES", "VK_DRIVER_FILES"]
        .iter()
        .any(|v| std::env::var_os(v).is_some())
    {
        return true;
    }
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
