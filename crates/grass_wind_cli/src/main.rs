//! `grass-wind`: blade poses and the wind of the blade-and-wind model, from the command
//! line.
//!
//! - `grass-wind pose --time 0,1.25 --segments 8` prints one JSON object per time.
//! - `grass-wind wind --from 0 --to 10 --step 0.1` prints `t,omega` as CSV.
//! - `grass-wind bench --blades 100000 --json` times the plugin in a headless app.
//!
//! A bad value exits with status 2 and one line on stderr that names it and its limit.

use std::io::{self, BufWriter, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use bevy_grass_wind::headless::{GridOptions, grid_app};
use bevy_grass_wind::presets::GrassPreset;
use bevy_grass_wind::{Solver, WindModel};
use clap::{Args, Parser, Subcommand};
use grass_wind::check::{check_exponent, check_height, check_segments, check_strength, check_time};
use grass_wind::{BladeShape, Influence, MAX_SEGMENTS, ModelError, WindNoise, wind_value};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

/// The most rows `grass-wind wind` prints.
const MAX_ROWS: u64 = 10_000_000;

/// The most segments (blades × segments) `bench` poses: each takes about 12 bytes of
/// poses and transforms, so the benchmark's memory stays near 1.2 GB at most (each
/// count alone is checked too).
const MAX_BENCH_SEGMENTS: u64 = 100_000_000;

/// Blade poses and the wind of the blade-and-wind model.
#[derive(Debug, Parser)]
#[command(name = "grass-wind", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print a blade's joints at one or more times, one JSON object per line:
    /// `{"time":T,"omega":W,"joints":[[x0,y0],…]}` in the model's 2-D coordinates
    /// (x along the wind, y up; N+1 joints, root first). `omega` is ω(t) before the
    /// strength scales it.
    Pose(PoseArgs),
    /// Print ω(t) as CSV (`t,omega`) for t = from, from + step, … up to `to`.
    Wind(WindArgs),
    /// Time the plugin in a headless app: N blades of height 1 in a grid, the default
    /// wind, 1/60 s per tick, one warm-up tick not counted. With `--json` it prints one
    /// line: {"blades","segments","ticks","threads","solver","seconds","segments_per_second"},
    /// where segments_per_second = blades × segments × ticks / seconds.
    Bench(BenchArgs),
}

#[derive(Debug, Args)]
struct BenchArgs {
    /// Number of blades N, from 1 to 10,000,000.
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = parse_blades)]
    blades: usize,
    /// Segments per blade, from 1 to 1024.
    #[arg(long, value_name = "S", default_value = "8", allow_hyphen_values = true,
          value_parser = parse_segments)]
    segments: u32,
    /// Ticks to time, from 1 to 1,000,000 (after one warm-up tick).
    #[arg(long, value_name = "K", default_value = "100", allow_hyphen_values = true,
          value_parser = parse_ticks)]
    ticks: u32,
    /// Worker threads, from 1 to 1024 (default: as many as the machine has).
    #[arg(long, value_name = "T", allow_hyphen_values = true, value_parser = parse_threads)]
    threads: Option<usize>,
    /// The solver: `fast` (polynomial, f32) or `reference` (the formulas in f64).
    #[arg(long, value_name = "SOLVER", default_value = "fast", value_parser = parse_solver)]
    solver: Solver,
    /// Print one JSON line instead of a sentence.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Args)]
struct PoseArgs {
    /// Times in seconds, comma-separated; may be negative (`--time -2.5,3`).
    #[arg(long = "time", value_name = "T[,T…]", required = true, value_delimiter = ',',
          allow_hyphen_values = true, value_parser = parse_time)]
    times: Vec<f64>,
    /// Blade height H: finite and > 0 [default: 1, or the preset's].
    #[arg(long, value_name = "H", allow_hyphen_values = true, value_parser = parse_height)]
    height: Option<f32>,
    /// Number of segments N, from 1 to 1024 [default: 8, or the preset's].
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = parse_segments)]
    segments: Option<u32>,
    /// Influence curve: `linear` (S), `power:P` (S^P) or `power-linear:P` (S^P + S), with
    /// P finite and > 0 [default: linear, or the preset's].
    #[arg(long, value_name = "CURVE", value_parser = parse_influence)]
    influence: Option<Influence>,
    /// Wind strength s in [0, 1]: the blade bends under s·ω(t) [default: 1, or the
    /// preset's first wind's].
    #[arg(long, value_name = "S", allow_hyphen_values = true, value_parser = parse_strength)]
    strength: Option<f64>,
    /// A preset file (RON, as in `assets/presets/`): its first global wind (layers,
    /// strength, steady part) and its blade settings; the flags above override it.
    #[arg(long, value_name = "FILE")]
    preset: Option<PathBuf>,
}

#[derive(Debug, Args)]
struct WindArgs {
    /// First time, in seconds (may be negative).
    #[arg(long, value_name = "A", allow_hyphen_values = true, value_parser = parse_time)]
    from: f64,
    /// Last time, in seconds: ≥ `--from`. It is printed when it falls on a step.
    #[arg(long, value_name = "B", allow_hyphen_values = true, value_parser = parse_time)]
    to: f64,
    /// Time between rows, in seconds: finite and > 0 (at most 10,000,000 rows in all).
    #[arg(long, value_name = "D", allow_hyphen_values = true, value_parser = parse_step)]
    step: f64,
    /// A preset file (RON): ω of its first global wind's layers instead of the seed's.
    #[arg(long, value_name = "FILE")]
    preset: Option<PathBuf>,
}

fn parse_f64(name: &str, s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| format!("{name} = {s} is not a number"))
}

/// The message of a value typed as `s` that a model check refused: the check's field
/// and limit, the value as typed.
fn invalid(s: &str, e: ModelError) -> String {
    format!("{} = {s} is invalid: {}", e.field, e.limit)
}

fn parse_time(s: &str) -> Result<f64, String> {
    check_time(parse_f64("time", s)?).map_err(|e| invalid(s, e))
}

fn parse_height(s: &str) -> Result<f32, String> {
    // Past f32's range the value becomes infinite, which the check refuses.
    check_height(parse_f64("height", s)? as f32).map_err(|e| invalid(s, e))
}

fn parse_segments(s: &str) -> Result<u32, String> {
    let limit = || format!("segments = {s} is invalid: must be in 1..={MAX_SEGMENTS}");
    let n: i64 = s.trim().parse().map_err(|_| limit())?;
    let n = u32::try_from(n).map_err(|_| limit())?;
    check_segments(n).map_err(|e| invalid(s, e))
}

fn parse_strength(s: &str) -> Result<f64, String> {
    check_strength(parse_f64("strength", s)?).map_err(|e| invalid(s, e))
}

/// The time between rows of `grass-wind wind`: finite and > 0.
fn parse_step(s: &str) -> Result<f64, String> {
    let v = parse_f64("step", s)?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("step = {s} is invalid: must be finite and > 0"))
    }
}

fn parse_influence(s: &str) -> Result<Influence, String> {
    let exponent = |p: &str| -> Result<f32, String> {
        let v = parse_f64("influence.p", p)?;
        check_exponent(v as f32).map_err(|e| invalid(p, e))
    };
    match s.split_once(':') {
        None if s == "linear" => Ok(Influence::Linear),
        Some(("power", p)) => exponent(p).map(Influence::Power),
        Some(("power-linear", p)) => exponent(p).map(Influence::PowerPlusLinear),
        _ => Err(format!(
            "influence = {s} is unknown: must be linear, power:P or power-linear:P"
        )),
    }
}

fn parse_count(name: &str, s: &str, max: u64) -> Result<u64, String> {
    let limit = || format!("{name} = {s} is invalid: must be an integer in 1..={max}");
    let n: i64 = s.trim().parse().map_err(|_| limit())?;
    u64::try_from(n)
        .ok()
        .filter(|n| (1..=max).contains(n))
        .ok_or_else(limit)
}

fn parse_blades(s: &str) -> Result<usize, String> {
    parse_count("blades", s, 10_000_000).map(|n| n as usize)
}

fn parse_ticks(s: &str) -> Result<u32, String> {
    parse_count("ticks", s, 1_000_000).map(|n| n as u32)
}

fn parse_threads(s: &str) -> Result<usize, String> {
    parse_count("threads", s, 1024).map(|n| n as usize)
}

fn parse_solver(s: &str) -> Result<Solver, String> {
    s.parse::<Solver>().map_err(|e| e.to_string())
}

/// A fault to report: one line on stderr, exit status 2.
enum Fault {
    /// A value or a file that is wrong: the message says which and why.
    Input(String),
    /// The output could not be written.
    Output(io::Error),
}

impl Fault {
    fn input(message: impl Into<String>) -> Self {
        Fault::Input(message.into())
    }
}

/// The preset named by `--preset`, if any; a missing or broken file is a fault naming
/// the file, the line and what was wrong.
fn read_preset(path: Option<&PathBuf>) -> Result<Option<GrassPreset>, Fault> {
    path.map(|p| {
        GrassPreset::load_file(p).map_err(|e| Fault::input(e.to_string().replace('\n', " ")))
    })
    .transpose()
}

/// The wind of a preset's first global wind, or the seed's.
fn preset_wind(preset: Option<&GrassPreset>) -> WindModel {
    match preset {
        Some(p) => p.winds.first().cloned().unwrap_or_else(|| {
            WindModel::default()
                .with_noise(WindNoise::none())
                .with_strength(0.0)
        }),
        None => WindModel::default(),
    }
}

fn pose(args: &PoseArgs, out: &mut impl Write) -> Result<(), Fault> {
    let preset = read_preset(args.preset.as_ref())?;
    let wind = preset_wind(preset.as_ref());
    let settings = preset
        .as_ref()
        .map(|p| p.blades.clone())
        .unwrap_or_default();
    let blade = BladeShape::from_parts(
        args.height.or(settings.height).unwrap_or(1.0),
        args.segments.or(settings.segments).unwrap_or(8),
        args.influence
            .or(settings.influence)
            .unwrap_or(Influence::Linear),
        settings.stiffness.unwrap_or(1.0),
    )
    .map_err(|e| Fault::input(e.to_string()))?;
    let strength = args.strength.unwrap_or(wind.strength);
    let mut joints = vec![glam::DVec2::ZERO; blade.segments() as usize + 1];
    for &t in &args.times {
        let omega = wind.noise.omega(t);
        blade.reference_joints_into(wind_value(omega, wind.mean, strength), &mut joints);
        let line = PoseLine {
            time: t,
            omega,
            joints: joints.iter().map(|j| [j.x, j.y]).collect(),
        };
        write_json(out, &line)?;
    }
    Ok(())
}

/// One line of `grass-wind pose`.
#[derive(Serialize)]
struct PoseLine {
    time: f64,
    omega: f64,
    /// `[x, y]` in the model's 2-D coordinates, root first.
    joints: Vec<[f64; 2]>,
}

/// The line of `grass-wind bench --json`.
#[derive(Serialize)]
struct BenchLine {
    blades: usize,
    segments: u32,
    ticks: u32,
    threads: usize,
    solver: String,
    seconds: f64,
    segments_per_second: f64,
}

/// Writes `value` as one line of JSON.
fn write_json(out: &mut impl Write, value: &impl Serialize) -> Result<(), Fault> {
    serde_json::to_writer(&mut *out, value).map_err(|e| Fault::Output(e.into()))?;
    writeln!(out).map_err(Fault::Output)
}

fn wind(args: &WindArgs, out: &mut impl Write) -> Result<(), Fault> {
    if args.to < args.from {
        return Err(Fault::input(format!(
            "to = {} is invalid: must be >= from ({})",
            args.to, args.from
        )));
    }
    // Rows are A + k·D, so no error builds up over many steps; B counts when within
    // a millionth of a step of the last row.
    let steps = ((args.to - args.from) / args.step + 1e-6).floor();
    if steps.is_nan() || steps >= MAX_ROWS as f64 {
        return Err(Fault::input(format!(
            "step = {} is invalid: gives more than {MAX_ROWS} rows from {} to {}",
            args.step, args.from, args.to
        )));
    }
    let preset = read_preset(args.preset.as_ref())?;
    let wind = preset_wind(preset.as_ref()).noise;
    writeln!(out, "t,omega").map_err(Fault::Output)?;
    for k in 0..=steps as u64 {
        let t = args.from + k as f64 * args.step;
        writeln!(out, "{},{}", number(t), number(wind.omega(t))).map_err(Fault::Output)?;
    }
    Ok(())
}

fn bench(args: &BenchArgs, out: &mut impl Write) -> Result<(), Fault> {
    let total = args.blades as u64 * u64::from(args.segments);
    if total > MAX_BENCH_SEGMENTS {
        return Err(Fault::input(format!(
            "blades × segments = {} × {} = {total} is invalid: must be at most \
             {MAX_BENCH_SEGMENTS} (the benchmark's memory budget, about 1.2 GB)",
            args.blades, args.segments
        )));
    }
    let threads = args.threads.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    let mut app = grid_app(&GridOptions {
        blades: args.blades,
        segments: args.segments,
        threads: Some(threads),
        solver: args.solver,
        ..GridOptions::default()
    });
    app.update(); // warm-up: the blades' constants are prepared here
    let progress = progress_bar(args.ticks);
    let start = Instant::now();
    for _ in 0..args.ticks {
        app.update();
        progress.inc(1);
    }
    let seconds = start.elapsed().as_secs_f64();
    progress.finish_and_clear();
    let updates = args.blades as f64 * f64::from(args.segments) * f64::from(args.ticks);
    let per_second = updates / seconds;
    if args.json {
        return write_json(
            out,
            &BenchLine {
                blades: args.blades,
                segments: args.segments,
                ticks: args.ticks,
                threads,
                solver: args.solver.to_string(),
                seconds,
                segments_per_second: per_second,
            },
        );
    }
    writeln!(
        out,
        "{} blades × {} segments, {} ticks on {} threads ({} solver): {:.3} s, {:.1} M segments/s, {:.3} ms per tick",
        args.blades,
        args.segments,
        args.ticks,
        threads,
        args.solver,
        seconds,
        per_second / 1e6,
        seconds * 1e3 / f64::from(args.ticks)
    )
    .map_err(Fault::Output)
}

/// A bar of ticks on stderr (drawn only when stderr is a terminal).
fn progress_bar(ticks: u32) -> ProgressBar {
    let bar = ProgressBar::new(u64::from(ticks));
    if let Ok(style) = ProgressStyle::with_template("[{bar:30}] {pos}/{len} ticks, {elapsed}") {
        bar.set_style(style.progress_chars("#> "));
    }
    bar.enable_steady_tick(Duration::from_millis(250));
    bar
}

/// A finite f64 as the shortest text that reads back to the same value.
fn number(v: f64) -> String {
    format!("{v:?}")
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            let text = e.render().to_string();
            // The first paragraph of clap's message, on one line.
            let line: Vec<&str> = text
                .lines()
                .skip_while(|l| l.trim().is_empty())
                .take_while(|l| !l.trim().is_empty())
                .map(str::trim)
                .collect();
            eprintln!("{}", line.join(" "));
            return ExitCode::from(2);
        }
    };
    let stdout = io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    let result = match &cli.command {
        Command::Pose(args) => pose(args, &mut out),
        Command::Wind(args) => wind(args, &mut out),
        Command::Bench(args) => bench(args, &mut out),
    }
    .and_then(|()| out.flush().map_err(Fault::Output));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A closed pipe (`| head`) is the reader's choice, not a fault.
        Err(Fault::Output(e)) if e.kind() == io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(Fault::Output(e)) => {
            eprintln!("error: cannot write the output: {e}");
            ExitCode::from(2)
        }
        Err(Fault::Input(message)) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn influence_parses() {
        assert_eq!(parse_influence("linear"), Ok(Influence::Linear));
        assert_eq!(parse_influence("power:2"), Ok(Influence::Power(2.0)));
        assert_eq!(
            parse_influence("power-linear:1.5"),
            Ok(Influence::PowerPlusLinear(1.5))
        );
        assert!(parse_influence("cubic").is_err());
        assert!(parse_influence("power:-1").is_err());
        assert!(parse_influence("power:nan").is_err());
    }

    #[test]
    fn numbers_round_trip() {
        for v in [0.1, -2.5, 1e-7, 86400.5, 0.144884739272, -0.0, 1e300] {
            assert_eq!(number(v).parse::<f64>(), Ok(v));
        }
    }

    #[test]
    fn solver_names_read_back() {
        for solver in Solver::ALL {
            assert_eq!(parse_solver(&solver.to_string()), Ok(solver));
        }
        assert!(parse_solver("quick").is_err());
    }
}
