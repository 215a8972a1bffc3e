//! The sandbox rendered for real, on whatever Vulkan driver the machine has (in CI, the
//! software one, lavapipe): offscreen with no display, and in a window under Xvfb.
//!
//! On a machine without a driver (or without `xvfb-run` for the window test) these
//! tests say they did not run and what to install; with `GRASS_WIND_REQUIRE_RENDER=1`
//! (which `.ci/run` sets) that is a failure instead.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use grass_wind_tests::render_env::{NO_DRIVER, not_run, vulkan_driver};

const EXE: &str = env!("CARGO_BIN_EXE_grass-sandbox");

fn on_path(program: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|p| p.join(program).is_file()))
}

fn out_dir() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("render");
    std::fs::create_dir_all(&dir).expect("a folder for the screenshots");
    dir
}

/// Runs the sandbox to a screenshot (with `extra` flags); `window` runs it under
/// `xvfb-run`.
fn screenshot(name: &str, start_time: &str, window: bool, extra: &[&str]) -> (PathBuf, Output) {
    let path = out_dir().join(name);
    let _ = std::fs::remove_file(&path);
    let mut args = vec![
        "--screenshot",
        path.to_str().expect("a UTF-8 path"),
        "--start-time",
        start_time,
        "--frames",
        "6",
        "--blades",
        "40000",
    ];
    args.extend_from_slice(extra);
    let mut command = if window {
        let mut c = Command::new("xvfb-run");
        c.args(["-a", "-s", "-screen 0 1280x720x24", EXE])
            .args(args);
        c
    } else {
        let mut c = Command::new(EXE);
        c.args(args)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY");
        c
    };
    let output = command.output().expect("the sandbox runs");
    (path, output)
}

struct Picture {
    width: usize,
    height: usize,
    rgb: Vec<[u8; 3]>,
}

fn load(path: &Path) -> Picture {
    let file = std::fs::File::open(path).expect("the screenshot exists");
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("a size")];
    let info = reader.next_frame(&mut buf).expect("a frame");
    let channels = info.color_type.samples();
    let rgb = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    Picture {
        width: info.width as usize,
        height: info.height as usize,
        rgb,
    }
}

fn is_sky(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    b > r + 20 && b > g && b > 120
}

fn is_green(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    g > r && g > b + 10
}

/// Not blank, and mostly ground and grass (not sky, some of it green).
fn check_scene(pic: &Picture, what: &str) {
    assert!(
        pic.width >= 640 && pic.height >= 360,
        "{what}: {}x{}",
        pic.width,
        pic.height
    );
    let n = pic.rgb.len() as f64;
    let luma: Vec<f64> = pic
        .rgb
        .iter()
        .map(|p| 0.299 * f64::from(p[0]) + 0.587 * f64::from(p[1]) + 0.114 * f64::from(p[2]))
        .collect();
    let mean = luma.iter().sum::<f64>() / n;
    let sd = (luma.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / n).sqrt();
    assert!(sd > 8.0, "{what} looks blank: luminance sd {sd:.1}");
    let sky = pic.rgb.iter().filter(|p| is_sky(**p)).count() as f64 / n;
    let green = pic.rgb.iter().filter(|p| is_green(**p)).count() as f64 / n;
    assert!(
        sky < 0.5,
        "{what}: {:.0}% sky, expected mostly ground and grass",
        sky * 100.0
    );
    assert!(
        green > 0.15,
        "{what}: only {:.1}% green (grass)",
        green * 100.0
    );
}

/// The two pictures differ, and where they differ is grass and ground, not sky.
fn check_moved(a: &Picture, b: &Picture, what: &str) {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let changed: Vec<usize> = (0..a.rgb.len())
        .filter(|&i| (0..3).any(|c| (i32::from(a.rgb[i][c]) - i32::from(b.rgb[i][c])).abs() > 24))
        .collect();
    let frac = changed.len() as f64 / a.rgb.len() as f64;
    assert!(
        frac > 0.005,
        "{what}: only {:.2}% of pixels changed",
        frac * 100.0
    );
    let in_field = changed
        .iter()
        .filter(|&&i| !is_sky(a.rgb[i]) || !is_sky(b.rgb[i]))
        .count() as f64
        / changed.len() as f64;
    assert!(
        in_field > 0.9,
        "{what}: changes outside the field ({:.0}% inside)",
        in_field * 100.0
    );
}

fn assert_ran(output: &Output, path: &Path, what: &str) {
    assert!(
        output.status.success(),
        "{what}: status {:?}\n{}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(
        path.is_file(),
        "{what}: no screenshot at {}",
        path.display()
    );
}

/// Renders at t = 0 and t = 3.7 (`window`: under Xvfb, else offscreen) and checks both
/// pictures and the change between them.
fn two_times_show_grass_that_moves(what: &str, window: bool) {
    let (pa, oa) = screenshot(&format!("{what}-0.png"), "0", window, &[]);
    assert_ran(&oa, &pa, &format!("{what} at t = 0"));
    let (pb, ob) = screenshot(&format!("{what}-3.7.png"), "3.7", window, &[]);
    assert_ran(&ob, &pb, &format!("{what} at t = 3.7"));
    let (a, b) = (load(&pa), load(&pb));
    check_scene(&a, &format!("{what} at t = 0"));
    check_scene(&b, &format!("{what} at t = 3.7"));
    check_moved(&a, &b, what);
}

#[test]
fn offscreen_screenshots_show_grass_that_moves() {
    if !vulkan_driver() {
        return not_run("offscreen render test", NO_DRIVER);
    }
    two_times_show_grass_that_moves("offscreen", false);
}

#[test]
fn window_screenshots_under_xvfb_show_grass_that_moves() {
    if !vulkan_driver() {
        return not_run("window render test", NO_DRIVER);
    }
    if !on_path("xvfb-run") {
        return not_run(
            "window render test",
            "xvfb-run is not installed (Debian: apt-get install xvfb xauth)",
        );
    }
    two_times_show_grass_that_moves("window", true);
}

/// Straw to gold: red over green over blue, well clear of blue.
fn is_golden(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    r >= g && g > b + 20
}

#[test]
fn a_style_dresses_the_meadow() {
    if !vulkan_driver() {
        return not_run("style render test", NO_DRIVER);
    }
    let (path, output) = screenshot("style-wheat.png", "3.7", false, &["--style", "wheat"]);
    assert_ran(&output, &path, "--style wheat");
    let pic = load(&path);
    let n = pic.rgb.len() as f64;
    let golden = pic.rgb.iter().filter(|p| is_golden(**p)).count() as f64 / n;
    let green = pic.rgb.iter().filter(|p| is_green(**p)).count() as f64 / n;
    // The default meadow is over 15% green (`check_scene`); wheat is gold, not green.
    assert!(
        golden > 0.15 && green < 0.05,
        "--style wheat: {:.1}% golden, {:.1}% green",
        golden * 100.0,
        green * 100.0
    );
}

#[test]
fn a_minimap_shows_the_meadow_from_above_in_the_corner() {
    if !vulkan_driver() {
        return not_run("minimap render test", NO_DRIVER);
    }
    let (path, output) = screenshot("minimap.png", "3.7", false, &["--minimap"]);
    assert_ran(&output, &path, "--minimap");
    let pic = load(&path);
    check_scene(&pic, "--minimap");
    // The minimap's square, 280 pixels a side, 16 from the right and 60 from the top
    // (where the main view shows sky): the meadow seen from above, 12.6 m of it in a
    // view 25 m across (a quarter of the square), green.
    let (x0, y0, side) = (pic.width - 16 - 280, 60, 280);
    let at = |x: usize, y: usize| pic.rgb[y * pic.width + x];
    let green = (y0..y0 + side)
        .flat_map(|y| (x0..x0 + side).map(move |x| (x, y)))
        .filter(|&(x, y)| is_green(at(x, y)))
        .count() as f64
        / (side * side) as f64;
    // Beside it, over its top, the main view's sky (the horizon is lower down).
    let sky = (y0 - 40..y0 + 10)
        .filter(|&y| is_sky(at(x0 - 30, y)))
        .count();
    assert!(
        green > 0.15 && sky > 45,
        "--minimap: {:.1}% of the minimap green, {sky} of 50 sky pixels beside it",
        green * 100.0
    );
}

#[test]
fn a_recording_is_frames_and_an_animated_gif_of_the_wind() {
    if !vulkan_driver() {
        return not_run("record render test", NO_DRIVER);
    }
    let dir = out_dir().join("record");
    let _ = std::fs::remove_dir_all(&dir);
    let output = Command::new(EXE)
        .args(["--record", dir.to_str().expect("a UTF-8 path")])
        .args([
            "--frames",
            "3",
            "--blades",
            "20000",
            "--start-time",
            "3.7",
            "--no-panel",
        ])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("the sandbox runs");
    let out = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success() && out.contains("recorded 3 frames"),
        "--record: {:?}\n{out}\n{}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    let first = load(&dir.join("frame_0000.png"));
    let last = load(&dir.join("frame_0002.png"));
    check_scene(&first, "--record's first frame");
    check_moved(&first, &last, "--record's frames 1/15 s apart");
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let file = std::fs::File::open(dir.join("record.gif")).expect("the GIF");
    let mut gif = options.read_info(file).expect("a GIF");
    assert_eq!((gif.width(), gif.height()), (640, 360), "half the view");
    let mut frames = 0;
    while let Some(frame) = gif.read_next_frame().expect("a frame") {
        assert!(frame.delay > 0, "it plays at the wind's pace");
        frames += 1;
    }
    assert_eq!(frames, 3);
}

#[test]
fn no_display_without_screenshot_says_what_to_do() {
    let output = Command::new(EXE)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("the sandbox runs");
    assert_eq!(output.status.code(), Some(2));
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    if vulkan_driver() {
        assert!(err.contains("--screenshot"), "{err}");
    } else {
        assert!(err.contains("mesa-vulkan-drivers"), "{err}");
    }
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_flags_exit_2_with_one_line() {
    for args in [
        &["--blades", "-1"][..],
        &["--frames", "0"],
        &["--start-time", "nan"],
        // Render times and the stats line are printed with a screenshot's frame time.
        &["--gpu-times"],
        &["--stats"],
        // A size is WIDTHxHEIGHT within 16 to 8192; multisampling 1, 2, 4 or 8.
        &["--resolution", "0x720"],
        &["--resolution", "1280"],
        &["--msaa", "3"],
        // A recording is not a screenshot, nor a grid of styles one style.
        &["--record", "x", "--screenshot", "y.png"],
        &["--style-grid", "g.png", "--style", "wheat"],
        // A style is a name in the styles folder.
        &["--style", "../presets/calm"],
        &["--style", "no_such_style"],
        // A quality is one of the four tiers.
        &["--quality", "epic"],
    ] {
        let output = Command::new(EXE)
            .args(args)
            .output()
            .expect("the sandbox runs");
        assert_eq!(output.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&output.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        if args.get(1) == Some(&"no_such_style") {
            assert!(err.contains("wheat") && err.contains("meadow"), "{err}");
        }
    }
}

/// The number after `"key":` in `line` (the first such key).
fn figure(line: &str, key: &str) -> f64 {
    let at = line
        .find(&format!("\"{key}\":"))
        .unwrap_or_else(|| panic!("no {key} in {line}"));
    let rest = &line[at + key.len() + 3..];
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(rest.len());
    rest[..end]
        .parse()
        .unwrap_or_else(|_| panic!("{key} in {line}"))
}

#[test]
fn stats_prints_what_the_field_drew_a_frame_as_its_last_line() {
    if !vulkan_driver() {
        return not_run("stats render test", NO_DRIVER);
    }
    let (path, output) = screenshot(
        "stats.png",
        "3.7",
        false,
        &["--stats", "--resolution", "320x180", "--msaa", "1"],
    );
    assert_ran(&output, &path, "--stats");
    let out = String::from_utf8_lossy(&output.stdout);
    let line = out.trim_end().lines().last().expect("a last line");
    assert!(line.starts_with("stats {\"pixels\":"), "{out}");
    // The contract's keys, in its order.
    let keys = [
        "\"pixels\":",
        "\"frames\":",
        "\"instance_bytes\":",
        "\"posed\":",
        "\"kept\":",
        "\"main\":{\"vertices\":",
        "\"fragments\":",
        "\"shadow\":{\"vertices\":",
        "\"fragments\":",
        "\"frame_ms\":",
    ];
    let mut from = 0;
    for key in keys {
        let at = line[from..]
            .find(key)
            .unwrap_or_else(|| panic!("{key} in {line}"));
        from += at + key.len();
    }
    assert!(line.ends_with('}'), "{line}");
    assert_eq!(figure(line, "pixels"), 320.0 * 180.0, "{line}");
    // The meadow's 6 segments: a 64-byte instance (no view needs the previous pose).
    assert_eq!(figure(line, "instance_bytes"), 64.0, "{line}");
    assert!(figure(line, "frames") >= 1.0, "{line}");
    let (posed, kept) = (figure(line, "posed"), figure(line, "kept"));
    assert!(kept > 1000.0 && posed >= kept, "{line}");
    let main = figure(line, "vertices");
    // Each kept blade is at least a far ribbon of 2 joints (4 vertices).
    assert!(main >= 4.0 * 1000.0, "{line}");
    assert!(figure(line, "frame_ms") > 0.0, "{line}");
    // The software driver has pipeline statistics: the main pass's fragments are counted.
    assert!(figure(line, "fragments") > 0.0, "{line}");
}

#[test]
fn each_quality_tier_draws_and_costs_no_more_than_the_tier_above() {
    if !vulkan_driver() {
        return not_run("quality tiers render test", NO_DRIVER);
    }
    // Ultra first, down to Low: (tier, main vertices, main fragments).
    let mut tiers: Vec<(&str, f64, f64)> = Vec::new();
    for tier in ["ultra", "high", "medium", "low"] {
        let (path, output) = screenshot(
            &format!("quality_{tier}.png"),
            "3.7",
            false,
            &[
                "--stats",
                "--quality",
                tier,
                "--resolution",
                "320x180",
                "--msaa",
                "1",
            ],
        );
        assert_ran(&output, &path, tier);
        let out = String::from_utf8_lossy(&output.stdout);
        let line = out.trim_end().lines().last().expect("a last line");
        let (kept, vertices, fragments) = (
            figure(line, "kept"),
            figure(line, "vertices"),
            figure(line, "fragments"),
        );
        println!("{tier}: {line}");
        assert!(kept > 100.0 && fragments > 0.0, "{tier} draws: {line}");
        tiers.push((tier, vertices, fragments));
    }
    for pair in tiers.windows(2) {
        let ((above, va, fa), (below, vb, fb)) = (pair[0], pair[1]);
        assert!(
            vb <= va && fb <= fa,
            "{below} ({vb} vertices, {fb} fragments) costs more than {above} ({va}, {fa})"
        );
    }
    let (low, high) = (tiers[3], tiers[1]);
    assert!(
        low.1 < high.1 && low.2 < high.2,
        "low costs less than high: {low:?} against {high:?}"
    );
}

/// Bare soil: brown, red over green over blue.
fn is_soil(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    r > g && g > b && r - b > 25
}

#[test]
fn the_meadow_goes_on_to_a_horizon_under_a_sky_with_no_band_of_bare_ground() {
    if !vulkan_driver() {
        return not_run("horizon render test", NO_DRIVER);
    }
    let (path, output) = screenshot(
        "horizon.png",
        "3.7",
        false,
        &["--resolution", "640x360", "--msaa", "1"],
    );
    assert_ran(&output, &path, "the horizon");
    let pic = load(&path);
    let row = |y: usize| &pic.rgb[y * pic.width..(y + 1) * pic.width];
    let share = |y: usize, f: fn([u8; 3]) -> bool| {
        row(y).iter().filter(|p| f(**p)).count() as f64 / pic.width as f64
    };
    // The share of sky in a row's right quarter (the HUD's box is at the top left).
    let right = |y: usize| {
        let r = &row(y)[pic.width * 3 / 4..];
        r.iter().filter(|p| is_sky(**p)).count() as f64 / r.len() as f64
    };
    // Sky above: the top rows are sky (a gradient of blues, unlit, under the HUD's
    // white text), with no grass or ground in them.
    for y in 0..pic.height / 20 {
        assert!(right(y) > 0.6, "row {y} is not sky");
        assert!(
            share(y, is_green) + share(y, is_soil) < 0.01,
            "row {y} has ground in it"
        );
    }
    // The horizon: the first row that is mostly not sky; there is one, and ground below.
    let horizon = (0..pic.height)
        .find(|&y| right(y) < 0.5)
        .expect("a horizon in the picture");
    assert!(
        horizon < pic.height * 2 / 3,
        "the horizon at row {horizon} of {}",
        pic.height
    );
    // Along it and a tenth of the picture below, no band of bare soil where a plane stops:
    // the ground goes on in the meadow's far colour into the fog.
    let band = horizon..(horizon + pic.height / 10).min(pic.height);
    let soil = band.clone().map(|y| share(y, is_soil)).sum::<f64>() / band.len() as f64;
    println!(
        "horizon at row {horizon} of {}; {:.2}% bare soil along it",
        pic.height,
        soil * 100.0
    );
    assert!(
        soil < 0.02,
        "{:.1}% of the band along the horizon is bare soil",
        soil * 100.0
    );
}
