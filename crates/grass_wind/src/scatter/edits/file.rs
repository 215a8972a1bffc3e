//! A mask's bytes: its save and its load.

use crate::error::ModelError;

use super::{CODE, EditMask, MAX_EDIT_REACH, MAX_EDIT_TILES, TILE_CELLS, UNTOUCHED, WHOLE};

/// The file's first bytes: a name and a version.
const MAGIC: &[u8; 8] = b"GWEDIT01";

/// Why a mask could not be read: the value, and the limit it broke. A failed read
/// changes nothing.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EditFileError {
    /// Not a mask, or a version this crate does not read.
    #[error("not an edit mask of a version this crate reads (it starts {0:?})")]
    Header(Vec<u8>),
    /// Shorter than its header says.
    #[error("the mask ends after {0} bytes, before its tiles do")]
    Short(usize),
    /// Bytes after the last tile.
    #[error("{0} bytes after the mask's last tile")]
    Trailing(usize),
    /// A value out of its range.
    #[error("{0}")]
    Value(ModelError),
    /// Tiles not in order, or twice.
    #[error("tile ({0}, {1}) is out of order or given twice")]
    Order(i32, i32),
    /// More tiles than a mask may hold.
    #[error("{0} tiles, past the limit of {MAX_EDIT_TILES}")]
    TooMany(u64),
}

impl EditMask {
    /// The mask as bytes (little-endian): `GWEDIT01`, the cell size (`f32`), the number
    /// of tiles (`u32`), then each tile in order of its (X, Z): its X and Z (`i32`) and
    /// its [`EDIT_TILE`](super::EDIT_TILE)² cells (`u32` codes `clear + 512 × keep` in 256ths, row by
    /// row).
    pub fn save(&self) -> Vec<u8> {
        let mut bytes = Vec::with_capacity(16 + self.tiles.len() * (8 + TILE_CELLS * 4));
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&self.cell.to_le_bytes());
        bytes.extend_from_slice(&(self.tiles.len() as u32).to_le_bytes());
        for (&(x, z), tile) in &self.tiles {
            bytes.extend_from_slice(&x.to_le_bytes());
            bytes.extend_from_slice(&z.to_le_bytes());
            for code in tile.iter() {
                bytes.extend_from_slice(&code.to_le_bytes());
            }
        }
        bytes
    }

    /// Reads a mask [`save`](Self::save) wrote.
    ///
    /// # Errors
    /// Anything that is not such a mask, whole: a wrong header, a cell size out of
    /// range, tiles out of order or past [`MAX_EDIT_TILES`](super::MAX_EDIT_TILES), a cell code that no edit
    /// makes, a tile with no edit in it, bytes missing or left over.
    pub fn load(bytes: &[u8]) -> Result<Self, EditFileError> {
        let header = |n: usize| EditFileError::Header(bytes[..bytes.len().min(n)].to_vec());
        if bytes.len() < 16 || &bytes[..8] != MAGIC {
            return Err(header(8));
        }
        let word = |at: usize| -> Result<[u8; 4], EditFileError> {
            bytes
                .get(at..at + 4)
                .and_then(|b| b.try_into().ok())
                .ok_or(EditFileError::Short(bytes.len()))
        };
        let cell = f32::from_le_bytes(word(8)?);
        let mut mask = Self::new(cell).map_err(EditFileError::Value)?;
        let count = u64::from(u32::from_le_bytes(word(12)?));
        if count > MAX_EDIT_TILES as u64 {
            return Err(EditFileError::TooMany(count));
        }
        let tile_bytes = 8 + TILE_CELLS * 4;
        let want = 16 + count as usize * tile_bytes;
        if bytes.len() < want {
            return Err(EditFileError::Short(bytes.len()));
        }
        if bytes.len() > want {
            return Err(EditFileError::Trailing(bytes.len() - want));
        }
        let mut last: Option<(i32, i32)> = None;
        for t in 0..count as usize {
            let at = 16 + t * tile_bytes;
            let x = i32::from_le_bytes(word(at)?);
            let z = i32::from_le_bytes(word(at + 4)?);
            if last.is_some_and(|l| l >= (x, z)) {
                return Err(EditFileError::Order(x, z));
            }
            // Tiles hold cells within MAX_EDIT_REACH of the center, and no farther.
            let reach = (MAX_EDIT_REACH as i32) >> 4;
            let within = -reach - 1..=reach;
            if !(within.contains(&x) && within.contains(&z)) {
                return Err(EditFileError::Value(ModelError::new(
                    "tile position",
                    format!("({x}, {z})"),
                    "must be within 8,000,000 cells of the field's center",
                )));
            }
            last = Some((x, z));
            let mut tile = Box::new([UNTOUCHED; TILE_CELLS]);
            for (i, cell) in tile.iter_mut().enumerate() {
                let code = u32::from_le_bytes(word(at + 8 + i * 4)?);
                if code % CODE > WHOLE || code / CODE > WHOLE {
                    return Err(EditFileError::Value(ModelError::new(
                        "edit cell code",
                        f64::from(code),
                        "must be clear + 512 × keep, each in [0, 256]",
                    )));
                }
                *cell = code;
            }
            if tile.iter().all(|&c| c == UNTOUCHED) {
                return Err(EditFileError::Value(ModelError::new(
                    "tile with no edit",
                    f64::from(x),
                    "a saved tile holds at least one edited cell",
                )));
            }
            mask.tiles.insert((x, z), tile);
        }
        Ok(mask)
    }
}
