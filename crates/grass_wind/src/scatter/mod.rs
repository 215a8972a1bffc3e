//! Fields of blades for the GPU: a rectangle filled with [`FieldBlade`]s from a seed, in
//! square chunks (each one draw and one box for frustum culling), on flat ground or
//! following a height function.
//!
//! Nothing of a blade is stored: it is drawn from an integer hash ([`seed`]) of the
//! field's seed, its chunk's cell and its index in the chunk, its [`BladeId`]. The same
//! spec and seed give the same blades, bit for bit, on the CPU and (through the same
//! hash in WGSL) on the GPU, whatever else is built, so any blade can be made again on
//! its own ([`FieldSpec::blade`]) and a field of any size costs nothing until its blades
//! are asked for. A chunk's blades are stratified: blade `i` stands in square `i mod c²`
//! of a `c × c` grid over its chunk ([`FieldSpec::strata`]), so the blades near a point
//! are found without making the chunk ([`FieldSpec::nearest`]), and the first `m` of a
//! chunk's blades are spread evenly over it.
//!
//! ```
//! use glam::{Vec2, Vec3};
//! use grass_wind::scatter::{FieldSpec, Ground};
//!
//! let spec = FieldSpec { half_size: Vec2::splat(10.0), density: 50.0, ..FieldSpec::default() };
//! spec.validate()?;
//! let chunks = spec.chunks(Vec3::ZERO, &Ground::Flat);
//! let blades: usize = chunks.iter().map(|c| c.blades.len()).sum();
//! // Chunks at the rim are cut; the blades of the whole chunks that fall outside are not
//! // drawn, so the count is the density times the area, give or take a little.
//! assert!((19_000..21_000).contains(&blades), "{blades}");
//! let id = chunks[0].id(0);
//! assert_eq!(spec.blade(id, Vec3::ZERO, &Ground::Flat, &|_| 1.0), Some(chunks[0].blades[0]));
//! # Ok::<(), grass_wind::ModelError>(())
//! ```

mod clumps;
mod edited;
mod edits;
mod grid;
mod ground_mesh;
mod nearest;
pub mod seed;
mod variation;

use core::ops::Range;

use glam::{Vec2, Vec3};

pub use clumps::{CLUMP_REACH, FieldClumps};
pub use edits::{
    CLEAR_CHANNEL, DEFAULT_EDIT_CELL, EDIT_CELL_RANGE, EDIT_TILE, EditFileError, EditMask, EditOp,
    EditReport, EditShape, MAX_EDIT_CELLS, MAX_EDIT_REACH, MAX_EDIT_TILES, tile_hash,
};
pub use grid::{GRID_LIMIT, Grid, Ground};
pub use ground_mesh::{
    EDGE_SLACK, GroundTriangles, MAX_CELL_TRIANGLES, MAX_GROUND_MESH_CELLS,
    MAX_GROUND_MESH_ENTRIES, MAX_GROUND_TRIANGLES, STACK_GAP, TRIANGLE_FLOATS,
};
pub use variation::{BARE_EDGE, FieldVariation, VariationAt, noise};

use crate::check::{
    check_exponent, check_height, check_segments, check_stiffness, positive_finite,
};
use crate::error::ModelError;
use crate::gpu::{FieldBlade, MAX_FIELD_EXPONENT, MAX_FIELD_WIDTH};

/// The most blades a chunk may hold (its mesh has 2 (N + 1) vertices a blade).
pub const MAX_CHUNK_BLADES: u64 = 1 << 18;

/// The most chunks a field may be cut into. Chunks cost nothing until drawn, so this only
/// keeps a chunk's number, X + Z × columns, within a `u32` with room to spare.
pub const MAX_FIELD_CHUNKS: u64 = 1 << 24;

/// The most strata along a chunk's side ([`FieldSpec::strata`]).
pub const MAX_STRATA: u32 = 256;

/// Blades a stratum holds, about ([`FieldSpec::strata`]).
pub const BLADES_PER_STRATUM: u32 = 16;

/// How far [`FieldSpec::nearest`] looks: this many rings of strata around the point.
pub const NEAREST_RINGS: u32 = 64;

/// Draw channels of a blade ([`seed::draw`]), the same in `field_common.wgsl`.
pub mod channel;

/// What a field is filled with. Every range is drawn from evenly, per blade.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "bevy_reflect", derive(bevy_reflect::Reflect))]
#[cfg_attr(feature = "bevy_reflect", reflect(Debug, PartialEq))]
pub struct FieldSpec {
    /// Half the rectangle's size along X and Z, around the field's center.
    pub half_size: Vec2,
    /// Blades per square unit.
    pub density: f32,
    /// The seed: the same seed gives the same blades.
    pub seed: u64,
    /// Segments per blade N (every blade of a field has the same).
    pub segments: u32,
    /// Blade heights H.
    pub height: Range<f32>,
    /// Widths at the root, up to [`MAX_FIELD_WIDTH`].
    pub width: Range<f32>,
    /// Stiffnesses k, within (0, 1].
    pub stiffness: Range<f32>,
    /// Influence exponents p, within (0, [`MAX_FIELD_EXPONENT`]].
    pub exponent: Range<f32>,
    /// Colour tints (1: the field's colours as they are).
    pub shade: Range<f32>,
    /// The side of a square chunk.
    pub chunk_size: f32,
    /// Whether blades stand along the ground's normal (else straight up).
    pub follow_normal: bool,
    /// Variation across the field: patches of taller, darker or bare grass; `None` for
    /// none.
    pub variation: Option<FieldVariation>,
    /// Blades gathered into clumps; `None` for none.
    pub clumps: Option<FieldClumps>,
}

impl Default for FieldSpec {
    fn default() -> Self {
        Self {
            half_size: Vec2::splat(20.0),
            density: 400.0,
            seed: 1,
            segments: 6,
            height: 0.3..0.8,
            width: 0.02..0.045,
            stiffness: 0.6..1.0,
            exponent: 1.5..2.5,
            shade: 0.8..1.2,
            chunk_size: 8.0,
            follow_normal: true,
            variation: None,
            clumps: None,
        }
    }
}

/// Which blade of a field: its chunk's cell (X, Z) and its index among the chunk's
/// draws. It names the same blade for as long as the spec is the same.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
#[cfg_attr(feature = "bevy_reflect", derive(bevy_reflect::Reflect))]
#[cfg_attr(feature = "bevy_reflect", reflect(Debug, PartialEq, Hash))]
pub struct BladeId {
    /// The chunk's place in the field's grid (X, Z).
    pub cell: (u32, u32),
    /// The blade's index among its chunk's draws, below
    /// [`blades_per_chunk`](FieldSpec::blades_per_chunk).
    pub index: u32,
}

/// One chunk of a field: its blades and a box that holds them however they bend.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldChunk {
    /// The chunk's place in the field's grid (X, Z).
    pub cell: (u32, u32),
    /// Each blade's index in the chunk ([`BladeId::index`]), rising.
    pub indices: Vec<u32>,
    /// Its blades, those of its draws that stand in the field and are kept.
    pub blades: Vec<FieldBlade>,
    /// The lowest corner of a box that holds every joint of every blade, bent by any
    /// wind.
    pub min: Vec3,
    /// The highest corner of that box.
    pub max: Vec3,
}

impl FieldChunk {
    /// The id of its `k`-th blade.
    pub fn id(&self, k: usize) -> BladeId {
        BladeId {
            cell: self.cell,
            index: self.indices[k],
        }
    }
}

impl FieldSpec {
    /// Checks every value; the error names the first bad one and its limit.
    pub fn validate(&self) -> Result<(), ModelError> {
        let positive = |field: &str, v: f32| positive_finite(field, f64::from(v));
        positive("half_size.x", self.half_size.x)?;
        positive("half_size.y", self.half_size.y)?;
        positive("chunk_size", self.chunk_size)?;
        if !(self.density.is_finite() && self.density >= 0.0) {
            return Err(ModelError::new(
                "density",
                self.density,
                "must be finite and >= 0",
            ));
        }
        check_segments(self.segments)?;
        if let Some(variation) = &self.variation {
            variation.validate()?;
        }
        if let Some(clumps) = &self.clumps {
            clumps.validate(self.chunk_size)?;
        }
        let range = |field: &str, r: &Range<f32>, check: &dyn Fn(f32) -> bool, limit: &str| {
            for (end, v) in [("start", r.start), ("end", r.end)] {
                if !check(v) {
                    return Err(ModelError::new(format!("{field}.{end}"), v, limit));
                }
            }
            if r.start > r.end {
                return Err(ModelError::new(
                    format!("{field}.end"),
                    r.end,
                    format!("must be >= {field}.start ({})", r.start),
                ));
            }
            Ok(())
        };
        range(
            "height",
            &self.height,
            &|v| check_height(v).is_ok(),
            "must be finite and > 0",
        )?;
        range(
            "width",
            &self.width,
            &|v| (0.0..=MAX_FIELD_WIDTH).contains(&v),
            &format!("must be in [0, {MAX_FIELD_WIDTH}]"),
        )?;
        range(
            "stiffness",
            &self.stiffness,
            &|v| check_stiffness(v).is_ok(),
            "must be in (0, 1]",
        )?;
        range(
            "exponent",
            &self.exponent,
            &|v| check_exponent(v).is_ok() && v <= MAX_FIELD_EXPONENT,
            &format!("must be in (0, {MAX_FIELD_EXPONENT}]"),
        )?;
        range(
            "shade",
            &self.shade,
            &|v| v.is_finite() && v >= 0.0,
            "must be finite and >= 0",
        )?;
        let (cx, cz) = self.grid();
        let cells = u64::from(cx) * u64::from(cz);
        if cells > MAX_FIELD_CHUNKS {
            return Err(ModelError::new(
                "chunk_size",
                self.chunk_size,
                format!(
                    "cuts the field into {cx} x {cz} chunks: at most {MAX_FIELD_CHUNKS} in all"
                ),
            ));
        }
        let per_chunk = f64::from(self.density) * f64::from(self.chunk_size).powi(2);
        if per_chunk.round() > MAX_CHUNK_BLADES as f64 {
            return Err(ModelError::new(
                "density",
                self.density,
                format!(
                    "gives {per_chunk:.0} blades a chunk of side {}: at most {MAX_CHUNK_BLADES}",
                    self.chunk_size
                ),
            ));
        }
        Ok(())
    }

    /// Chunks along X and Z (the last of each row and column may be cut short).
    pub fn grid(&self) -> (u32, u32) {
        let cells = |half: f32| (2.0 * half / self.chunk_size).ceil().clamp(1.0, 65_536.0) as u32;
        (cells(self.half_size.x), cells(self.half_size.y))
    }

    /// Blades in a whole chunk: the density times its area, rounded.
    pub fn blades_per_chunk(&self) -> u32 {
        let n = f64::from(self.density) * f64::from(self.chunk_size).powi(2);
        n.round().clamp(0.0, f64::from(u32::MAX)) as u32
    }
    /// Strata along a chunk's side, c: the chunk is cut into c × c squares, about
    /// [`BLADES_PER_STRATUM`] blades each, at most [`MAX_STRATA`].
    pub fn strata(&self) -> u32 {
        let n = f64::from(self.blades_per_chunk()) / f64::from(BLADES_PER_STRATUM);
        (n.sqrt().floor() as u32).clamp(1, MAX_STRATA)
    }

    /// The chunk at ground position `p` (relative to the center), if inside the field.
    pub fn cell_at(&self, p: Vec2) -> Option<(u32, u32)> {
        let at = (p + self.half_size) / self.chunk_size;
        let (cx, cz) = self.grid();
        (at.is_finite() && at.cmpge(Vec2::ZERO).all() && p.cmple(self.half_size).all())
            .then(|| ((at.x as u32).min(cx - 1), (at.y as u32).min(cz - 1)))
    }

    /// The −X −Z corner of the chunk at `cell`, relative to the center.
    pub fn chunk_origin(&self, cell: (u32, u32)) -> Vec2 {
        -self.half_size + Vec2::new(cell.0 as f32, cell.1 as f32) * self.chunk_size
    }

    /// Blade `id` of the field centerd at `center`: drawn from the seed, on `ground`,
    /// kept where its draw falls below the `density` scale (as in
    /// [`chunks_with`](Self::chunks_with)). `None` where the id is past the grid or the
    /// chunk's draws, the blade stands outside the rectangle, or the scale drops it.
    ///
    /// For speed it does not check the spec: ask it of a spec that
    /// [`validate`](Self::validate)s (an invalid one gives blades of no meaning, never
    /// a panic).
    pub fn blade(
        &self,
        id: BladeId,
        center: Vec3,
        ground: &Ground,
        density: &dyn Fn(Vec2) -> f32,
    ) -> Option<FieldBlade> {
        self.blade_of(id, center, ground, density, None)
    }

    /// Blade `id`, under `edits` if any; `None` past the grid or the chunk's draws.
    pub(crate) fn blade_of(
        &self,
        id: BladeId,
        center: Vec3,
        ground: &Ground,
        density: &dyn Fn(Vec2) -> f32,
        edits: Option<&EditMask>,
    ) -> Option<FieldBlade> {
        let (cx, cz) = self.grid();
        let n = self.blades_per_chunk();
        if id.cell.0 >= cx || id.cell.1 >= cz || id.index >= n {
            return None;
        }
        let key = self.blade_key(id);
        self.blade_from(key, id, center, ground, density, edits)
    }

    pub(crate) fn blade_from(
        &self,
        key: u32,
        id: BladeId,
        center: Vec3,
        ground: &Ground,
        density: &dyn Fn(Vec2) -> f32,
        edits: Option<&EditMask>,
    ) -> Option<FieldBlade> {
        let unit = |c: u32| seed::unit(seed::draw(key, c));
        let p = self.place(key, id)?;
        // The draw is < 1, so a scale of 1 or more keeps every blade; NaN keeps none.
        let mut scale = density(p);
        let patch = self
            .variation
            .map(|variation| variation.at(seed::field_key(self.seed), p));
        if let Some(patch) = patch {
            scale *= patch.keep;
        }
        if scale.is_nan() || unit(channel::KEEP) >= scale {
            return None;
        }
        // The lasting edits, as `make_blade` reads them: a share cleared, a share kept.
        let (cleared, kept) = edits.map_or((0.0, 1.0), |e| e.at(p));
        if cleared > 0.0 && unit(channel::CLEAR) < cleared {
            return None;
        }
        let pick = |r: &Range<f32>, c: u32| r.start + (r.end - r.start) * unit(c);
        let (y, normal) = ground.at(p, self.normal_step())?;
        let (tall, wide, dark) = patch.map_or((1.0, 1.0, 1.0), |p| (p.height, p.width, p.shade));
        Some(FieldBlade {
            root: center + Vec3::new(p.x, y, p.y),
            up: if self.follow_normal { normal } else { Vec3::Y },
            yaw: unit(channel::YAW) * core::f32::consts::TAU,
            height: pick(&self.height, channel::HEIGHT) * tall * kept,
            width: pick(&self.width, channel::WIDTH) * wide,
            stiffness: pick(&self.stiffness, channel::STIFFNESS),
            exponent: pick(&self.exponent, channel::EXPONENT),
            shade: pick(&self.shade, channel::SHADE) * dark,
        })
    }

    /// The key blade `id`'s draws are made from ([`seed::draw`]): of its index, in its
    /// chunk, in the field of this seed.
    pub fn blade_key(&self, id: BladeId) -> u32 {
        seed::blade_key(
            seed::chunk_key(seed::field_key(self.seed), id.cell),
            id.index,
        )
    }

    /// The step of the central differences a blade's normal is taken over.
    pub fn normal_step(&self) -> f32 {
        (self.chunk_size / 64.0).max(1e-3)
    }

    /// Every chunk of the field centerd at `center`, in grid order (X fastest), with its
    /// blades. A spec that does not [`validate`](Self::validate) gives no chunk. Made
    /// blade by blade, so for a small field: a large one is asked for by chunk
    /// ([`chunk_with`](Self::chunk_with)) or by blade.
    pub fn chunks(&self, center: Vec3, ground: &Ground) -> Vec<FieldChunk> {
        self.chunks_with(center, ground, &|_| 1.0)
    }

    /// [`chunks`](Self::chunks), the density scaled at each ground position (relative to
    /// the center) by `density`, clamped to [0, 1] (NaN counts as 0): a blade is kept
    /// where its own draw in [0, 1) falls below the scale. Every blade is drawn whatever
    /// the scale, so painting the scale down somewhere removes blades there and moves no
    /// other.
    pub fn chunks_with(
        &self,
        center: Vec3,
        ground: &Ground,
        density: &dyn Fn(Vec2) -> f32,
    ) -> Vec<FieldChunk> {
        if self.validate().is_err() {
            return Vec::new();
        }
        let (cx, cz) = self.grid();
        let mut chunks = Vec::with_capacity(cx as usize * cz as usize);
        for z in 0..cz {
            for x in 0..cx {
                chunks.push(self.chunk_with((x, z), center, ground, density));
            }
        }
        chunks
    }

    /// The chunk at `cell`.
    pub fn chunk(&self, cell: (u32, u32), center: Vec3, ground: &Ground) -> FieldChunk {
        self.chunk_with(cell, center, ground, &|_| 1.0)
    }

    /// The chunk at `cell`, its density scaled as in [`chunks_with`](Self::chunks_with).
    pub fn chunk_with(
        &self,
        cell: (u32, u32),
        center: Vec3,
        ground: &Ground,
        density: &dyn Fn(Vec2) -> f32,
    ) -> FieldChunk {
        self.chunk_from(cell, center, ground, density, None)
    }

    /// The chunk's rectangle within the field (relative to the center): cut at the rim.
    pub fn chunk_rect(&self, cell: (u32, u32)) -> (Vec2, Vec2) {
        let lo = self.chunk_origin(cell);
        let hi = (lo + Vec2::splat(self.chunk_size)).min(self.half_size);
        (lo, hi.max(lo))
    }

    /// The tallest a blade may be: the height range's end, times the variation's most.
    pub fn tallest(&self) -> f32 {
        self.height.end * self.variation.map_or(1.0, |p| 1.0 + p.height)
    }

    /// A box that holds every joint of every blade the chunk at `cell` may have, bent by
    /// any wind, where its ground lies between `ground.0` and `ground.1` above the
    /// center (its blades drawn into clumps up to [`clump_shift`](Self::clump_shift)
    /// beyond its rectangle): made without its blades.
    pub fn chunk_box(&self, cell: (u32, u32), center: Vec3, ground: (f32, f32)) -> (Vec3, Vec3) {
        let (lo, hi) = self.chunk_rect(cell);
        let shift = Vec2::splat(self.clump_shift());
        let (lo, hi) = (lo - shift, hi + shift);
        let tall = self.tallest();
        (
            center + Vec3::new(lo.x, ground.0, lo.y) - Vec3::splat(tall),
            center + Vec3::new(hi.x, ground.1, hi.y) + Vec3::splat(tall),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blade::{BladeShape, Influence};

    #[test]
    fn the_same_seed_gives_the_same_blades_chunk_by_chunk() {
        let spec = FieldSpec {
            half_size: Vec2::new(9.0, 5.0),
            density: 20.0,
            chunk_size: 4.0,
            ..FieldSpec::default()
        };
        let hills = |p: Vec2| 0.3 * (p.x * 0.5).sin() * (p.y * 0.3).cos();
        let ground = Ground::Heights(&hills);
        let a = spec.chunks(Vec3::new(1.0, 2.0, 3.0), &ground);
        let b = spec.chunks(Vec3::new(1.0, 2.0, 3.0), &ground);
        assert_eq!(a, b);
        assert_eq!(a.len(), 5 * 3);
        // A chunk rebuilt alone is the same chunk.
        let again = spec.chunk(a[7].cell, Vec3::new(1.0, 2.0, 3.0), &ground);
        assert_eq!(again, a[7]);
        // Each blade made on its own by its id is the same blade.
        let mut count = 0;
        for c in &a {
            assert_eq!(c.indices.len(), c.blades.len());
            assert!(c.indices.windows(2).all(|w| w[0] < w[1]));
            for (k, blade) in c.blades.iter().enumerate() {
                let alone = spec.blade(c.id(k), Vec3::new(1.0, 2.0, 3.0), &ground, &|_| 1.0);
                assert_eq!(alone, Some(*blade));
            }
            count += c.blades.len();
        }
        // Counts follow the density and the area (the rim's chunks are cut).
        let want = 18.0 * 10.0 * 20.0;
        assert!((count as f64 - want).abs() <= 0.02 * want, "{count} blades");
        let other = FieldSpec {
            seed: 2,
            ..spec.clone()
        }
        .chunks(Vec3::ZERO, &ground);
        assert_ne!(other[0].blades, a[0].blades);
        // Blades stand on the ground, along its normal, inside the rectangle.
        for blade in a.iter().flat_map(|c| &c.blades) {
            let p = Vec2::new(blade.root.x - 1.0, blade.root.z - 3.0);
            assert!(p.abs().cmple(spec.half_size).all(), "{p}");
            assert!((blade.root.y - 2.0 - hills(p)).abs() < 1e-5);
            assert!(blade.up.y > 0.9 && blade.up.is_normalized());
            assert!(spec.height.contains(&blade.height) || blade.height == spec.height.end);
        }
    }

    #[test]
    fn a_chunks_box_holds_its_blades_under_any_wind() {
        let spec = FieldSpec {
            half_size: Vec2::splat(3.0),
            density: 30.0,
            chunk_size: 3.0,
            segments: 5,
            ..FieldSpec::default()
        };
        let hills = |p: Vec2| 0.5 * (p.x * 0.8).sin();
        for chunk in spec.chunks(Vec3::ZERO, &Ground::Heights(&hills)) {
            for blade in &chunk.blades {
                let shape = BladeShape::from_parts(
                    blade.height,
                    spec.segments,
                    Influence::Power(blade.exponent),
                    blade.stiffness,
                )
                .expect("a valid blade");
                for wind in [Vec3::X, -Vec3::Z, Vec3::new(0.6, 0.0, -0.8), Vec3::ZERO] {
                    let mut joints = [Vec3::ZERO; 6];
                    let mut rotations = [glam::Quat::IDENTITY; 5];
                    shape.reference_world_pose(
                        blade.root,
                        blade.rotation(),
                        wind,
                        &mut joints,
                        &mut rotations,
                    );
                    for j in joints {
                        assert!(j.cmpge(chunk.min).all() && j.cmple(chunk.max).all());
                    }
                }
            }
        }
    }

    #[test]
    fn a_density_scale_removes_blades_where_it_is_low_and_moves_no_other() {
        let spec = FieldSpec {
            half_size: Vec2::new(6.0, 4.0),
            density: 40.0,
            chunk_size: 4.0,
            ..FieldSpec::default()
        };
        let all = spec.chunks(Vec3::ZERO, &Ground::Flat);
        // Scale 1 everywhere is the plain field.
        assert_eq!(spec.chunks_with(Vec3::ZERO, &Ground::Flat, &|_| 1.0), all);
        // Nothing where the scale is 0 (or NaN); about half where it is 0.5.
        let half = |p: Vec2| {
            if p.x < 0.0 {
                0.0
            } else if p.y < 0.0 {
                f32::NAN
            } else {
                0.5
            }
        };
        let masked = spec.chunks_with(Vec3::ZERO, &Ground::Flat, &half);
        let kept: Vec<FieldBlade> = masked.iter().flat_map(|c| c.blades.clone()).collect();
        assert!(kept.iter().all(|b| b.root.x >= 0.0 && b.root.z >= 0.0));
        let quarter: Vec<&FieldBlade> = all
            .iter()
            .flat_map(|c| &c.blades)
            .filter(|b| b.root.x >= 0.0 && b.root.z >= 0.0)
            .collect();
        let ratio = kept.len() as f64 / quarter.len() as f64;
        assert!(
            (0.4..0.6).contains(&ratio),
            "{} of {}",
            kept.len(),
            quarter.len()
        );
        // Each kept blade is one of the plain field's, unchanged.
        assert!(kept.iter().all(|b| quarter.contains(&b)));
        // And keeps its id.
        for (c, plain) in masked.iter().zip(&all) {
            for (k, blade) in c.blades.iter().enumerate() {
                let at = plain
                    .indices
                    .binary_search(&c.indices[k])
                    .expect("a plain blade");
                assert_eq!(plain.blades[at], *blade);
            }
        }
    }

    #[test]
    fn the_nearest_blade_is_the_nearest_of_all_and_found_from_its_strata() {
        let plain = FieldSpec {
            half_size: Vec2::new(7.0, 5.0),
            density: 60.0,
            chunk_size: 4.0,
            ..FieldSpec::default()
        };
        // Clumped into tight tufts with bare ground between, the blades stand up to 1.9
        // units from their strata.
        let clumped = FieldSpec {
            clumps: Some(FieldClumps {
                size: 2.0,
                pull: 0.9,
            }),
            ..plain.clone()
        };
        for spec in [plain, clumped] {
            nearest_of(&spec);
        }
    }

    fn nearest_of(spec: &FieldSpec) {
        let center = Vec3::new(100.0, 1.0, -50.0);
        let hills = |p: Vec2| 0.2 * (p.x * 0.7).sin();
        let ground = Ground::Heights(&hills);
        // A hole in the middle: the nearest blade to its center is on its rim.
        let hole = |p: Vec2| if p.length() < 2.0 { 0.0 } else { 1.0 };
        let all: Vec<(BladeId, FieldBlade)> = spec
            .chunks_with(center, &ground, &hole)
            .iter()
            .flat_map(|c| (0..c.blades.len()).map(move |k| (c.id(k), c.blades[k])))
            .collect();
        assert!(spec.strata() > 1, "{} strata", spec.strata());
        let flat = |b: &FieldBlade| Vec2::new(b.root.x - center.x, b.root.z - center.z);
        let points = [
            Vec2::ZERO,
            Vec2::new(1.0, -0.5),
            Vec2::new(3.3, 2.1),
            Vec2::new(-6.9, 4.9),
            Vec2::new(7.0, 5.0),
            // Outside the field: the nearest is on its rim.
            Vec2::new(30.0, -2.0),
            Vec2::new(-9.0, 11.0),
        ];
        // And a walk across the field, where a clump may lie across strata.
        let walk =
            (0..150).map(|i| Vec2::new(i as f32 * 0.093 - 7.0, (i as f32 * 0.37).sin() * 5.0));
        for p in points.into_iter().chain(walk) {
            let found = spec.nearest(p, center, &ground, &hole).expect("a blade");
            let best = all
                .iter()
                .map(|(_, b)| flat(b).distance(p))
                .fold(f32::INFINITY, f32::min);
            assert_eq!(flat(&found.1).distance(p), best, "at {p}");
            assert!(all.contains(&found), "at {p}");
        }
        let none = spec.nearest(Vec2::ZERO, center, &ground, &|_| 0.0);
        assert_eq!(none, None);
        assert_eq!(spec.nearest(Vec2::NAN, center, &ground, &hole), None);
    }

    #[test]
    fn a_chunks_first_blades_are_spread_over_it_and_its_box_is_known_unmade() {
        let spec = FieldSpec {
            half_size: Vec2::splat(8.0),
            density: 100.0,
            chunk_size: 8.0,
            ..FieldSpec::default()
        };
        let c = spec.strata();
        assert_eq!(c, 20, "6,400 blades a chunk in 20 x 20 strata of 16");
        let hills = |p: Vec2| 0.3 * (p.y * 0.4).cos();
        let chunk = spec.chunk((1, 0), Vec3::ZERO, &Ground::Heights(&hills));
        // The first c² blades stand one in each stratum.
        let side = spec.chunk_size / c as f32;
        let lo = spec.chunk_origin((1, 0));
        let mut seen = vec![false; (c * c) as usize];
        for (k, blade) in chunk.blades.iter().enumerate().take((c * c) as usize) {
            let at = ((Vec2::new(blade.root.x, blade.root.z) - lo) / side).floor();
            let s = at.y as u32 * c + at.x as u32;
            assert_eq!(s, chunk.indices[k] % (c * c));
            seen[s as usize] = true;
        }
        assert!(seen.iter().all(|&s| s));
        // The box made from the ground's range holds the box made from the blades.
        let (min, max) = spec.chunk_box((1, 0), Vec3::ZERO, (-0.3, 0.3));
        assert!(chunk.min.cmpge(min).all() && chunk.max.cmple(max).all());
        assert_eq!(spec.cell_at(Vec2::new(0.1, -8.0)), Some((1, 0)));
        assert_eq!(spec.cell_at(Vec2::new(8.0, 8.0)), Some((1, 1)));
        assert_eq!(spec.cell_at(Vec2::new(8.1, 0.0)), None);
        assert_eq!(
            spec.blade(
                BladeId {
                    cell: (2, 0),
                    index: 0
                },
                Vec3::ZERO,
                &Ground::Flat,
                &|_| 1.0
            ),
            None
        );
        let n = spec.blades_per_chunk();
        assert_eq!(
            spec.blade(
                BladeId {
                    cell: (0, 0),
                    index: n
                },
                Vec3::ZERO,
                &Ground::Flat,
                &|_| 1.0
            ),
            None
        );
    }

    #[test]
    fn bad_specs_name_the_field_and_give_no_blades() {
        let cases = [
            (
                FieldSpec {
                    density: f32::NAN,
                    ..FieldSpec::default()
                },
                "density",
            ),
            (
                FieldSpec {
                    segments: 0,
                    ..FieldSpec::default()
                },
                "segments",
            ),
            (
                FieldSpec {
                    height: 0.0..1.0,
                    ..FieldSpec::default()
                },
                "height.start",
            ),
            (
                FieldSpec {
                    height: 1.0..0.5,
                    ..FieldSpec::default()
                },
                "height.end",
            ),
            (
                FieldSpec {
                    stiffness: 0.5..1.5,
                    ..FieldSpec::default()
                },
                "stiffness.end",
            ),
            (
                FieldSpec {
                    chunk_size: 0.0,
                    ..FieldSpec::default()
                },
                "chunk_size",
            ),
            (
                FieldSpec {
                    density: 1e9,
                    ..FieldSpec::default()
                },
                "density",
            ),
            (
                FieldSpec {
                    density: 0.0,
                    chunk_size: 1e-3,
                    ..FieldSpec::default()
                },
                "chunk_size",
            ),
        ];
        for (spec, field) in cases {
            let e = spec.validate().expect_err(field);
            assert_eq!(e.field, field, "{e}");
            assert!(spec.chunks(Vec3::ZERO, &Ground::Flat).is_empty());
        }
    }
}
