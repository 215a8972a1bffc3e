//! `--style-grid OUT.png`: the sandbox run once for each shipped style (as
//! `--style NAME --screenshot`), the pictures laid out three a row at half size, in the
//! styles' order by name, into one PNG.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use crate::args::{Args, style_names};
use crate::rgba::Rgba;

/// The grid's columns.
pub const GRID_COLUMNS: u32 = 3;

/// The widest a tile is, in pixels.
pub const TILE_WIDTH: u32 = 640;

/// A folder removed when dropped, on success or error.
struct TempDir(PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The flags a style's own run gets: `--style NAME --screenshot SHOT`, and every flag
/// given to the grid that shapes the picture (frames, start time, blades or field size,
/// quality, resolution, multisampling, paused, offscreen, preset, walk, minimap, the
/// panel left out).
pub fn child_args(args: &Args, name: &str, shot: &Path) -> Vec<OsString> {
    let mut out: Vec<OsString> = ["--style", name, "--no-panel", "--screenshot"]
        .iter()
        .map(OsString::from)
        .collect();
    out.push(shot.into());
    let mut flag = |name: &str, value: String| {
        out.push(name.into());
        out.push(value.into());
    };
    flag("--frames", args.frames.to_string());
    flag("--start-time", args.start_time.to_string());
    match args.field_size {
        Some(side) => flag("--field-size", side.to_string()),
        None => flag("--blades", args.blades.to_string()),
    }
    flag("--walk", args.walk.to_string());
    flag("--quality", args.quality.name().to_owned());
    flag(
        "--resolution",
        format!("{}x{}", args.resolution.0, args.resolution.1),
    );
    flag("--msaa", args.msaa.to_string());
    if let Some(preset) = &args.preset {
        out.push("--preset".into());
        out.push(preset.into());
    }
    for (on, name) in [
        (args.paused, "--paused"),
        (args.offscreen, "--offscreen"),
        (args.minimap, "--minimap"),
    ] {
        if on {
            out.push(name.into());
        }
    }
    out
}

/// Renders every style and writes the grid to `out`.
pub fn style_grid(out: &Path, args: &Args) -> ExitCode {
    let exe = match std::env::current_exe() {
        Ok(exe) => exe,
        Err(e) => {
            eprintln!("error: the sandbox's own path is unknown: {e}");
            return ExitCode::from(3);
        }
    };
    let dir =
        TempDir(std::env::temp_dir().join(format!("grass-sandbox-grid-{}", std::process::id())));
    if let Err(e) = std::fs::create_dir_all(&dir.0) {
        eprintln!("error: {}: {e}", dir.0.display());
        return ExitCode::from(3);
    }
    let names = style_names();
    let mut tiles = Vec::new();
    for name in &names {
        let shot = dir.0.join(format!("{name}.png"));
        let tile = match Command::new(&exe)
            .args(child_args(args, name, &shot))
            .status()
        {
            Ok(status) if status.success() => Rgba::load_png(&shot),
            Ok(status) => Err(format!("the sandbox exited with {status}")),
            Err(e) => Err(e.to_string()),
        };
        match tile {
            Ok(tile) => {
                println!("rendered style {name}");
                tiles.push(tile);
            }
            Err(e) => {
                eprintln!("error: style {name}: {e}");
                return ExitCode::from(3);
            }
        }
    }
    drop(dir);
    let Some(grid) = Rgba::grid(&tiles, GRID_COLUMNS, TILE_WIDTH) else {
        eprintln!("error: no style in the styles folder");
        return ExitCode::from(3);
    };
    match grid.save_png(out) {
        Ok(()) => {
            println!(
                "a grid of {} styles into {}, left to right and top to bottom: {}",
                tiles.len(),
                out.display(),
                names.join(", ")
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(3)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    /// A style's run gets every flag that shapes the grid's picture: its arguments read
    /// back as the grid's own, but for the style and the screenshot.
    #[test]
    fn a_styles_run_gets_the_flags_given_to_the_grid() {
        for given in [
            &[
                "grass-sandbox",
                "--style-grid",
                "g.png",
                "--frames",
                "7",
                "--start-time",
                "-2.5",
                "--blades",
                "1234",
                "--paused",
                "--offscreen",
                "--walk",
                "1.5",
                "--minimap",
                "--preset",
                "p.ron",
                "--quality",
                "low",
                "--resolution",
                "640x360",
                "--msaa",
                "1",
            ][..],
            &[
                "grass-sandbox",
                "--style-grid",
                "g.png",
                "--field-size",
                "300",
            ][..],
        ] {
            let grid = Args::try_parse_from(given).expect("the grid's flags");
            let args = child_args(&grid, "lawn", Path::new("/tmp/lawn.png"));
            let child =
                Args::try_parse_from(std::iter::once(OsString::from("grass-sandbox")).chain(args))
                    .expect("the child's flags");
            assert_eq!(child.style.as_deref(), Some("lawn"));
            assert_eq!(
                child.screenshot.as_deref(),
                Some(Path::new("/tmp/lawn.png"))
            );
            assert!(child.no_panel && child.style_grid.is_none());
            assert_eq!(
                (
                    child.frames,
                    child.start_time,
                    child.blades,
                    child.field_size
                ),
                (grid.frames, grid.start_time, grid.blades, grid.field_size)
            );
            assert_eq!(
                (child.paused, child.offscreen, child.minimap, child.walk),
                (grid.paused, grid.offscreen, grid.minimap, grid.walk)
            );
            assert_eq!(child.preset, grid.preset);
            assert_eq!(
                (child.quality, child.resolution, child.msaa),
                (grid.quality, grid.resolution, grid.msaa)
            );
        }
    }

    #[test]
    fn a_temporary_folder_goes_on_error_too() {
        let path = std::env::temp_dir().join(format!("grass-grid-drop-{}", std::process::id()));
        std::fs::create_dir_all(&path).expect("made");
        std::fs::write(path.join("tile.png"), b"x").expect("written");
        drop(TempDir(path.clone()));
        assert!(!path.exists());
    }
}
