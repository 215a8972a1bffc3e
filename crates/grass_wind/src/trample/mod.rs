//! Trampling and cutting: docs/model.md's "Interaction" section. Grass remembers what walked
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

use std::hash::Hasher;

use glam::Vec2;

mod cells;
pub mod gpu;
mod log;
mod shape;

pub use cells::{MAX_MAP_CELLS, MAX_STAMP_CELLS, StampReport, TrampleCells};
pub use log::{CHANGE_LOG_LIMIT, CellChanges, ChangeLog};
pub use shape::FootprintShape;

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

/// The shortest recovery and regrowth times accepted, in seconds: a shorter one (a
/// subnormal number a GPU flushes to zero among them) would divide by nothing.
pub const MIN_PERIOD: f64 = 1e-3;

/// The smallest and largest cell sides accepted.
pub const CELL_SIZE_RANGE: (f32, f32) = (0.01, 16.0);

/// The settings of the map: docs/model.md's h, T_r, λ and T_g.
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
        check_period("recovery", self.recovery)?;
        if !(0.0..=1.0).contains(&self.flatten) {
            return Err(ModelError::new(
                "flatten",
                self.flatten,
                "must be in [0, 1]",
            ));
        }
        check_period("regrow", self.regrow)?;
        Ok(())
    }
}

/// Checks a recovery or regrowth time: finite and at least [`MIN_PERIOD`].
fn check_period(field: &'static str, value: f64) -> Result<(), ModelError> {
    positive_finite(field, value)?;
    if value < MIN_PERIOD {
        return Err(ModelError::new(
            field,
            value,
            format!("must be at least {MIN_PERIOD} s"),
        ));
    }
    Ok(())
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

/// The hashers of one map's cells: keyed by a random key made with the map (from the
/// standard library's `RandomState`), so that no set of cell keys, crafted in a saved
/// file or sent by a server, can be made to collide in the map's table without knowing
/// it. What the map holds and every answer it gives do not depend on the key; only the
/// order of [`TrampleCells::iter`] does, which is documented as no set order.
#[derive(Clone, Debug)]
pub struct CellState {
    key: u64,
}

impl CellState {
    /// A state of a new random key.
    pub fn new() -> Self {
        use std::hash::BuildHasher;
        let key = std::collections::hash_map::RandomState::new().hash_one(0x5eed_u64);
        Self { key }
    }
}

impl Default for CellState {
    fn default() -> Self {
        Self::new()
    }
}

impl std::hash::BuildHasher for CellState {
    type Hasher = CellHasher;

    fn build_hasher(&self) -> CellHasher {
        CellHasher(self.key)
    }
}

/// splitmix64's finalizer: a bijection of `u64` whose every output bit depends on every
/// input bit.
fn mix(mut x: u64) -> u64 {
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// A hasher for cell coordinates, started from its map's key ([`CellState`]).
pub struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        mix(self.0)
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = mix(self.0.rotate_left(8) ^ u64::from(b));
        }
    }

    fn write_i32(&mut self, i: i32) {
        self.0 = mix(self.0.rotate_left(32) ^ u64::from(i as u32));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blade::BladeShape;
    use glam::Vec3;

    /// docs/model.md's walk: radius 0.4, strength 1, from (0, 0) to (2, 0) over 60 ticks of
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

    /// docs/model.md's tilted trampled blade: a = min(‖a⃗‖, 1) = 0.5 is taken before the
    /// projection across û (its ‖a⃗⊥‖ would put the tip about 1e-2 · H off).
    #[test]
    fn the_tilted_trampled_blade_of_model_md() {
        let shape = BladeShape::new(1.0, 4).unwrap();
        let up = Vec3::new(0.4, 1.0, 0.0).normalize();
        let mut joints = Vec::new();
        trampled_joints(
            &shape,
            Vec3::ZERO,
            up,
            Vec3::new(0.5, 0.0, 0.0),
            Vec3::new(0.3, 0.0, 0.4),
            1.0,
            0.8,
            |_, j, _| joints.push(j),
        );
        let want = [
            [0.168462227, 0.141217633, 0.119071651],
            [0.350825454, 0.265721873, 0.236299411],
            [0.545493169, 0.372324631, 0.351366056],
            [0.750764563, 0.459989336, 0.463965143],
        ];
        assert_eq!(joints.len(), 4);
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

    /// The worst values the checks accept (cells of 0.01 m, a radius of 64 m, a move of
    /// exactly MAX_SWEEP) stay inside the budget: the cells a stamp looks at and the
    /// cells the map holds are counted, never the time.
    #[test]
    fn the_worst_accepted_stamps_stay_within_the_budget() {
        let fine = TrampleParams {
            cell_size: CELL_SIZE_RANGE.0,
            ..Default::default()
        };
        let mut map = TrampleCells::new(fine).unwrap();
        let (from, to) = (Vec2::ZERO, Vec2::new(MAX_SWEEP, 0.0));
        // A disc of 64 m is 1.6e8 cells of 0.01 m: refused whole, standing or moving.
        for (from, to) in [(from, to), (to, to)] {
            let report = map.stamp(from, to, MAX_RADIUS, 1.0, 0.0);
            assert!(report.refused, "{report:?}");
            assert!(report.over_budget > MAX_STAMP_CELLS, "{report:?}");
            assert_eq!(report.cells, 0);
            assert!(map.is_empty());
            let cut = map.cut(from, to, MAX_RADIUS, 0.5, 0.0);
            assert!(cut.refused && cut.cells == 0, "{cut:?}");
        }
        // A sweep of 256 m with a radius of 5 m would look at 1.4e8 cells: only the disc
        // where it ends is stamped (7.9e5 cells), and that is said.
        let report = map.stamp(from, to, 5.0, 1.0, 0.0);
        assert!(
            !report.refused && report.over_budget > MAX_STAMP_CELLS,
            "{report:?}"
        );
        assert!(
            report.cells > 0 && report.cells <= MAX_STAMP_CELLS,
            "{report:?}"
        );
        // Half way out of the disc, pressed outward at half depth.
        let pressed = map.trample_at(Vec3::new(MAX_SWEEP + 2.5, 0.0, 0.0), 0.0);
        assert!((pressed.x - 0.5).abs() < 1e-3, "{pressed}");
        assert_eq!(map.trample_at(Vec3::new(100.0, 0.0, 0.0), 0.0), Vec3::ZERO);
        // At the default cells the widest accepted sweep fits the budget whole.
        let mut map = TrampleCells::new(TrampleParams::default()).unwrap();
        let diagonal = Vec2::splat(MAX_SWEEP / 2f32.sqrt() * 0.999);
        let report = map.stamp(Vec2::ZERO, diagonal, MAX_RADIUS, 1.0, 0.0);
        assert_eq!(report.over_budget, 0, "{report:?}");
        assert!(
            report.cells <= MAX_STAMP_CELLS && report.dropped == 0,
            "{report:?}"
        );
        // Many stamps fill the map to its limit and no further: the cells held are
        // counted, and the ones left out said.
        let mut map = TrampleCells::new(TrampleParams::default()).unwrap();
        let (mut dropped, mut looked) = (0, 0);
        for n in 0..24 {
            let at = Vec2::new(n as f32 * 200.0, 0.0);
            let report = map.stamp(
                at,
                at + Vec2::new(0.0, MAX_SWEEP * 0.99),
                MAX_RADIUS,
                1.0,
                0.0,
            );
            assert!(report.cells <= MAX_STAMP_CELLS, "{report:?}");
            dropped += report.dropped;
            looked += report.cells;
            assert!(map.len() <= MAX_MAP_CELLS, "{} cells", map.len());
        }
        assert_eq!(map.len(), MAX_MAP_CELLS, "the map fills to its limit");
        assert!(
            dropped > 0 && looked > MAX_MAP_CELLS,
            "{dropped} dropped of {looked}"
        );
        // A cell it holds still deepens: the first disc again, deeper than it recovered to.
        let before = map.trample_at(Vec3::new(0.1, 0.0, 0.1), 2.0);
        let report = map.stamp(Vec2::ZERO, Vec2::ZERO, 1.0, 1.0, 2.0);
        assert_eq!(report.dropped, 0, "{report:?}");
        assert!(map.trample_at(Vec3::new(0.1, 0.0, 0.1), 2.0).length() > before.length());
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
            // Below a millisecond (a subnormal among them, which a GPU flushes to 0).
            TrampleParams {
                recovery: 9e-4,
                ..Default::default()
            },
            TrampleParams {
                regrow: 1e-310,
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

    #[test]
    fn the_change_log_names_every_cell_that_changed() {
        let mut map = TrampleCells::new(TrampleParams::default()).unwrap();
        map.stamp(Vec2::ZERO, Vec2::ZERO, 0.4, 1.0, 0.0);
        assert!(map.take_changes().is_empty(), "no log until asked for");
        map.log_changes(true);
        assert!(map.take_changes().all, "a new log starts from everything");
        let before = map.cells();
        map.stamp(Vec2::ZERO, Vec2::new(0.5, 0.0), 0.4, 1.0, 0.5);
        map.cut(Vec2::new(1.0, 1.0), Vec2::new(1.0, 1.0), 0.3, 0.2, 0.5);
        let changes = map.take_changes();
        assert!(!changes.all);
        // Exactly the cells whose value differs (or that are new) are named.
        let after = map.cells();
        for (key, cell) in &after {
            let old = before.iter().find(|(k, _)| k == key).map(|(_, c)| *c);
            assert_eq!(
                old != Some(*cell),
                changes.cells.contains(key),
                "cell {key:?}: {old:?} → {cell:?}"
            );
        }
        assert!(map.take_changes().is_empty(), "taken");
        // Forgetting names the cells forgotten.
        let stored: Vec<_> = map.cells().into_iter().map(|(k, _)| k).collect();
        assert_eq!(map.sweep(1e3), stored.len());
        let mut freed = map.take_changes().cells;
        freed.sort_unstable();
        assert_eq!(freed, stored);
        map.clear();
        assert!(map.take_changes().all);
        map.log_changes(false);
        map.stamp(Vec2::ZERO, Vec2::ZERO, 0.4, 1.0, 2e3);
        assert!(map.take_changes().is_empty());
    }

    #[test]
    fn a_replica_keeps_its_own_log_and_follows_by_set_cells() {
        let mut map = TrampleCells::new(TrampleParams::default()).unwrap();
        map.log_changes(true);
        map.log_changes_for(ChangeLog::Replica, true);
        let _ = (map.take_changes(), map.take_changes_for(ChangeLog::Replica));
        map.stamp(Vec2::ZERO, Vec2::new(1.0, 0.0), 0.4, 1.0, 0.5);
        // Each log names the change, and taking one leaves the other.
        let gpu = map.take_changes();
        assert!(!gpu.cells.is_empty());
        assert_eq!(map.take_changes_for(ChangeLog::Replica), gpu);
        // A replica set from the changed cells' values equals the map.
        let mut replica = TrampleCells::new(TrampleParams::default()).unwrap();
        let set = |m: &TrampleCells, keys: &[(i32, i32)]| {
            keys.iter()
                .map(|&(i, k)| ((i, k), m.cell(i, k).copied()))
                .collect::<Vec<_>>()
        };
        assert_eq!(replica.set_cells(set(&map, &gpu.cells)), 0);
        assert_eq!(replica.cells(), map.cells());
        // Forgotten cells are forgotten in the replica too, and answer as untouched.
        map.sweep(1e3);
        let gone = map.take_changes_for(ChangeLog::Replica);
        assert_eq!(replica.set_cells(set(&map, &gone.cells)), 0);
        assert!(replica.is_empty());
        assert_eq!(
            replica.trample_at(Vec3::new(0.5, 0.0, 0.0), 1e3),
            Vec3::ZERO
        );
        // A value out of range is left out, and counted.
        let bad = TrampleCell {
            depth: 2.0,
            ..TrampleCell::default()
        };
        assert_eq!(replica.set_cells([((0, 0), Some(bad))]), 1);
        assert!(replica.is_empty());
    }

    #[test]
    fn each_map_keys_its_cell_hasher_afresh_and_answers_alike() {
        use std::hash::BuildHasher;
        let (a, b) = (CellState::new(), CellState::new());
        // Two maps' keys differ (2⁻⁶⁴ odds against), so a key set crafted against one
        // hasher is spread by another.
        let same = (0..64)
            .filter(|&i| a.hash_one((i, -i)) == b.hash_one((i, -i)))
            .count();
        assert_eq!(same, 0);
        // Each is a bijection of its cell: no two cells of a block share a hash.
        let hashes: std::collections::HashSet<u64> = (-50..50)
            .flat_map(|i| (-50..50).map(move |k| (i, k)))
            .map(|cell| a.hash_one(cell))
            .collect();
        assert_eq!(hashes.len(), 100 * 100);
        // And the maps hold and answer the same, whatever their keys.
        let (one, two) = (walked(), walked());
        assert_eq!(one.cells(), two.cells());
    }
}
