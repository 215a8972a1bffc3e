//! `grass-wind`: blade poses and the wind of the blade-and-wind model, from the command
//! line.
//!
//! - `grass-wind pose --time 0,1.25 --segments 8` prints one JSON object per time.
//! - `grass-wind wind --from 0 --to 10 --step 0.1` prints `t,omega` as CSV.
//!
//! A bad value exits with status 2 and one line on stderr that names it and its limit.

use std::io::{self, BufWriter, Write};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use grass_wind::{BladeShape, Influence, MAX_SEGMENTS, WindNoise, wind_value};

/// The most rows `grass-wind wind` prints.
const MAX_ROWS: u64 = 10_000_000;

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
}

#[derive(Debug, Args)]
struct PoseArgs {
    /// Times in seconds, comma-separated; may be negative (`--time -2.5,3`).
    #[arg(long = "time", value_name = "T[,T…]", required = true, value_delimiter = ',',
          allow_hyphen_values = true, value_parser = parse_time)]
    times: Vec<f64>,
    /// Blade height H: finite and > 0.
    #[arg(long, value_name = "H", default_value = "1", allow_hyphen_values = true,
          value_parser = parse_height)]
    height: f32,
    /// Number of segments N, from 1 to 1024.
    #[arg(long, value_name = "N", default_value = "8", allow_hyphen_values = true,
          value_parser = parse_segments)]
    segments: u32,
    /// Influence curve: `linear` (S), `power:P` (S^P) or `power-linear:P` (S^P + S), with P finite and > 0.
    #[arg(long, value_name = "CURVE", default_value = "linear", value_parser = parse_influence)]
    influence: Influence,
    /// Wind strength s in [0, 1]: the blade bends under s·ω(t).
    #[arg(long, value_name = "S", default_value = "1", allow_hyphen_values = true,
          value_parser = parse_strength)]
    strength: f64,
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
}

fn parse_f64(name: &str, s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| format!("{name} = {s} is not a number"))
}

fn parse_time(s: &str) -> Result<f64, String> {
    let t = parse_f64("time", s)?;
    if t.is_finite() {
        Ok(t)
    } else {
        Err(format!("time = {s} is invalid: must be finite"))
    }
}

fn parse_height(s: &str) -> Result<f32, String> {
    let h = parse_f64("height", s)?;
    if h.is_finite() && h > 0.0 && h <= f64::from(f32::MAX) {
        Ok(h as f32)
    } else {
        Err(format!("height = {s} is invalid: must be finite and > 0"))
    }
}

fn parse_segments(s: &str) -> Result<u32, String> {
    let limit = || format!("segments = {s} is invalid: must be an integer in 1..={MAX_SEGMENTS}");
    let n: i64 = s.trim().parse().map_err(|_| limit())?;
    u32::try_from(n)
        .ok()
        .and_then(|n| grass_wind::check_segments(n).ok())
        .ok_or_else(limit)
}

fn parse_strength(s: &str) -> Result<f64, String> {
    let v = parse_f64("strength", s)?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("strength = {s} is invalid: must be in [0, 1]"))
    }
}

fn parse_step(s: &str) -> Result<f64, String> {
    let v = parse_f64("step", s)?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("step = {s} is invalid: must be finite and > 0"))
    }
}

fn parse_influence(s: &str) -> Result<Influence, String> {
    let bad_p = |p: &str| format!("influence p = {p} is invalid: must be finite and > 0");
    let exponent = |p: &str| -> Result<f32, String> {
        let v: f64 = p.trim().parse().map_err(|_| bad_p(p))?;
        if v.is_finite() && v > 0.0 && v <= f64::from(f32::MAX) {
            Ok(v as f32)
        } else {
            Err(bad_p(p))
        }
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

/// A fault to report: one line on stderr, exit status 2.
struct Fault(String);

fn pose(args: &PoseArgs, out: &mut impl Write) -> Result<(), Fault> {
    let blade = BladeShape::new(args.height, args.segments)
        .and_then(|b| b.with_influence(args.influence))
        .map_err(|e| Fault(e.to_string()))?;
    let wind = WindNoise::default();
    let mut joints = vec![glam::DVec2::ZERO; blade.segments() as usize + 1];
    for &t in &args.times {
        let omega = wind.omega(t);
        blade.reference_joints_into(wind_value(omega, 0.0, args.strength), &mut joints);
        let mut line = format!(
            "{{\"time\":{},\"omega\":{},\"joints\":[",
            json(t),
            json(omega)
        );
        for (i, j) in joints.iter().enumerate() {
            if i > 0 {
                line.push(',');
            }
            line.push_str(&format!("[{},{}]", json(j.x), json(j.y)));
        }
        line.push_str("]}");
        writeln!(out, "{line}").map_err(io_fault)?;
    }
    Ok(())
}

fn wind(args: &WindArgs, out: &mut impl Write) -> Result<(), Fault> {
    if args.to < args.from {
        return Err(Fault(format!(
            "to = {} is invalid: must be >= from ({})",
            args.to, args.from
        )));
    }
    // Rows are A + k·D, so no error builds up over many steps; B counts when within
    // a millionth of a step of the last row.
    let steps = ((args.to - args.from) / args.step + 1e-6).floor();
    if steps.is_nan() || steps >= MAX_ROWS as f64 {
        return Err(Fault(format!(
            "step = {} is invalid: gives more than {MAX_ROWS} rows from {} to {}",
            args.step, args.from, args.to
        )));
    }
    let wind = WindNoise::default();
    writeln!(out, "t,omega").map_err(io_fault)?;
    for k in 0..=steps as u64 {
        let t = args.from + k as f64 * args.step;
        writeln!(out, "{},{}", json(t), json(wind.omega(t))).map_err(io_fault)?;
    }
    Ok(())
}

/// A finite f64 as the shortest text that reads back to the same value.
fn json(v: f64) -> String {
    format!("{v:?}")
}

fn io_fault(e: io::Error) -> Fault {
    Fault(format!("cannot write the output: {e}"))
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
    }
    .and_then(|()| out.flush().map_err(io_fault));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A closed pipe (`| head`) is the reader's choice, not a fault.
        Err(Fault(msg)) if msg.contains("Broken pipe") => ExitCode::SUCCESS,
        Err(Fault(msg)) => {
            eprintln!("error: {msg}");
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
    fn json_numbers_round_trip() {
        for v in [0.1, -2.5, 1e-7, 86400.5, 0.144884739272, -0.0, 1e300] {
            assert_eq!(json(v).parse::<f64>(), Ok(v));
        }
    }
}
