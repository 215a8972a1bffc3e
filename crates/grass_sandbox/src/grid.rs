//! `--style-grid OUT.png`: the sandbox run once for each shipped style (as
//! `--style NAME --screenshot`), the pictures laid out three a row at half size, in the
//! styles' order by name, into one PNG.

use std::path::Path;
use std::process::{Command, ExitCode};

use crate::args::{Args, style_names};
use crate::record::Rgba;

/// The grid's columns.
pub const GRID_COLUMNS: u32 = 3;

/// The widest a tile is, in pixels.
pub const TILE_WIDTH: u32 = 640;

/// Renders every style and writes the grid to `out`.
pub fn style_grid(out: &Path, args: &Args) -> ExitCode {
    let exe = match std::env::current_exe() {
        Ok(exe) => exe,
        Err(e) => {
            eprintln!("error: the sandbox's own path is unknown: {e}");
            return ExitCode::from(3);
        }
    };
    let dir = std::env::temp_dir().join(format!("grass-sandbox-grid-{}", std::process::id()));
    if let Err(e) = std::fs::create_dir_all(&dir) {
        eprintln!("error: {}: {e}", dir.display());
        return ExitCode::from(3);
    }
    let names = style_names();
    let mut tiles = Vec::new();
    for name in &names {
        let shot = dir.join(format!("{name}.png"));
        let mut command = Command::new(&exe);
        command
            .args(["--style", name, "--no-panel"])
            .arg("--screenshot")
            .arg(&shot)
            .args(["--frames", &args.frames.to_string()])
            .args(["--start-time", &args.start_time.to_string()])
            .args(["--blades", &args.blades.to_string()]);
        if args.offscreen {
            command.arg("--offscreen");
        }
        let tile = match command.status() {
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
    let _ = std::fs::remove_dir_all(&dir);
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
