//! Fields of blades for the GPU: a rectangle filled with [`FieldBlade`]s from a seed, in
//! square chunks (each one draw and one box for frustum culling), on flat ground or
//! following a height function.
//!
//! The same spec and seed give the same blades, bit for bit, chunk by chunk: a chunk's
//! blades depend only on the seed and the chunk's place, so a field can be rebuilt, or a
//! chunk on its own, and every blade keeps its index.
//!
//! ```
//! use glam::{Vec2, Vec3};
//! use grass_wind::scatter::{FieldSpec, Ground};
//!
//! let spec = FieldSpec { half_extents: Vec2::splat(10.0), density: 50.0, ..FieldSpec::default() };
//! spec.validate()?;
//! let chunks = spec.chunks(Vec3::ZERO, &Ground::Flat);
//! let blades: usize = chunks.iter().map(|c| c.blades.len()).sum();
//! assert_eq!(blades, 20 * 20 * 50);
//! # Ok::<(), grass_wind::ModelError>(())
//! ```

use core::ops::Range;

use glam::{Vec2, Vec3};

use crate::check::{
    check_exponent, check_height, check_segments, check_stiffness, positive_finite,
};
use crate::error::ModelError;
use crate::gpu::{FieldBlade, MAX_FIELD_EXPONENT, MAX_FIELD_WIDTH};

/// The most blades a field may hold.
pub const MAX_FIELD_BLADES: u64 = 50_000_000;

/// The most chunks a field may be cut into.
pub const MAX_FIELD_CHUNKS: u64 = 1 << 18;

/// What a field is filled with. Every range is drawn from evenly, per blade.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "bevy_reflect", derive(bevy_reflect::Reflect))]
#[cfg_attr(feature = "bevy_reflect", reflect(Debug, PartialEq))]
pub struct FieldSpec {
    /// Half the rectangle's size along X and Z, around the field's centre.
    pub half_extents: Vec2,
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
}

impl Default for FieldSpec {
    fn default() -> Self {
        Self {
            half_extents: Vec2::splat(20.0),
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
        }
    }
}

/// The ground a field stands on.
pub enum Ground<'a> {
    /// The plane through the field's centre.
    Flat,
    /// Heights above the field's centre at ground positions (X, Z) relative to it.
    Heights(&'a dyn Fn(Vec2) -> f32),
}

impl Ground<'_> {
    /// The height and unit normal at `p` (relative to the field's centre); the normal from
    /// central differences over `step`.
    fn at(&self, p: Vec2, step: f32) -> (f32, Vec3) {
        match self {
            Ground::Flat => (0.0, Vec3::Y),
            Ground::Heights(h) => {
                let y = h(p);
                let dx = h(p + Vec2::X * step) - h(p - Vec2::X * step);
                let dz = h(p + Vec2::Y * step) - h(p - Vec2::Y * step);
                let normal = Vec3::new(-dx, 2.0 * step, -dz).normalize_or(Vec3::Y);
                let y = if y.is_finite() { y } else { 0.0 };
                (y, if normal.y > 0.0 { normal } else { Vec3::Y })
            }
        }
    }
}

/// One chunk of a field: its blades and a box that holds them however they bend.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldChunk {
    /// The chunk's place in the field's grid (X, Z).
    pub cell: (u32, u32),
    /// The index of its first blade in the field.
    pub first: u32,
    /// Its blades, as the GPU holds them ([`FieldBlade::quantized`]).
    pub blades: Vec<FieldBlade>,
    /// The lowest corner of a box that holds every joint of every blade, bent by any
    /// wind.
    pub min: Vec3,
    /// The highest corner of that box.
    pub max: Vec3,
}

impl FieldSpec {
    /// Checks every value; the error names the first bad one and its limit.
    pub fn validate(&self) -> Result<(), ModelError> {
        let positive = |field: &str, v: f32| positive_finite(field, f64::from(v));
        positive("half_extents.x", self.half_extents.x)?;
        positive("half_extents.y", self.half_extents.y)?;
        positive("chunk_size", self.chunk_size)?;
        if !(self.density.is_finite() && self.density >= 0.0) {
            return Err(ModelError::new(
                "density",
                self.density,
                "must be finite and >= 0",
            ));
        }
        check_segments(self.segments)?;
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
        let blades = u64::from(self.blades_per_chunk()) * cells;
        if blades > MAX_FIELD_BLADES {
            return Err(ModelError::new(
                "density",
                self.density,
                format!("gives {blades} blades: at most {MAX_FIELD_BLADES}"),
            ));
        }
        Ok(())
    }

    /// Chunks along X and Z (the last of each row and column may be cut short).
    pub fn grid(&self) -> (u32, u32) {
        let cells = |half: f32| (2.0 * half / self.chunk_size).ceil().clamp(1.0, 65_536.0) as u32;
        (cells(self.half_extents.x), cells(self.half_extents.y))
    }

    /// Blades in a whole chunk: the density times its area, rounded.
    pub fn blades_per_chunk(&self) -> u32 {
        let n = f64::from(self.density) * f64::from(self.chunk_size).powi(2);
        n.round().clamp(0.0, f64::from(u32::MAX)) as u32
    }

    /// Every chunk of the field centred at `centre`, in grid order (X fastest), with its
    /// blades. A spec that does not [`validate`](Self::validate) gives no chunk.
    pub fn chunks(&self, centre: Vec3, ground: &Ground) -> Vec<FieldChunk> {
        self.chunks_with(centre, ground, &|_| 1.0)
    }

    /// [`chunks`](Self::chunks), the density scaled at each ground position (relative to
    /// the centre) by `density`, clamped to [0, 1] (NaN counts as 0): a blade is kept
    /// where its own draw in [0, 1) falls below the scale. Every blade is drawn whatever
    /// the scale, so painting the scale down somewhere removes blades there and moves no
    /// other.
    pub fn chunks_with(
        &self,
        centre: Vec3,
        ground: &Ground,
        density: &dyn Fn(Vec2) -> f32,
    ) -> Vec<FieldChunk> {
        if self.validate().is_err() {
            return Vec::new();
        }
        let (cx, cz) = self.grid();
        let mut first = 0u32;
        let mut chunks = Vec::with_capacity(cx as usize * cz as usize);
        for z in 0..cz {
            for x in 0..cx {
                let chunk = self.chunk_with((x, z), first, centre, ground, density);
                first += chunk.blades.len() as u32;
                chunks.push(chunk);
            }
        }
        chunks
    }

    /// The chunk at `cell`, its first blade numbered `first`.
    pub fn chunk(&self, cell: (u32, u32), first: u32, centre: Vec3, ground: &Ground) -> FieldChunk {
        self.chunk_with(cell, first, centre, ground, &|_| 1.0)
    }

    /// The chunk at `cell`, its density scaled as in [`chunks_with`](Self::chunks_with).
    pub fn chunk_with(
        &self,
        cell: (u32, u32),
        first: u32,
        centre: Vec3,
        ground: &Ground,
        density: &dyn Fn(Vec2) -> f32,
    ) -> FieldChunk {
        let lo = -self.half_extents + Vec2::new(cell.0 as f32, cell.1 as f32) * self.chunk_size;
        let hi = (lo + Vec2::splat(self.chunk_size)).min(self.half_extents);
        let size = (hi - lo).max(Vec2::ZERO);
        // A cut chunk holds blades in proportion to its area.
        let share = (size.x * size.y) / (self.chunk_size * self.chunk_size);
        let count = (f64::from(self.blades_per_chunk()) * f64::from(share)).round() as u32;
        let mut rng = ChunkRng::new(self.seed, cell);
        let step = (self.chunk_size / 64.0).max(1e-3);
        let mut min = Vec3::splat(f32::INFINITY);
        let mut max = Vec3::splat(f32::NEG_INFINITY);
        let mut tallest = 0.0f32;
        let blades: Vec<FieldBlade> = (0..count)
            .filter_map(|_| {
                let p = lo + size * Vec2::new(rng.unit(), rng.unit());
                let keep = rng.unit();
                let yaw = rng.unit() * core::f32::consts::TAU;
                let height = rng.pick(&self.height);
                let width = rng.pick(&self.width);
                let stiffness = rng.pick(&self.stiffness);
                let exponent = rng.pick(&self.exponent);
                let shade = rng.pick(&self.shade);
                // `keep` < 1, so a scale of 1 or more keeps every blade; NaN keeps none.
                let scale = density(p);
                if scale.is_nan() || keep >= scale {
                    return None;
                }
                let (y, normal) = ground.at(p, step);
                let blade = FieldBlade {
                    root: centre + Vec3::new(p.x, y, p.y),
                    up: if self.follow_normal { normal } else { Vec3::Y },
                    yaw,
                    height,
                    width,
                    stiffness,
                    exponent,
                    shade,
                }
                .quantized();
                min = min.min(blade.root);
                max = max.max(blade.root);
                tallest = tallest.max(blade.height);
                Some(blade)
            })
            .collect();
        // Every joint lies within H of its root, whatever the wind.
        let (min, max) = if blades.is_empty() {
            let c = centre + Vec3::new((lo.x + hi.x) * 0.5, 0.0, (lo.y + hi.y) * 0.5);
            (c, c)
        } else {
            (min - Vec3::splat(tallest), max + Vec3::splat(tallest))
        };
        FieldChunk {
            cell,
            first,
            blades,
            min,
            max,
        }
    }
}

/// Values on a regular grid laid over a field's rectangle, such as an image's pixels (a
/// heightmap, a density map): column 0 at −X, row 0 at −Z, each value at its cell's
/// centre, read bilinearly between centres and held at the edges.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    width: u32,
    height: u32,
    values: Vec<f32>,
}

impl Grid {
    /// A grid of `width` × `height` values, row by row. Non-finite values read as 0.
    ///
    /// # Errors
    /// When a side is 0 or `values` does not hold `width × height` values.
    pub fn new(width: u32, height: u32, mut values: Vec<f32>) -> Result<Self, ModelError> {
        if width == 0 || height == 0 {
            return Err(ModelError::new(
                "grid size",
                format_args!("{width}x{height}"),
                "must be at least 1x1",
            ));
        }
        let want = u64::from(width) * u64::from(height);
        if values.len() as u64 != want {
            return Err(ModelError::new(
                "grid values",
                values.len(),
                format!("must be width x height = {want}"),
            ));
        }
        for v in &mut values {
            if !v.is_finite() {
                *v = 0.0;
            }
        }
        Ok(Self {
            width,
            height,
            values,
        })
    }

    /// Width and height.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The value at `uv` ((0, 0) the −X −Z corner, (1, 1) the +X +Z one), bilinear
    /// between cell centres, held at the edges; a non-finite `uv` reads the first value.
    pub fn sample(&self, uv: Vec2) -> f32 {
        let uv = if uv.is_finite() { uv } else { Vec2::ZERO };
        let size = Vec2::new(self.width as f32, self.height as f32);
        let at = (uv * size - 0.5).clamp(Vec2::ZERO, size - 1.0);
        let (x0, z0) = (at.x.floor() as u32, at.y.floor() as u32);
        let (x1, z1) = ((x0 + 1).min(self.width - 1), (z0 + 1).min(self.height - 1));
        let (fx, fz) = (at.x - x0 as f32, at.y - z0 as f32);
        let v = |x: u32, z: u32| self.values[(z * self.width + x) as usize];
        let near = v(x0, z0) + (v(x1, z0) - v(x0, z0)) * fx;
        let far = v(x0, z1) + (v(x1, z1) - v(x0, z1)) * fx;
        near + (far - near) * fz
    }

    /// The value at ground position `p`, relative to the centre of a rectangle of
    /// `half_extents` that the grid covers.
    pub fn at(&self, half_extents: Vec2, p: Vec2) -> f32 {
        self.sample((p + half_extents) / (2.0 * half_extents))
    }
}

/// A chunk's own generator (xorshift64*), seeded from the field's seed and the chunk's
/// cell, so each chunk's blades are the same whatever else is built.
struct ChunkRng(u64);

impl ChunkRng {
    fn new(seed: u64, cell: (u32, u32)) -> Self {
        let mut s = seed ^ (u64::from(cell.0) << 32 | u64::from(cell.1));
        // splitmix64, so neighbouring cells start far apart.
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        s = (s ^ (s >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        s = (s ^ (s >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        Self((s ^ (s >> 31)) | 1)
    }

    /// A number in [0, 1).
    fn unit(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 40) as f32 / (1u64 << 24) as f32
    }

    fn pick(&mut self, r: &Range<f32>) -> f32 {
        r.start + (r.end - r.start) * self.unit()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blade::{BladeShape, Influence};

    #[test]
    fn the_same_seed_gives_the_same_blades_chunk_by_chunk() {
        let spec = FieldSpec {
            half_extents: Vec2::new(9.0, 5.0),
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
        let again = spec.chunk(a[7].cell, a[7].first, Vec3::new(1.0, 2.0, 3.0), &ground);
        assert_eq!(again, a[7]);
        // Indices run on from chunk to chunk; counts follow the density and area.
        let mut next = 0;
        for c in &a {
            assert_eq!(c.first, next);
            next += c.blades.len() as u32;
        }
        let want = 18.0 * 10.0 * 20.0;
        assert!(
            (f64::from(next) - want).abs() <= 0.01 * want,
            "{next} blades"
        );
        let other = FieldSpec {
            seed: 2,
            ..spec.clone()
        }
        .chunks(Vec3::ZERO, &ground);
        assert_ne!(other[0].blades, a[0].blades);
        // Blades stand on the ground, along its normal, inside the rectangle.
        for blade in a.iter().flat_map(|c| &c.blades) {
            let p = Vec2::new(blade.root.x - 1.0, blade.root.z - 3.0);
            assert!(p.abs().cmple(spec.half_extents).all(), "{p}");
            assert!((blade.root.y - 2.0 - hills(p)).abs() < 1e-5);
            assert!(blade.up.y > 0.9 && blade.up.is_normalized());
            assert!(spec.height.contains(&blade.height) || blade.height == spec.height.end);
        }
    }

    #[test]
    fn a_chunks_box_holds_its_blades_under_any_wind() {
        let spec = FieldSpec {
            half_extents: Vec2::splat(3.0),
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
            half_extents: Vec2::new(6.0, 4.0),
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
        // Indices still run on from chunk to chunk.
        let mut next = 0;
        for c in &masked {
            assert_eq!(c.first, next);
            next += c.blades.len() as u32;
        }
    }

    #[test]
    fn a_grid_reads_bilinearly_between_cell_centres_and_holds_at_edges() {
        // 2 x 2: 0 1 / 2 3 (row 0 at -Z).
        let g = Grid::new(2, 2, vec![0.0, 1.0, 2.0, f32::NAN]).expect("a 2x2 grid");
        assert_eq!(g.sample(Vec2::new(0.25, 0.25)), 0.0);
        assert_eq!(g.sample(Vec2::new(0.75, 0.25)), 1.0);
        assert_eq!(g.sample(Vec2::new(0.25, 0.75)), 2.0);
        // The NaN reads as 0.
        assert_eq!(g.sample(Vec2::new(0.75, 0.75)), 0.0);
        assert_eq!(g.sample(Vec2::new(0.5, 0.25)), 0.5);
        assert_eq!(g.sample(Vec2::new(0.25, 0.5)), 1.0);
        // Held at the edges, and past them.
        assert_eq!(g.sample(Vec2::new(0.0, 0.0)), 0.0);
        assert_eq!(g.sample(Vec2::new(-3.0, 0.25)), 0.0);
        assert_eq!(g.sample(Vec2::new(7.0, 0.25)), 1.0);
        assert_eq!(g.sample(Vec2::NAN), 0.0);
        // Over a rectangle: the -X -Z corner cell is at (-h + h/2).
        let h = Vec2::new(4.0, 2.0);
        assert_eq!(g.at(h, Vec2::new(-2.0, -1.0)), 0.0);
        assert_eq!(g.at(h, Vec2::new(2.0, -1.0)), 1.0);
        assert!(Grid::new(0, 3, vec![]).is_err());
        let e = Grid::new(2, 2, vec![0.0; 3]).expect_err("3 values for 2x2");
        assert_eq!(e.field, "grid values");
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
