//! Trampling and cutting: MODEL.md's "Interaction" section. Grass remembers what walked
//! through it in a map of square ground cells; each cell holds a trample (depth, direction,
//! stamp time) and a cut (keep share, cut time), and both recover with time.
//!
//! [`TrampleCells`] is the map: tramplers and cutters stamp their swept discs into it
//! ([`TrampleCells::stamp`], [`TrampleCells::cut`]), and a blade asks it for the trample
//! vector a⃗ and the height share h at its root ([`TrampleCells::trample_at`],
//! [`TrampleCells::height_share_at`]). [`trampled_joints`] is the bend of a blade under
//! both the wind and a⃗, the formulas in `f64`.
//!
//! Every value is a pure function of the stamps made, whatever their order within a tick
//! (a cell keeps the deepest footprint of the tick), so the same paths give the same
//! cells, bit for bit.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use glam::{Vec2, Vec3};

use crate::check::positive_finite;
use crate::error::ModelError;
pub use crate::pose::trampled_joints;
use crate::wind::smooth;

/// The largest trampler or cutter radius accepted, in world units: a footprint's work
/// grows with its area in cells.
pub const MAX_RADIUS: f32 = 64.0;

/// The farthest a trampler may move in one tick and still sweep its path; a longer move
/// is a teleport, which stamps only the disc where it arrives.
pub const MAX_SWEEP: f32 = 256.0;

/// The smallest and largest cell sides accepted.
pub const CELL_SIZE_RANGE: (f32, f32) = (0.01, 16.0);

/// The settings of the map: MODEL.md's h, T_r, λ and T_g.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrampleParams {
    /// The side h of a cell, in world units (default 0.25).
    pub cell_size: f32,
    /// The recovery time T_r, in seconds (default 3).
    pub recovery: f64,
    /// How far a fully trampled blade lies down, λ ∈ [0, 1] (default 0.8).
    pub flatten: f32,
    /// The regrowth time T_g of cut grass, in seconds (default 30).
    pub regrow: f64,
}

impl Default for TrampleParams {
    fn default() -> Self {
        Self {
            cell_size: 0.25,
            recovery: 3.0,
            flatten: 0.8,
            regrow: 30.0,
        }
    }
}

impl TrampleParams {
    /// Checks every setting, naming the first that is out of range.
    pub fn validate(&self) -> Result<(), ModelError> {
        let (lo, hi) = CELL_SIZE_RANGE;
        if !(lo..=hi).contains(&self.cell_size) {
            return Err(ModelError::new(
                "cell_size",
                self.cell_size,
                format!("must be in [{lo}, {hi}]"),
            ));
        }
        positive_finite("recovery", self.recovery)?;
        if !(0.0..=1.0).contains(&self.flatten) {
            return Err(ModelError::new(
                "flatten",
                self.flatten,
                "must be in [0, 1]",
            ));
        }
        positive_finite("regrow", self.regrow)?;
        Ok(())
    }
}

/// Checks a trampler's radius ρ ∈ (0, [`MAX_RADIUS`]] and strength q ∈ (0, 1].
pub fn check_trampler(radius: f32, strength: f32) -> Result<(), ModelError> {
    check_radius(radius)?;
    if !(strength > 0.0 && strength <= 1.0) {
        return Err(ModelError::new("strength", strength, "must be in (0, 1]"));
    }
    Ok(())
}

/// Checks a cutter's radius ρ ∈ (0, [`MAX_RADIUS`]] and keep share κ ∈ [0, 1).
pub fn check_cutter(radius: f32, keep: f32) -> Result<(), ModelError> {
    check_radius(radius)?;
    if !(0.0..1.0).contains(&keep) {
        return Err(ModelError::new("keep", keep, "must be in [0, 1)"));
    }
    Ok(())
}

fn check_radius(radius: f32) -> Result<(), ModelError> {
    if radius > 0.0 && radius <= MAX_RADIUS {
        Ok(())
    } else {
        Err(ModelError::new(
            "radius",
            radius,
            format!("must be in (0, {MAX_RADIUS}]"),
        ))
    }
}

/// R(Δ) = 1 − Smooth(clamp(Δ / period, 0, 1)); 1 for Δ ≤ 0.
#[inline]
pub fn recovery(elapsed: f64, period: f64) -> f64 {
    1.0 - smooth((elapsed / period).clamp(0.0, 1.0))
}

/// One cell of the map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrampleCell {
    /// The depth p ∈ [0, 1] of the last stamp (0: never trampled).
    pub depth: f64,
    /// The unit horizontal direction e (X, Z) the grass was pushed toward.
    pub direction: Vec2,
    /// The stamp time τ, in seconds of the wind's clock.
    pub stamped: f64,
    /// The keep share κ of the last cut (1: never cut).
    pub keep: f32,
    /// The cut time τ_c.
    pub cut: f64,
}

impl Default for TrampleCell {
    fn default() -> Self {
        Self {
            depth: 0.0,
            direction: Vec2::X,
            stamped: 0.0,
            keep: 1.0,
            cut: 0.0,
        }
    }
}

impl TrampleCell {
    /// T(t) = p · R(t − τ).
    #[inline]
    pub fn trample(&self, t: f64, params: &TrampleParams) -> f64 {
        if self.depth == 0.0 {
            return 0.0;
        }
        self.depth * recovery(t - self.stamped, params.recovery)
    }

    /// h(t) = 1 − (1 − κ) · R_g(t − τ_c).
    #[inline]
    pub fn height_share(&self, t: f64, params: &TrampleParams) -> f64 {
        if self.keep >= 1.0 {
            return 1.0;
        }
        1.0 - (1.0 - f64::from(self.keep)) * recovery(t - self.cut, params.regrow)
    }

    /// Whether the cell is back to untouched grass at `t` (it can be forgotten).
    pub fn recovered(&self, t: f64, params: &TrampleParams) -> bool {
        (self.depth == 0.0 || t - self.stamped >= params.recovery)
            && (self.keep >= 1.0 || t - self.cut >= params.regrow)
    }
}

/// A hasher for cell coordinates: the same on every machine and every run.
#[derive(Default)]
pub struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        let mut x = self.0;
        x ^= x >> 33;
        x = x.wrapping_mul(0xff51_afd7_ed55_8ccd);
        x ^ (x >> 33)
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }

    fn write_i32(&mut self, i: i32) {
        self.0 = (self.0.rotate_left(32) ^ u64::from(i as u32)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
}

type Cells = HashMap<(i32, i32), TrampleCell, BuildHasherDefault<CellHasher>>;

/// The lowest and highest (i, k) of a set of cells.
type Bounds = Option<((i32, i32), (i32, i32))>;

/// `bounds` widened to hold cell `key`.
fn cover(bounds: Bounds, (i, k): (i32, i32)) -> Bounds {
    Some(match bounds {
        None => ((i, k), (i, k)),
        Some(((i0, k0), (i1, k1))) => ((i0.min(i), k0.min(k)), (i1.max(i), k1.max(k))),
    })
}

/// What a stamp did: how many cells it looked at and whether the move was a teleport.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StampReport {
    /// Cells looked at.
    pub cells: usize,
    /// The move was longer than [`MAX_SWEEP`]: only the disc at its end was stamped.
    pub teleported: bool,
}

/// The trample map: cells keyed by (i, k), cell (i, k) centred at ((i + ½)h, (k + ½)h).
/// A cell is stored only while it differs from untouched grass.
#[derive(Debug, Clone, Default)]
pub struct TrampleCells {
    params: TrampleParams,
    cells: Cells,
    /// The lowest and highest (i, k) of any stored cell: a point outside needs no lookup.
    bounds: Bounds,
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
    }

    /// The cell (i, k), if stored.
    pub fn cell(&self, i: i32, k: i32) -> Option<&TrampleCell> {
        self.cells.get(&(i, k))
    }

    /// Every stored cell, sorted by (i, k).
    pub fn cells(&self) -> Vec<((i32, i32), TrampleCell)> {
        let mut cells: Vec<_> = self.cells.iter().map(|(&k, &c)| (k, c)).collect();
        cells.sort_by_key(|(key, _)| *key);
        cells
    }

    /// Puts cells back (from [`cells`](Self::cells) of a saved map), replacing any stored
    /// at the same place. A cell with a value out of range is skipped.
    pub fn insert_cells(&mut self, cells: impl IntoIterator<Item = ((i32, i32), TrampleCell)>) {
        for (key, cell) in cells {
            let valid = (0.0..=1.0).contains(&cell.depth)
                && cell.direction.is_finite()
                && cell.stamped.is_finite()
                && (0.0..=1.0).contains(&cell.keep)
                && cell.cut.is_finite();
            if valid {
                self.cells.insert(key, cell);
                self.bounds = cover(self.bounds, key);
            }
        }
    }

    /// Forgets the cells that are back to untouched grass at `t`; how many.
    pub fn sweep(&mut self, t: f64) -> usize {
        let before = self.cells.len();
        let params = self.params;
        self.cells.retain(|_, cell| !cell.recovered(t, &params));
        let freed = before - self.cells.len();
        if freed > 0 {
            self.bounds = self.cells.keys().fold(None, |b, &key| cover(b, key));
        }
        freed
    }

    /// The cells a swept disc from `from` to `to` (ground X, Z) of `radius` covers, with
    /// the distance δ of each centre from the segment and the unit vector from the
    /// segment's nearest point to the centre. Work is bounded by [`MAX_RADIUS`] and
    /// [`MAX_SWEEP`].
    fn footprint(
        cell_size: f32,
        from: Vec2,
        to: Vec2,
        radius: f32,
        mut visit: impl FnMut((i32, i32), f64, Vec2),
    ) -> StampReport {
        let mut report = StampReport::default();
        let (mut a, b) = (from.as_dvec2(), to.as_dvec2());
        if !(a.is_finite() && b.is_finite() && radius > 0.0 && radius <= MAX_RADIUS) {
            return report;
        }
        if a.distance(b) > f64::from(MAX_SWEEP) {
            a = b;
            report.teleported = true;
        }
        let h = f64::from(cell_size);
        let rho = f64::from(radius);
        let motion = b - a;
        let lo = a.min(b) - rho;
        let hi = a.max(b) + rho;
        let (i0, i1) = ((lo.x / h - 0.5).ceil(), (hi.x / h - 0.5).floor());
        let (k0, k1) = ((lo.y / h - 0.5).ceil(), (hi.y / h - 0.5).floor());
        if !(i0.abs() < 2e9 && i1.abs() < 2e9 && k0.abs() < 2e9 && k1.abs() < 2e9) {
            return report;
        }
        let length_squared = motion.length_squared();
        for i in i0 as i32..=i1 as i32 {
            for k in k0 as i32..=k1 as i32 {
                report.cells += 1;
                let centre = glam::DVec2::new((f64::from(i) + 0.5) * h, (f64::from(k) + 0.5) * h);
                let s = if length_squared > 0.0 {
                    ((centre - a).dot(motion) / length_squared).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let nearest = a + motion * s;
                let offset = centre - nearest;
                let delta = offset.length();
                if delta >= rho {
                    continue;
                }
                let direction = if delta > 0.0 {
                    offset / delta
                } else if length_squared > 0.0 {
                    motion / length_squared.sqrt()
                } else {
                    glam::DVec2::X
                };
                visit((i, k), delta / rho, direction.as_vec2());
            }
        }
        report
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
        if check_trampler(radius, strength).is_err() || !t.is_finite() {
            return StampReport::default();
        }
        let params = self.params;
        let (cells, bounds) = (&mut self.cells, &mut self.bounds);
        let bits = |e: Vec2| (e.x.to_bits(), e.y.to_bits());
        Self::footprint(params.cell_size, from, to, radius, |key, share, e| {
            let f = f64::from(strength) * (1.0 - smooth(share));
            let current = cells.get(&key).map_or(0.0, |c| c.trample(t, &params));
            if f > current {
                *bounds = cover(*bounds, key);
                let cell = cells.entry(key).or_default();
                cell.depth = f;
                cell.direction = e;
                cell.stamped = t;
            } else if let Some(cell) = cells.get_mut(&key) {
                // Two footprints as deep in one tick: the direction with the smaller
                // bits wins, so the order tramplers stamp in does not matter.
                if f == current && cell.stamped == t && bits(e) < bits(cell.direction) {
                    cell.direction = e;
                }
            }
        })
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
        let (cells, bounds) = (&mut self.cells, &mut self.bounds);
        Self::footprint(params.cell_size, from, to, radius, |key, _, _| {
            let current = cells.get(&key).map_or(1.0, |c| c.height_share(t, &params));
            if f64::from(keep) < current {
                *bounds = cover(*bounds, key);
                let cell = cells.entry(key).or_default();
                cell.keep = keep;
                cell.cut = t;
            }
        })
    }

    /// The four cells around ground point `r` and their bilinear weights; `None` when
    /// none of them is stored (outside the bounds, or an empty map).
    #[inline]
    fn around(&self, r: Vec3) -> Option<[((i32, i32), f64); 4]> {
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

    /// a⃗(r, t): the bilinear interpolation of T(t) · e over the four cell centres around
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blade::BladeShape;

    /// MODEL.md's walk: radius 0.4, strength 1, from (0, 0) to (2, 0) over 60 ticks of
    /// 1/60 s; the first tick, at t = 0, stamps the disc at (0, 0).
    fn walked() -> TrampleCells {
        let mut map = TrampleCells::new(TrampleParams::default()).unwrap();
        map.stamp(Vec2::ZERO, Vec2::ZERO, 0.4, 1.0, 0.0);
        for n in 1..=60 {
            let from = Vec2::new((n - 1) as f32 / 30.0, 0.0);
            let to = Vec2::new(n as f32 / 30.0, 0.0);
            map.stamp(from, to, 0.4, 1.0, f64::from(n) / 60.0);
        }
        map
    }

    fn close(got: Vec3, want: [f64; 3], tol: f64) {
        let want = glam::DVec3::from(want);
        let got = got.as_dvec3();
        assert!(
            (got - want).abs().max_element() <= tol,
            "got {got}, want {want}"
        );
    }

    #[test]
    fn the_walk_of_model_md_gives_its_trample_vectors() {
        let map = walked();
        close(
            map.trample_at(Vec3::new(1.0, 0.0, 0.1), 1.0),
            [0.0, 0.0, 0.569882411],
            1e-6,
        );
        close(
            map.trample_at(Vec3::new(1.0, 0.0, 0.3), 1.0),
            [0.0, 0.0, 0.220996993],
            1e-6,
        );
        close(
            map.trample_at(Vec3::new(0.5, 0.0, -0.2), 2.5),
            [0.0, 0.0, -0.086534021],
            1e-6,
        );
        assert_eq!(map.trample_at(Vec3::new(1.0, 0.0, 0.1), 4.5), Vec3::ZERO);
    }

    #[test]
    fn the_trampled_blade_of_model_md() {
        let map = walked();
        let root = Vec3::new(1.0, 0.0, 0.1);
        let a = map.trample_at(root, 1.0);
        let shape = BladeShape::new(1.0, 4).unwrap();
        let mut joints = vec![Vec3::ZERO];
        trampled_joints(
            &shape,
            Vec3::ZERO,
            Vec3::Y,
            Vec3::new(0.6, 0.0, 0.0),
            a,
            1.0,
            0.8,
            |_, j, _| joints.push(j),
        );
        let want = [
            [0.0, 0.0, 0.0],
            [0.023184116, 0.187411270, 0.163827693],
            [0.069305877, 0.371307552, 0.326784559],
            [0.137874911, 0.549387059, 0.488296097],
            [0.228162049, 0.719409852, 0.647796826],
        ];
        for (got, want) in joints.iter().zip(want) {
            close(*got, want, 2e-6);
        }
    }

    #[test]
    fn without_a_trample_the_bend_is_the_model() {
        let shape = BladeShape::new(2.0, 5)
            .unwrap()
            .with_influence(crate::Influence::PowerPlusLinear(2.0))
            .unwrap();
        let b = 0.258778370103; // ω(3.7)
        let plane = shape.reference_joints(b);
        let mut i = 0;
        trampled_joints(
            &shape,
            Vec3::ZERO,
            Vec3::Y,
            Vec3::new(b as f32, 0.0, 0.0),
            Vec3::ZERO,
            1.0,
            0.8,
            |k, j, _| {
                let want = plane[k + 1];
                close(j, [want.x, want.y, 0.0], 1e-6);
                i += 1;
            },
        );
        assert_eq!(i, 5);
    }

    #[test]
    fn recovery_ends_and_the_map_empties() {
        let mut map = walked();
        assert!(map.len() > 30, "{} cells", map.len());
        assert_eq!(map.sweep(2.0), 0, "nothing recovered yet");
        let at = 1.0 + 3.0;
        assert!(map.sweep(at) > 0);
        assert!(map.is_empty(), "every cell recovered 3 s after its stamp");
    }

    #[test]
    fn cutting_keeps_a_share_and_regrows() {
        let mut map = TrampleCells::new(TrampleParams::default()).unwrap();
        map.cut(Vec2::ZERO, Vec2::new(1.0, 0.0), 0.5, 0.2, 10.0);
        let r = Vec3::new(0.5, 0.0, 0.0);
        assert!((map.height_share_at(r, 10.0) - 0.2).abs() < 1e-6);
        // Half way through T_g = 30 s: h = 1 − 0.8 · R_g(15) = 1 − 0.8 · 0.5.
        assert!((map.height_share_at(r, 25.0) - 0.6).abs() < 1e-6);
        assert_eq!(map.height_share_at(r, 40.0), 1.0);
        // A higher keep does not undo a lower cut.
        map.cut(Vec2::ZERO, Vec2::new(1.0, 0.0), 0.5, 0.5, 10.5);
        assert!(
            (map.height_share_at(r, 10.5) - (1.0 - 0.8 * recovery(0.5, 30.0)) as f32).abs() < 1e-6
        );
        assert!(map.sweep(40.0) > 0);
        assert!(map.is_empty(), "all freed at 40 s");
    }

    #[test]
    fn stamps_are_the_same_whatever_their_order() {
        let paths = [
            (Vec2::new(0.0, 0.0), Vec2::new(0.3, 0.1), 0.5, 1.0),
            (Vec2::new(0.4, 0.0), Vec2::new(0.1, 0.2), 0.5, 1.0),
            (Vec2::new(0.2, 0.5), Vec2::new(0.2, -0.5), 0.3, 0.7),
        ];
        let run = |order: &[usize]| {
            let mut map = TrampleCells::new(TrampleParams::default()).unwrap();
            for &i in order {
                let (a, b, r, q) = paths[i];
                map.stamp(a, b, r, q, 1.0);
            }
            map.cells()
                .into_iter()
                .map(|(k, c)| {
                    (
                        k,
                        c.depth.to_bits(),
                        c.direction.x.to_bits(),
                        c.direction.y.to_bits(),
                    )
                })
                .collect::<Vec<_>>()
        };
        let first = run(&[0, 1, 2]);
        for order in [[2, 1, 0], [1, 0, 2], [2, 0, 1]] {
            assert_eq!(run(&order), first);
        }
    }

    #[test]
    fn bad_values_are_refused_and_bounded() {
        for (radius, strength) in [
            (f32::NAN, 1.0),
            (-1.0, 1.0),
            (0.0, 1.0),
            (1e6, 1.0),
            (1.0, 0.0),
            (1.0, 1.5),
            (1.0, f32::NAN),
            (f32::INFINITY, 1.0),
        ] {
            let error = check_trampler(radius, strength).unwrap_err();
            assert!(error.to_string().contains("must be"), "{error}");
            let mut map = TrampleCells::new(TrampleParams::default()).unwrap();
            assert_eq!(
                map.stamp(Vec2::ZERO, Vec2::X, radius, strength, 0.0).cells,
                0
            );
            assert!(map.is_empty());
        }
        assert!(check_cutter(1.0, 1.0).is_err());
        assert!(check_cutter(1.0, -0.1).is_err());
        for params in [
            TrampleParams {
                cell_size: 0.0,
                ..Default::default()
            },
            TrampleParams {
                cell_size: f32::NAN,
                ..Default::default()
            },
            TrampleParams {
                recovery: 0.0,
                ..Default::default()
            },
            TrampleParams {
                recovery: f64::INFINITY,
                ..Default::default()
            },
            TrampleParams {
                flatten: 1.5,
                ..Default::default()
            },
            TrampleParams {
                regrow: -1.0,
                ..Default::default()
            },
        ] {
            assert!(TrampleCells::new(params).is_err(), "{params:?}");
        }
        // A teleport of 10 km stamps the disc where it lands, and says so.
        let mut map = TrampleCells::new(TrampleParams::default()).unwrap();
        let report = map.stamp(Vec2::ZERO, Vec2::new(10_000.0, 0.0), 0.5, 1.0, 0.0);
        assert!(report.teleported);
        assert!(report.cells <= 25, "{} cells looked at", report.cells);
        assert!(map.trample_at(Vec3::new(10_000.0, 0.0, 0.1), 0.0).length() > 0.1);
        assert_eq!(
            map.trample_at(Vec3::new(5_000.0, 0.0, 0.1), 0.0),
            Vec3::ZERO
        );
        // Far from the origin and at non-finite points nothing breaks.
        map.stamp(Vec2::splat(1e9), Vec2::splat(1e9), 0.5, 1.0, 0.0);
        assert_eq!(map.trample_at(Vec3::splat(f32::NAN), 0.0), Vec3::ZERO);
        assert_eq!(map.height_share_at(Vec3::splat(f32::INFINITY), 0.0), 1.0);
    }
}
