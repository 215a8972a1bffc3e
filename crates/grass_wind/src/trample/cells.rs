//! [`TrampleCells`]: the map's cells, the footprints that stamp and cut them, and a⃗ and
//! h read from them; with an optional log of the cells that changed, for a copy kept
//! elsewhere (the GPU's).

use std::collections::HashMap;

use glam::{Vec2, Vec3};

use super::{CellState, TrampleCell, TrampleParams, check_cutter, check_trampler};
use crate::error::ModelError;
use crate::wind::smooth;

use super::log::{CellChanges, ChangeLog, Logs, note};
use super::shape::{FootprintShape, footprint};

type Cells = HashMap<(i32, i32), TrampleCell, CellState>;

/// The lowest and highest (i, k) of a set of cells.
type Bounds = Option<((i32, i32), (i32, i32))>;

/// A reach that holds no point.
const NOWHERE: [f32; 4] = [f32::MAX, f32::MAX, f32::MIN, f32::MIN];

/// The ground that cells within `bounds` reach (the points whose four cells meet them),
/// a cell wider on each side for rounding.
fn reach_of(bounds: Bounds, h: f32) -> [f32; 4] {
    let Some(((i0, k0), (i1, k1))) = bounds else {
        return NOWHERE;
    };
    let h = f64::from(h);
    let lo = |i: i32| ((f64::from(i) - 1.5) * h) as f32;
    let hi = |i: i32| ((f64::from(i) + 2.5) * h) as f32;
    [lo(i0), lo(k0), hi(i1), hi(k1)]
}

/// `bounds` widened to hold cell `key`.
fn cover(bounds: Bounds, (i, k): (i32, i32)) -> Bounds {
    Some(match bounds {
        None => ((i, k), (i, k)),
        Some(((i0, k0), (i1, k1))) => ((i0.min(i), k0.min(k)), (i1.max(i), k1.max(k))),
    })
}

/// The most cells one stamp or cut may look at (its footprint's bounding box, in
/// cells): with [`MAX_MAP_CELLS`], the budget that bounds a tick's work and the map's
/// memory whatever the accepted values. At the default cell of 0.25 m every accepted
/// footprint fits (a 256 m sweep of radius 64 m covers 1.5 million cells at most); at
/// 0.01 m a disc of radius 7 m is the widest that does.
pub const MAX_STAMP_CELLS: usize = 1 << 21;

/// The most cells the map holds (about 120 MB): past it a stamp or cut still deepens
/// the cells it holds, but keeps no new one, and says how many it left out.
pub const MAX_MAP_CELLS: usize = 1 << 21;

/// What a stamp did: how many cells it looked at, whether the move was a teleport, and
/// what the budget ([`MAX_STAMP_CELLS`], [`MAX_MAP_CELLS`]) left out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StampReport {
    /// Cells looked at (never more than [`MAX_STAMP_CELLS`]).
    pub cells: usize,
    /// The move was longer than [`MAX_SWEEP`](super::MAX_SWEEP): only the footprint at
    /// its end was stamped.
    pub teleported: bool,
    /// The swept footprint's cells when they passed [`MAX_STAMP_CELLS`] (else 0): only
    /// the disc at the move's end was stamped, or nothing if `refused`.
    pub over_budget: usize,
    /// Even the disc at the move's end passes [`MAX_STAMP_CELLS`]: nothing was stamped.
    pub refused: bool,
    /// New cells not kept because the map holds [`MAX_MAP_CELLS`].
    pub dropped: usize,
}

/// The trample map: cells keyed by (i, k), cell (i, k) centerd at ((i + ½)h, (k + ½)h).
/// A cell is stored only while it differs from untouched grass.
#[derive(Debug, Clone, Default)]
pub struct TrampleCells {
    params: TrampleParams,
    cells: Cells,
    /// The lowest and highest (i, k) of any stored cell: a point outside needs no lookup.
    bounds: Bounds,
    /// The ground (X, Z) that `bounds` reaches, a cell wider on each side, in `f32`: a
    /// blade outside it is answered without any division (min X, min Z, max X, max Z).
    reach: [f32; 4],
    /// The changes since they were last taken, for each copy kept elsewhere.
    log: Logs,
}

impl TrampleCells {
    /// An empty map with these settings.
    ///
    /// # Errors
    /// When a setting is out of range ([`TrampleParams::validate`]).
    pub fn new(params: TrampleParams) -> Result<Self, ModelError> {
        params.validate()?;
        Ok(Self {
            params,
            cells: Cells::default(),
            bounds: None,
            reach: NOWHERE,
            log: Logs::default(),
        })
    }

    /// The settings.
    pub fn params(&self) -> &TrampleParams {
        &self.params
    }

    /// Takes new settings. A new cell size clears the map (its cells no longer mean the
    /// same ground).
    ///
    /// # Errors
    /// When a setting is out of range; the map is then left as it was.
    pub fn set_params(&mut self, params: TrampleParams) -> Result<(), ModelError> {
        params.validate()?;
        if params.cell_size != self.params.cell_size {
            self.clear();
        }
        self.params = params;
        Ok(())
    }

    /// How many cells are stored.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether no cell is stored: all grass untouched.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Forgets every cell.
    pub fn clear(&mut self) {
        self.cells.clear();
        self.bounds = None;
        self.reach = NOWHERE;
        self.log.everything();
    }

    /// Starts (or with `false` stops) logging which cells change, for a copy of the map
    /// kept elsewhere (the GPU's: [`ChangeLog::Gpu`]); a new log says that every cell
    /// changed. Off by default, and then free.
    pub fn log_changes(&mut self, on: bool) {
        self.log_changes_for(ChangeLog::Gpu, on);
    }

    /// Starts (or with `false` stops) the log `which`: each copy of the map kept
    /// elsewhere (the GPU's, a network replica's) takes its own changes.
    pub fn log_changes_for(&mut self, which: ChangeLog, on: bool) {
        self.log.set(which, on);
    }

    /// Whether the log `which` is kept.
    pub fn logs_changes_for(&self, which: ChangeLog) -> bool {
        self.log.is_on(which)
    }

    /// Whether the GPU's changes are logged.
    pub fn logs_changes(&self) -> bool {
        self.log.is_on(ChangeLog::Gpu)
    }

    /// The GPU's changes since the last call (or since logging started), leaving its log
    /// empty; nothing when changes are not logged.
    pub fn take_changes(&mut self) -> CellChanges {
        self.take_changes_for(ChangeLog::Gpu)
    }

    /// The changes of log `which` since it was last taken, leaving it empty.
    pub fn take_changes_for(&mut self, which: ChangeLog) -> CellChanges {
        self.log.take(which)
    }

    /// The cell (i, k), if stored.
    pub fn cell(&self, i: i32, k: i32) -> Option<&TrampleCell> {
        self.cells.get(&(i, k))
    }

    /// Every stored cell, in no set order.
    pub fn iter(&self) -> impl Iterator<Item = ((i32, i32), &TrampleCell)> {
        self.cells.iter().map(|(&key, cell)| (key, cell))
    }

    /// Every stored cell, sorted by (i, k).
    pub fn cells(&self) -> Vec<((i32, i32), TrampleCell)> {
        let mut cells: Vec<_> = self.cells.iter().map(|(&k, &c)| (k, c)).collect();
        cells.sort_by_key(|(key, _)| *key);
        cells
    }

    /// Moves every stamp and cut time `by` seconds later, so that each trail keeps its
    /// age on a clock that reads `by` more (a saved map put back on another clock).
    pub fn shift_times(&mut self, by: f64) {
        if by == 0.0 || !by.is_finite() {
            return;
        }
        for cell in self.cells.values_mut() {
            cell.stamped += by;
            cell.cut += by;
        }
        self.log.everything();
    }

    /// Puts cells back (from [`cells`](Self::cells) of a saved map), replacing any stored
    /// at the same place. A cell with a value out of range is skipped, and so is a new
    /// cell once the map holds [`MAX_MAP_CELLS`].
    pub fn insert_cells(&mut self, cells: impl IntoIterator<Item = ((i32, i32), TrampleCell)>) {
        for (key, cell) in cells {
            if self.cells.len() >= MAX_MAP_CELLS && !self.cells.contains_key(&key) {
                continue;
            }
            let valid = (0.0..=1.0).contains(&cell.depth)
                && cell.direction.is_finite()
                && cell.stamped.is_finite()
                && (0.0..=1.0).contains(&cell.keep)
                && cell.cut.is_finite();
            if valid {
                self.cells.insert(key, cell);
                self.bounds = cover(self.bounds, key);
                note(&mut self.log, key);
            }
        }
        self.reach = reach_of(self.bounds, self.params.cell_size);
    }

    /// Sets each cell named to the value given, or forgets it for `None`: a replica
    /// following another map's changes. A value out of range, or a new cell once the
    /// map holds [`MAX_MAP_CELLS`], leaves that cell as it was; how many were left so.
    pub fn set_cells(
        &mut self,
        cells: impl IntoIterator<Item = ((i32, i32), Option<TrampleCell>)>,
    ) -> usize {
        let mut left = 0;
        let mut removed = false;
        for (key, cell) in cells {
            match cell {
                Some(cell) => {
                    self.insert_cells([(key, cell)]);
                    if self.cells.get(&key) != Some(&cell) {
                        left += 1;
                    }
                }
                None => {
                    if self.cells.remove(&key).is_some() {
                        note(&mut self.log, key);
                        removed = true;
                    }
                }
            }
        }
        if removed {
            self.bounds = self.cells.keys().fold(None, |b, &key| cover(b, key));
            self.reach = reach_of(self.bounds, self.params.cell_size);
        }
        left
    }

    /// Forgets the cells that are back to untouched grass at `t`; how many.
    pub fn sweep(&mut self, t: f64) -> usize {
        let before = self.cells.len();
        let params = self.params;
        let log = &mut self.log;
        self.cells.retain(|&key, cell| {
            let keep = !cell.recovered(t, &params);
            if !keep {
                note(log, key);
            }
            keep
        });
        let freed = before - self.cells.len();
        if freed > 0 {
            self.bounds = self.cells.keys().fold(None, |b, &key| cover(b, key));
            self.reach = reach_of(self.bounds, self.params.cell_size);
        }
        freed
    }

    /// A trampler of `radius` and `strength` that moved on the ground from `from` (its
    /// position last tick; `to` on its first) to `to` (X, Z), stamping at time `t`:
    /// every cell at distance δ < ρ of the segment whose trample T(t) is below
    /// f = q · (1 − Smooth(δ/ρ)) takes (f, e, t). Values out of range stamp nothing
    /// (check them with [`check_trampler`]).
    pub fn stamp(
        &mut self,
        from: Vec2,
        to: Vec2,
        radius: f32,
        strength: f32,
        t: f64,
    ) -> StampReport {
        self.stamp_shape((from, to), FootprintShape::Point, radius, strength, t)
    }

    /// [`stamp`](Self::stamp) with a footprint of any `shape`: δ is each cell's distance
    /// from the shape's core swept from `from` to `to` ([`FootprintShape`]). A point's is
    /// the model's disc. A shape that is out of range stamps nothing (check it with
    /// [`FootprintShape::check`]).
    pub fn stamp_shape(
        &mut self,
        (from, to): (Vec2, Vec2),
        shape: FootprintShape,
        radius: f32,
        strength: f32,
        t: f64,
    ) -> StampReport {
        if check_trampler(radius, strength).is_err() || shape.check().is_err() || !t.is_finite() {
            return StampReport::default();
        }
        let params = self.params;
        let (cells, bounds, log) = (&mut self.cells, &mut self.bounds, &mut self.log);
        let bits = |e: Vec2| (e.x.to_bits(), e.y.to_bits());
        let mut dropped = 0;
        let mut report = footprint(
            params.cell_size,
            (from, to),
            shape,
            radius,
            |key, share, e| {
                let f = f64::from(strength) * (1.0 - smooth(share));
                let stored = cells.get(&key);
                let current = stored.map_or(0.0, |c| c.trample(t, &params));
                if f > current && stored.is_none() && cells.len() >= MAX_MAP_CELLS {
                    dropped += 1;
                } else if f > current {
                    *bounds = cover(*bounds, key);
                    note(log, key);
                    let cell = cells.entry(key).or_default();
                    cell.depth = f;
                    cell.direction = e;
                    cell.stamped = t;
                } else if let Some(cell) = cells.get_mut(&key) {
                    // Two footprints as deep in one tick: the direction with the smaller
                    // bits wins, so the order tramplers stamp in does not matter.
                    if f == current && cell.stamped == t && bits(e) < bits(cell.direction) {
                        cell.direction = e;
                        note(log, key);
                    }
                }
            },
        );
        report.dropped = dropped;
        self.reach = reach_of(self.bounds, params.cell_size);
        report
    }

    /// A cutter of `radius` that moved from `from` to `to`, cutting at time `t` to the
    /// share `keep` of the height: every cell at distance δ < ρ of the segment whose height
    /// share h(t) is above κ takes (κ, t). Values out of range cut nothing (check them with
    /// [`check_cutter`]).
    pub fn cut(&mut self, from: Vec2, to: Vec2, radius: f32, keep: f32, t: f64) -> StampReport {
        if check_cutter(radius, keep).is_err() || !t.is_finite() {
            return StampReport::default();
        }
        let params = self.params;
        let (cells, bounds, log) = (&mut self.cells, &mut self.bounds, &mut self.log);
        let mut dropped = 0;
        let mut report = footprint(
            params.cell_size,
            (from, to),
            FootprintShape::Point,
            radius,
            |key, _, _| {
                let stored = cells.get(&key);
                let current = stored.map_or(1.0, |c| c.height_share(t, &params));
                if f64::from(keep) < current && stored.is_none() && cells.len() >= MAX_MAP_CELLS {
                    dropped += 1;
                } else if f64::from(keep) < current {
                    *bounds = cover(*bounds, key);
                    note(log, key);
                    let cell = cells.entry(key).or_default();
                    cell.keep = keep;
                    cell.cut = t;
                }
            },
        );
        report.dropped = dropped;
        self.reach = reach_of(self.bounds, params.cell_size);
        report
    }

    /// The four cells around ground point `r` and their bilinear weights; `None` when
    /// none of them is stored (outside the bounds, or an empty map).
    #[inline]
    fn around(&self, r: Vec3) -> Option<[((i32, i32), f64); 4]> {
        let [x0, z0, x1, z1] = self.reach;
        // Outside the reach (or NaN): no stored cell around, and no division to say so.
        if !(r.x >= x0 && r.x <= x1 && r.z >= z0 && r.z <= z1) {
            return None;
        }
        let ((i_lo, k_lo), (i_hi, k_hi)) = self.bounds?;
        if !r.is_finite() {
            return None;
        }
        let h = f64::from(self.params.cell_size);
        let u = f64::from(r.x) / h - 0.5;
        let v = f64::from(r.z) / h - 0.5;
        let (i, k) = (u.floor(), v.floor());
        let (fx, fz) = (u - i, v - k);
        let (i, k) = (i.clamp(-2e9, 2e9) as i32, k.clamp(-2e9, 2e9) as i32);
        if i.saturating_add(1) < i_lo || i > i_hi || k.saturating_add(1) < k_lo || k > k_hi {
            return None;
        }
        Some([
            ((i, k), (1.0 - fx) * (1.0 - fz)),
            ((i.saturating_add(1), k), fx * (1.0 - fz)),
            ((i, k.saturating_add(1)), (1.0 - fx) * fz),
            ((i.saturating_add(1), k.saturating_add(1)), fx * fz),
        ])
    }

    /// a⃗(r, t): the bilinear interpolation of T(t) · e over the four cell centers around
    /// the ground point `r`, as a horizontal world vector (X, 0, Z); its length may
    /// exceed 1 only by rounding (a = min(‖a⃗‖, 1)).
    pub fn trample_at(&self, r: Vec3, t: f64) -> Vec3 {
        self.sample(r, t).0
    }

    /// a⃗(r, t) and h(r, t) together, from one pass over the four cells around `r`: what
    /// a blade's pose needs.
    pub fn sample(&self, r: Vec3, t: f64) -> (Vec3, f32) {
        let Some(around) = self.around(r) else {
            return (Vec3::ZERO, 1.0);
        };
        let (mut a, mut share) = (glam::DVec2::ZERO, 0.0);
        for (key, weight) in around {
            match self.cells.get(&key) {
                Some(cell) => {
                    a += cell.direction.as_dvec2() * (cell.trample(t, &self.params) * weight);
                    share += cell.height_share(t, &self.params) * weight;
                }
                None => share += weight,
            }
        }
        (Vec3::new(a.x as f32, 0.0, a.y as f32), share as f32)
    }

    /// h(r, t): the height share, bilinear over the four cells around `r` (1: uncut).
    pub fn height_share_at(&self, r: Vec3, t: f64) -> f32 {
        self.sample(r, t).1
    }
}
