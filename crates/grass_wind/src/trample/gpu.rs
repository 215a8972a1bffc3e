//! The trample map as a GPU reads it: square **windows** of cells, one around each
//! camera, in one buffer: a small view of the settings, the time and the windows
//! ([`VIEW_BYTES`]), then 32-byte records. Only the records that change are written
//! again: a stamped, cut or forgotten cell in a window, and the cells a moving window
//! takes in.
//!
//! Window `w` covers the cells (i, k) with `origin.0 ≤ i < origin.0 + side` and likewise
//! in k; cell (i, k) has the record at `w · side² + (i mod side) · side + (k mod side)`, so
//! a window that moves keeps the records of the cells it still covers. A record names its
//! cell: one naming another cell is read as untouched grass.
//!
//! A record is eight little-endian words: i and k (`i32`), the depth p, the direction e
//! (X, Z), the stamp time τ − t_ref, the cut depth 1 − κ and the cut time τ_c − t_ref
//! (`f32`). Times are kept relative to a reference time t_ref that follows the clock
//! ([`REBASE_SECONDS`]), so `f32` holds them to a few microseconds on any day. An
//! all-zero record is untouched grass, so a new zeroed buffer is an empty map.
//!
//! ```
//! use glam::Vec2;
//! use grass_wind::trample::gpu::TrampleWindows;
//! use grass_wind::trample::{TrampleCells, TrampleParams};
//!
//! let mut map = TrampleCells::new(TrampleParams::default())?;
//! let mut windows = TrampleWindows::new(64, 1)?;
//! map.stamp(Vec2::ZERO, Vec2::new(1.0, 0.0), 0.4, 1.0, 0.0);
//! windows.update(&mut map, &[Vec2::ZERO], 0.0);
//! // Every cell of the trail is in the window around the camera, and written.
//! let written = windows.take_writes();
//! assert_eq!(written.len(), map.len());
//! // Nothing changed: nothing to write.
//! windows.update(&mut map, &[Vec2::ZERO], 0.0);
//! assert!(windows.take_writes().is_empty());
//! # Ok::<(), grass_wind::ModelError>(())
//! ```

use glam::Vec2;

use super::{TrampleCell, TrampleCells, TrampleParams};
use crate::error::ModelError;

/// Words in one cell's record (32 bytes).
pub const RECORD_WORDS: usize = 8;

/// The most windows (cameras) one buffer holds.
pub const MAX_WINDOWS: usize = 8;

/// The sides a window may have, in cells.
pub const WINDOW_SIDE_RANGE: (u32, u32) = (8, 2048);

/// How far the clock may run from the reference time before the records' times are
/// made relative to a new one (every record in use is then written again).
pub const REBASE_SECONDS: f64 = 64.0;

/// The bytes of the view at the start of the buffer ([`TrampleView::bytes`]).
pub const VIEW_BYTES: usize = 32 + 16 * MAX_WINDOWS;

/// The bytes of one record.
pub const RECORD_BYTES: usize = RECORD_WORDS * 4;

/// One cell's record.
pub type Record = [u32; RECORD_WORDS];

/// The record of cell `key`: its values, or untouched grass for `None`.
pub fn record(key: (i32, i32), cell: Option<&TrampleCell>, reference: f64) -> Record {
    let mut out = [0; RECORD_WORDS];
    out[0] = key.0 as u32;
    out[1] = key.1 as u32;
    if let Some(c) = cell {
        let f = |v: f32| v.to_bits();
        out[2] = f(c.depth as f32);
        out[3] = f(c.direction.x);
        out[4] = f(c.direction.y);
        out[5] = f((c.stamped - reference) as f32);
        out[6] = f(1.0 - c.keep);
        out[7] = f((c.cut - reference) as f32);
    }
    out
}

/// Whether a window of `side` cells from `origin` (none: no window) covers cell `(i, k)`.
fn in_window(origin: Option<(i32, i32)>, side: u32, (i, k): (i32, i32)) -> bool {
    origin.is_some_and(|(i0, k0)| {
        let side = i64::from(side);
        (0..side).contains(&(i64::from(i) - i64::from(i0)))
            && (0..side).contains(&(i64::from(k) - i64::from(k0)))
    })
}

/// Whether a record holds anything but untouched grass.
fn in_use(r: &Record) -> bool {
    r[2..].iter().any(|&w| w != 0)
}

/// What the shader reads besides the records: the settings, the time and the windows
/// (`TrampleView` in `model.wgsl`), [`VIEW_BYTES`] bytes.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TrampleView {
    /// t − t_ref, seconds.
    pub time: f32,
    /// The cell side h.
    pub cell_size: f32,
    /// T_r.
    pub recovery: f32,
    /// T_g.
    pub regrow: f32,
    /// λ.
    pub flatten: f32,
    /// Cells along a window's side.
    pub side: u32,
    /// Windows to look in: the last in use and those before it (a window not in use has
    /// its corner at `f32::MAX`, so it covers nothing); 0: no trample anywhere.
    pub windows: u32,
    /// Each window's first cell (i, k), and that cell's corner in world X and Z.
    pub origins: [((i32, i32), Vec2); MAX_WINDOWS],
}

impl TrampleView {
    /// The view as the shader's buffer holds it.
    pub fn bytes(&self) -> Vec<u8> {
        let mut words: Vec<u32> = vec![
            self.time.to_bits(),
            self.cell_size.to_bits(),
            self.recovery.to_bits(),
            self.regrow.to_bits(),
            self.flatten.to_bits(),
            self.side,
            self.windows,
            0,
        ];
        for ((i, k), corner) in self.origins {
            words.extend([i as u32, k as u32, corner.x.to_bits(), corner.y.to_bits()]);
        }
        words.iter().flat_map(|w| w.to_le_bytes()).collect()
    }
}

/// The GPU's copy of the map, kept on the CPU: every record as the GPU holds it, and
/// the records written since they were last taken.
#[derive(Debug, Clone)]
pub struct TrampleWindows {
    side: u32,
    origins: Vec<Option<(i32, i32)>>,
    records: Vec<Record>,
    dirty: Vec<u32>,
    is_dirty: Vec<bool>,
    reference: Option<f64>,
    cell_size: f32,
    params: TrampleParams,
    written: usize,
}

impl TrampleWindows {
    /// Room for `windows` windows of `side` × `side` cells, all untouched.
    ///
    /// # Errors
    /// When `side` is outside [`WINDOW_SIDE_RANGE`] or `windows` outside 1 to
    /// [`MAX_WINDOWS`].
    pub fn new(side: u32, windows: usize) -> Result<Self, ModelError> {
        let (lo, hi) = WINDOW_SIDE_RANGE;
        if !(lo..=hi).contains(&side) {
            return Err(ModelError::new(
                "window side",
                side as f32,
                format!("must be in [{lo}, {hi}] cells"),
            ));
        }
        if !(1..=MAX_WINDOWS).contains(&windows) {
            return Err(ModelError::new(
                "windows",
                windows as f32,
                format!("must be in [1, {MAX_WINDOWS}]"),
            ));
        }
        let slots = windows * (side as usize).pow(2);
        Ok(Self {
            side,
            origins: vec![None; windows],
            records: vec![[0; RECORD_WORDS]; slots],
            dirty: Vec::new(),
            is_dirty: vec![false; slots],
            reference: None,
            cell_size: 0.0,
            params: TrampleParams::default(),
            written: 0,
        })
    }

    /// Cells along a window's side.
    pub fn side(&self) -> u32 {
        self.side
    }

    /// How many windows there is room for.
    pub fn capacity(&self) -> usize {
        self.origins.len()
    }

    /// The bytes of the GPU's buffer: the view, then every record.
    pub fn buffer_size(&self) -> usize {
        VIEW_BYTES + self.records.len() * RECORD_BYTES
    }

    /// Every record, as the GPU holds it once the writes are made.
    pub fn records(&self) -> &[Record] {
        &self.records
    }

    /// The records' bytes, as they follow the view in the GPU's buffer.
    pub fn record_bytes(&self) -> Vec<u8> {
        self.records
            .iter()
            .flatten()
            .flat_map(|w| w.to_le_bytes())
            .collect()
    }

    /// Window `w`'s first cell, if the window is in use.
    pub fn origin(&self, w: usize) -> Option<(i32, i32)> {
        self.origins.get(w).copied().flatten()
    }

    fn covers(&self, w: usize, key: (i32, i32)) -> bool {
        in_window(self.origins[w], self.side, key)
    }

    fn slot(&self, w: usize, (i, k): (i32, i32)) -> usize {
        let side = self.side as i32;
        let s = self.side as usize;
        w * s * s + i.rem_euclid(side) as usize * s + k.rem_euclid(side) as usize
    }

    fn write(&mut self, slot: usize, r: Record) {
        if self.records[slot] == r {
            return;
        }
        self.records[slot] = r;
        self.written += 1;
        if !self.is_dirty[slot] {
            self.is_dirty[slot] = true;
            self.dirty.push(slot as u32);
        }
    }

    /// Writes cell `key`'s record into every window that covers it, and over any record
    /// of the same cell left in a window that no longer covers it.
    fn put(&mut self, key: (i32, i32), cell: Option<&TrampleCell>, reference: f64) {
        for w in 0..self.origins.len() {
            let slot = self.slot(w, key);
            let held = self.records[slot];
            let stale = in_use(&held) && (held[0], held[1]) == (key.0 as u32, key.1 as u32);
            if self.covers(w, key) || stale {
                self.write(slot, record(key, cell, reference));
            }
        }
    }

    /// Follows the map and the cameras to time `t`: `centers` are the cameras' ground
    /// points (X, Z), one window each, in order (those past the room, and any not
    /// finite, have none). Turns the map's change log on if it is off.
    pub fn update(&mut self, map: &mut TrampleCells, centers: &[Vec2], t: f64) {
        if !map.logs_changes() {
            map.log_changes(true);
        }
        let mut changes = map.take_changes();
        let h = map.params().cell_size;
        self.params = *map.params();
        if h != self.cell_size {
            self.cell_size = h;
            self.origins.iter_mut().for_each(|o| *o = None);
            changes.all = true;
        }
        // The windows: a window moves when its camera is more than an eighth of a side
        // from its center, by whole cells, so most ticks move none.
        let half = (self.side / 2) as i32;
        let slack = i64::from(self.side / 8);
        let mut moved = Vec::new();
        for w in 0..self.origins.len() {
            let center = centers.get(w).copied().filter(|c| c.is_finite());
            let origin = center.map(|c| {
                let cell = |x: f32| (f64::from(x) / f64::from(h)).floor().clamp(-1e9, 1e9) as i32;
                let (ci, ck) = (cell(c.x), cell(c.y));
                match self.origins[w] {
                    Some((i0, k0))
                        if (i64::from(ci) - i64::from(i0 + half)).abs() <= slack
                            && (i64::from(ck) - i64::from(k0 + half)).abs() <= slack =>
                    {
                        (i0, k0)
                    }
                    _ => (ci - half, ck - half),
                }
            });
            if origin != self.origins[w] {
                moved.push((w, self.origins[w]));
                self.origins[w] = origin;
            }
        }
        let rebase = match self.reference {
            Some(r) if (t - r).abs() <= REBASE_SECONDS || !t.is_finite() => false,
            _ => {
                self.reference = Some(if t.is_finite() { t } else { 0.0 });
                true
            }
        };
        let reference = self.reference.unwrap_or(0.0);
        if changes.all {
            for slot in 0..self.records.len() {
                if in_use(&self.records[slot]) {
                    let r = self.records[slot];
                    self.write(slot, [r[0], r[1], 0, 0, 0, 0, 0, 0]);
                }
            }
            for (key, cell) in map.iter() {
                self.put(key, Some(cell), reference);
            }
            return;
        }
        if rebase {
            for slot in 0..self.records.len() {
                let r = self.records[slot];
                if in_use(&r) {
                    let key = (r[0] as i32, r[1] as i32);
                    self.write(slot, record(key, map.cell(key.0, key.1), reference));
                }
            }
        }
        for key in changes.cells {
            self.put(key, map.cell(key.0, key.1), reference);
        }
        for (w, before) in moved {
            // The cells the window took in.
            for (key, cell) in map.iter() {
                if self.covers(w, key) && !in_window(before, self.side, key) {
                    let slot = self.slot(w, key);
                    self.write(slot, record(key, Some(cell), reference));
                }
            }
        }
    }

    /// The records written since the last call, by slot (record index), each once.
    pub fn take_writes(&mut self) -> Vec<(u32, Record)> {
        let dirty = std::mem::take(&mut self.dirty);
        dirty
            .into_iter()
            .map(|slot| {
                self.is_dirty[slot as usize] = false;
                (slot, self.records[slot as usize])
            })
            .collect()
    }

    /// How many records changed since the last call (a record changed twice counts
    /// twice): what the updates since then had to upload.
    pub fn take_written(&mut self) -> usize {
        std::mem::take(&mut self.written)
    }

    /// Whether records wait to be taken.
    pub fn has_writes(&self) -> bool {
        !self.dirty.is_empty()
    }

    /// Whether any record holds a trample or a cut.
    pub fn any_in_use(&self) -> bool {
        self.records.iter().any(in_use)
    }

    /// The view for time `t`: the map's settings as of the last update.
    pub fn view(&self, t: f64) -> TrampleView {
        let mut view = TrampleView {
            time: (t - self.reference.unwrap_or(0.0)) as f32,
            cell_size: self.params.cell_size,
            recovery: self.params.recovery as f32,
            regrow: self.params.regrow as f32,
            flatten: self.params.flatten,
            side: self.side,
            ..TrampleView::default()
        };
        let h = f64::from(self.params.cell_size);
        let used = self
            .origins
            .iter()
            .rposition(Option::is_some)
            .map_or(0, |w| w + 1);
        view.windows = used as u32;
        for (slot, origin) in view.origins.iter_mut().zip(&self.origins) {
            *slot = match *origin {
                Some((i, k)) => (
                    (i, k),
                    Vec2::new((f64::from(i) * h) as f32, (f64::from(k) * h) as f32),
                ),
                None => ((0, 0), Vec2::splat(f32::MAX)),
            };
        }
        view
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The records window `w` should hold for every cell it covers, from the map alone.
    fn check(windows: &TrampleWindows, map: &TrampleCells) {
        let reference = windows.reference.unwrap();
        for w in 0..windows.capacity() {
            let Some((i0, k0)) = windows.origin(w) else {
                continue;
            };
            let side = windows.side as i32;
            for i in i0..i0 + side {
                for k in k0..k0 + side {
                    let held = windows.records[windows.slot(w, (i, k))];
                    let names = (held[0], held[1]) == (i as u32, k as u32);
                    match map.cell(i, k) {
                        Some(c) => assert_eq!(held, record((i, k), Some(c), reference), "{i} {k}"),
                        None => assert!(!names || !in_use(&held), "{i} {k}: {held:?}"),
                    }
                }
            }
        }
    }

    #[test]
    fn the_windows_hold_the_map_as_it_changes_and_the_cameras_move() {
        let mut map = TrampleCells::new(TrampleParams::default()).unwrap();
        let mut windows = TrampleWindows::new(32, 2).unwrap();
        let mut gpu = windows.records.clone();
        let mut last = Vec2::ZERO;
        for n in 0..2000 {
            let t = f64::from(n) / 60.0;
            // A walker on a wide circle, a camera following it, a second camera still.
            let angle = t as f32 * 0.4;
            let here = Vec2::new(angle.cos(), angle.sin()) * 9.0;
            map.stamp(last, here, 0.5, 1.0, t);
            if n % 7 == 0 {
                map.cut(here, here, 0.3, 0.3, t);
            }
            last = here;
            map.sweep(t);
            windows.update(&mut map, &[here * 0.8, Vec2::new(-3.0, 2.0)], t);
            for (slot, r) in windows.take_writes() {
                gpu[slot as usize] = r;
            }
            assert_eq!(gpu, windows.records, "tick {n}: the writes are the changes");
            if n % 50 == 0 {
                check(&windows, &map);
            }
        }
        check(&windows, &map);
        // Cleared: every record back to untouched grass.
        map.clear();
        windows.update(&mut map, &[Vec2::ZERO], 40.0);
        assert!(!windows.any_in_use());
    }

    #[test]
    fn an_unchanged_map_writes_nothing_and_times_stay_small() {
        let mut map = TrampleCells::new(TrampleParams::default()).unwrap();
        let mut windows = TrampleWindows::new(16, 1).unwrap();
        let t0 = 86_400.0 * 365.0;
        map.stamp(Vec2::ZERO, Vec2::ZERO, 0.5, 1.0, t0);
        windows.update(&mut map, &[Vec2::ZERO], t0);
        assert!(windows.has_writes());
        windows.take_writes();
        windows.update(&mut map, &[Vec2::new(0.1, 0.0)], t0 + 1.0);
        assert!(windows.take_writes().is_empty());
        let view = windows.view(t0 + 1.0);
        assert_eq!(view.time, 1.0);
        assert_eq!(view.windows, 1);
        assert_eq!(view.bytes().len(), VIEW_BYTES);
        // Past the rebase, the records in use are written again with new times.
        windows.update(&mut map, &[Vec2::ZERO], t0 + 100.0);
        assert_eq!(windows.take_writes().len(), map.len());
        assert_eq!(windows.view(t0 + 100.0).time, 0.0);
    }

    #[test]
    fn bad_sizes_are_refused() {
        assert!(TrampleWindows::new(4, 1).is_err());
        assert!(TrampleWindows::new(1 << 20, 1).is_err());
        assert!(TrampleWindows::new(64, 0).is_err());
        assert!(TrampleWindows::new(64, 9).is_err());
        // A camera at no finite place has no window.
        let mut map = TrampleCells::new(TrampleParams::default()).unwrap();
        let mut windows = TrampleWindows::new(16, 1).unwrap();
        windows.update(&mut map, &[Vec2::NAN], 0.0);
        assert_eq!(windows.origin(0), None);
        windows.update(&mut map, &[Vec2::splat(1e30)], 0.0);
        assert!(windows.origin(0).is_some());
    }
}
