//! A trample map as bytes: [`TrampleMap::save`] and [`TrampleMap::load`].
//!
//! The format (little-endian): the magic `GWTRAMP2`, the cell size (`f32`), the number
//! of cells (`u32`), the clock time the map was saved at (`f64`), then each cell sorted
//! by (i, k): i, k (`i32`), depth (`f64`), direction X, Z (`f32`), stamp time (`f64`),
//! keep share (`f32`), cut time (`f64`). A loaded trail has the age it had when saved:
//! its times are moved by the loading clock's time less the saving one's. Maps of the
//! first version (`GWTRAMP1`, no save time, absolute times) are still read, as they are.
//!
//! Bytes that are not such a map are refused whole, with the map left as it was: a bad
//! header, bytes missing or left over, more cells than [`MAX_MAP_CELLS`], cells out of
//! order, or a cell whose value is out of range (a depth or keep share outside [0, 1], a
//! direction not of unit length within 1e-3, a stamp or cut time that is not finite or
//! lies past the save time).

use bevy::prelude::*;
use grass_wind::trample::{MAX_MAP_CELLS, TrampleCell};

use super::{TrampleMap, TrampleSettings};

/// Why saved cells could not be loaded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrampleLoadError {
    /// Not a saved map, or of another version.
    #[error("not a saved trample map (the header is missing or of another version)")]
    Header,
    /// Shorter than its cells.
    #[error("the saved trample map is cut short: {0} bytes, {1} needed")]
    Short(usize, usize),
    /// Longer than its cells.
    #[error("the saved trample map has {0} bytes after its cells")]
    Trailing(usize),
    /// Saved with another cell size than the settings in use.
    #[error("the saved trample map has cells of {saved} m, the settings {current} m")]
    CellSize {
        /// The saved map's cell size.
        saved: f32,
        /// The settings' cell size.
        current: f32,
    },
    /// The settings it would load under are out of range.
    #[error("the trample settings are out of range: {0}")]
    Settings(String),
    /// More cells than a map holds.
    #[error("the saved trample map has {0} cells, more than the {MAX_MAP_CELLS} a map holds")]
    TooManyCells(usize),
    /// A cell's value is out of range, or the cells are out of order.
    #[error("cell {index} of the saved trample map: {field} is {value}, {limit}")]
    Cell {
        /// The cell's place in the saved order.
        index: usize,
        /// What is wrong with it.
        field: &'static str,
        /// Its value.
        value: String,
        /// What it must be.
        limit: &'static str,
    },
}

const MAGIC_V1: &[u8; 8] = b"GWTRAMP1";
const MAGIC: &[u8; 8] = b"GWTRAMP2";
const CELL_BYTES: usize = 4 + 4 + 8 + 4 + 4 + 8 + 4 + 8;

/// How far from unit length a saved direction may be.
const UNIT_TOLERANCE: f32 = 1e-3;

impl TrampleMap {
    /// The cells as bytes, to persist a trail (little-endian, sorted, versioned; the
    /// module [`file`](super::file) gives the format), with the map's time, so that a
    /// trail loaded later has the age it had now.
    pub fn save(&self) -> Vec<u8> {
        let cells = self.cells.cells();
        let mut out = Vec::with_capacity(24 + cells.len() * CELL_BYTES);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&self.cells.params().cell_size.to_le_bytes());
        out.extend_from_slice(&(cells.len() as u32).to_le_bytes());
        out.extend_from_slice(&self.time.to_le_bytes());
        for ((i, k), c) in cells {
            out.extend_from_slice(&i.to_le_bytes());
            out.extend_from_slice(&k.to_le_bytes());
            out.extend_from_slice(&c.depth.to_le_bytes());
            out.extend_from_slice(&c.direction.x.to_le_bytes());
            out.extend_from_slice(&c.direction.y.to_le_bytes());
            out.extend_from_slice(&c.stamped.to_le_bytes());
            out.extend_from_slice(&c.keep.to_le_bytes());
            out.extend_from_slice(&c.cut.to_le_bytes());
        }
        out
    }

    /// Puts saved cells back (from [`save`](Self::save)), replacing the map's, under
    /// `settings` (the [`TrampleSettings`] in use, whose cell size the map must have been
    /// saved with; the map takes them at once, so the next tick keeps the cells). Each
    /// trail keeps the age it had when saved, counted from the map's time (the last
    /// tick's; loaded before the first tick, from the first tick's).
    ///
    /// # Errors
    /// When the bytes are not a saved map, were saved with another cell size, or hold a
    /// bad cell ([`file`](super::file) lists what is refused); the map is then left as
    /// it was.
    pub fn load(
        &mut self,
        bytes: &[u8],
        settings: &TrampleSettings,
    ) -> Result<(), TrampleLoadError> {
        let params = settings
            .params()
            .map_err(|e| TrampleLoadError::Settings(e.to_string()))?;
        let (header, saved_at) = match bytes.get(..8) {
            Some(m) if m == MAGIC && bytes.len() >= 24 => (24, Some(f64_at(bytes, 16))),
            Some(m) if m == MAGIC_V1 && bytes.len() >= 16 => (16, None),
            _ => return Err(TrampleLoadError::Header),
        };
        let saved = f32_at(bytes, 8);
        if saved != params.cell_size {
            return Err(TrampleLoadError::CellSize {
                saved,
                current: params.cell_size,
            });
        }
        let count = u32::from_le_bytes(bytes[12..16].try_into().unwrap_or_default()) as usize;
        if count > MAX_MAP_CELLS {
            return Err(TrampleLoadError::TooManyCells(count));
        }
        let needed = header + count * CELL_BYTES;
        if bytes.len() < needed {
            return Err(TrampleLoadError::Short(bytes.len(), needed));
        }
        if bytes.len() > needed {
            return Err(TrampleLoadError::Trailing(bytes.len() - needed));
        }
        if saved_at.is_some_and(|t| !t.is_finite()) {
            return Err(TrampleLoadError::Header);
        }
        let mut cells = Vec::with_capacity(count);
        for index in 0..count {
            let at = header + index * CELL_BYTES;
            let key = (i32_at(bytes, at), i32_at(bytes, at + 4));
            let cell = TrampleCell {
                depth: f64_at(bytes, at + 8),
                direction: Vec2::new(f32_at(bytes, at + 16), f32_at(bytes, at + 20)),
                stamped: f64_at(bytes, at + 24),
                keep: f32_at(bytes, at + 32),
                cut: f64_at(bytes, at + 36),
            };
            let bad = |field, value: String, limit| TrampleLoadError::Cell {
                index,
                field,
                value,
                limit,
            };
            if cells.last().is_some_and(|(last, _)| *last >= key) {
                return Err(bad(
                    "its place",
                    format!("{key:?}"),
                    "must follow the cell before it",
                ));
            }
            check_cell(&cell, saved_at)
                .map_err(|(field, value, limit)| bad(field, value, limit))?;
            cells.push((key, cell));
        }
        // Checked in full: nothing below can fail.
        if *self.cells.params() != params {
            let _ = self.cells.set_params(params);
        }
        self.cells.clear();
        self.cells.insert_cells(cells);
        if let Some(saved_at) = saved_at {
            self.cells.shift_times(self.time - saved_at);
            // Before the first tick the map's time is not yet the clock's: the first
            // tick moves the trails on by the difference.
            self.shift_at_first_tick = !self.ticked;
        }
        Ok(())
    }
}

/// Whether a saved cell's values are in range: what is wrong, its value and the limit.
fn check_cell(
    cell: &TrampleCell,
    saved_at: Option<f64>,
) -> Result<(), (&'static str, String, &'static str)> {
    if !(0.0..=1.0).contains(&cell.depth) {
        return Err(("its depth", cell.depth.to_string(), "must be in [0, 1]"));
    }
    if !(0.0..=1.0).contains(&cell.keep) {
        return Err(("its keep share", cell.keep.to_string(), "must be in [0, 1]"));
    }
    let length = cell.direction.length();
    if length.is_nan() || (length - 1.0).abs() > UNIT_TOLERANCE {
        return Err((
            "its direction's length",
            length.to_string(),
            "must be 1 within 1e-3",
        ));
    }
    let past = |t: f64| saved_at.is_some_and(|s| t > s);
    if !cell.stamped.is_finite() || (cell.depth > 0.0 && past(cell.stamped)) {
        return Err((
            "its stamp time",
            cell.stamped.to_string(),
            "must be finite and no later than the save",
        ));
    }
    if !cell.cut.is_finite() || (cell.keep < 1.0 && past(cell.cut)) {
        return Err((
            "its cut time",
            cell.cut.to_string(),
            "must be finite and no later than the save",
        ));
    }
    Ok(())
}

fn f32_at(bytes: &[u8], at: usize) -> f32 {
    f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap_or_default())
}

fn i32_at(bytes: &[u8], at: usize) -> i32 {
    i32::from_le_bytes(bytes[at..at + 4].try_into().unwrap_or_default())
}

fn f64_at(bytes: &[u8], at: usize) -> f64 {
    f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap_or_default())
}
