//! The ground a field stands on, and grids of values over its rectangle.

use glam::{Vec2, Vec3};

use crate::error::ModelError;
use crate::scatter::GroundTriangles;

/// The ground a field stands on.
pub enum Ground<'a> {
    /// The plane through the field's center.
    Flat,
    /// Heights above the field's center at ground positions (X, Z) relative to it.
    Heights(&'a dyn Fn(Vec2) -> f32),
    /// Triangles: where none is under a point, no blade stands there.
    Mesh(&'a GroundTriangles),
}

impl Ground<'_> {
    /// The height and unit normal at `p` (relative to the field's center), `None` where
    /// there is no ground; a height function's normal from central differences over
    /// `step`, a mesh's its triangle's.
    pub(crate) fn at(&self, p: Vec2, step: f32) -> Option<(f32, Vec3)> {
        Some(match self {
            Ground::Flat => (0.0, Vec3::Y),
            Ground::Mesh(mesh) => return mesh.at(p),
            Ground::Heights(h) => {
                let y = h(p);
                let dx = h(p + Vec2::X * step) - h(p - Vec2::X * step);
                let dz = h(p + Vec2::Y * step) - h(p - Vec2::Y * step);
                let normal = Vec3::new(-dx, 2.0 * step, -dz).normalize_or(Vec3::Y);
                let y = if y.is_finite() { y } else { 0.0 };
                (y, if normal.y > 0.0 { normal } else { Vec3::Y })
            }
        })
    }
}

/// Values on a regular grid laid over a field's rectangle, such as an image's pixels (a
/// heightmap, a density map): column 0 at −X, row 0 at −Z, each value at its cell's
/// center, read bilinearly between centers and held at the edges.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    width: u32,
    height: u32,
    values: Vec<f32>,
}

/// The largest magnitude a [`Grid`] holds.
pub const GRID_LIMIT: f32 = 1e30;

impl Grid {
    /// A grid of `width` × `height` values, row by row. Non-finite values read as 0, and
    /// values beyond ±[`GRID_LIMIT`] are held there, so that no interpolation between
    /// two of them overflows to a NaN (which the CPU and a GPU would each read their
    /// own way).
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
            *v = if v.is_finite() {
                v.clamp(-GRID_LIMIT, GRID_LIMIT)
            } else {
                0.0
            };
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
    /// between cell centers, held at the edges; a non-finite `uv` reads the first value.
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

    /// The lowest and highest value [`at`](Self::at) gives over the ground between `lo`
    /// and `hi` (relative to the center of a rectangle of `half_size`): the range of
    /// the values it reads between there.
    pub fn range_over(&self, half_size: Vec2, lo: Vec2, hi: Vec2) -> (f32, f32) {
        let size = Vec2::new(self.width as f32, self.height as f32);
        let index = |p: Vec2| {
            let uv = (p + half_size) / (2.0 * half_size);
            let at = (uv * size - 0.5).clamp(Vec2::ZERO, size - 1.0);
            if at.is_finite() {
                at.floor()
            } else {
                Vec2::ZERO
            }
        };
        let (a, b) = (index(lo.min(hi)), index(lo.max(hi)));
        let (x0, z0) = (a.x as u32, a.y as u32);
        let (x1, z1) = (
            (b.x as u32 + 1).min(self.width - 1),
            (b.y as u32 + 1).min(self.height - 1),
        );
        let mut range = (f32::INFINITY, f32::NEG_INFINITY);
        for z in z0..=z1 {
            for x in x0..=x1 {
                let v = self.values[(z * self.width + x) as usize];
                range = (range.0.min(v), range.1.max(v));
            }
        }
        range
    }

    /// Every value, row by row.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The grid with every value times `k` (a non-finite product reads as 0).
    pub fn scaled(&self, k: f32) -> Self {
        let values = self
            .values
            .iter()
            .map(|v| v * k)
            .map(|v| if v.is_finite() { v } else { 0.0 })
            .collect();
        Self { values, ..*self }
    }

    /// `f` sampled at the centers of a `width` × `height` grid over a rectangle of
    /// `half_size` (a side of 0 counts as 1).
    pub fn sampled(half_size: Vec2, width: u32, height: u32, f: &dyn Fn(Vec2) -> f32) -> Self {
        let (width, height) = (width.max(1), height.max(1));
        let cell = 2.0 * half_size / Vec2::new(width as f32, height as f32);
        let mut values = Vec::with_capacity(width as usize * height as usize);
        for z in 0..height {
            for x in 0..width {
                let p = -half_size + (Vec2::new(x as f32, z as f32) + 0.5) * cell;
                let v = f(p);
                values.push(if v.is_finite() { v } else { 0.0 });
            }
        }
        Self {
            width,
            height,
            values,
        }
    }

    /// The value at ground position `p`, relative to the center of a rectangle of
    /// `half_size` that the grid covers.
    pub fn at(&self, half_size: Vec2, p: Vec2) -> f32 {
        self.sample((p + half_size) / (2.0 * half_size))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grid_reads_bilinearly_between_cell_centers_and_holds_at_edges() {
        // 2 x 2: 0 1 / 2 3 (row 0 at -Z).
        let g = Grid::new(2, 2, vec![0.0, 1.0, 2.0, f32::NAN]).expect("a 2x2 grid");
        assert_eq!(g.sample(Vec2::new(0.25, 0.25)), 0.0);
        assert_eq!(g.sample(Vec2::new(0.75, 0.25)), 1.0);
        assert_eq!(g.sample(Vec2::new(0.25, 0.75)), 2.0);
        // The NaN reads as 0.
        assert_eq!(g.sample(Vec2::new(0.75, 0.75)), 0.0);
        // The largest values are held, so reading between them gives no NaN.
        let wide = Grid::new(2, 1, vec![-f32::MAX, f32::MAX]).expect("a 2x1 grid");
        for x in [0.0, 0.3, 0.5, 0.6, 0.75, 1.0] {
            let v = wide.sample(Vec2::new(x, 0.5));
            assert!(v.is_finite() && v.abs() <= GRID_LIMIT, "{x}: {v}");
        }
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
        // The range over a part holds every value read there.
        let g = Grid::sampled(h, 8, 4, &|p| p.x * 0.5 + p.y);
        let (lo, hi) = (Vec2::new(-1.3, -0.2), Vec2::new(0.4, 1.7));
        let (min, max) = g.range_over(h, lo, hi);
        for i in 0..=20 {
            for k in 0..=20 {
                let p = lo + (hi - lo) * Vec2::new(i as f32, k as f32) / 20.0;
                let v = g.at(h, p);
                assert!(v >= min && v <= max, "{v} at {p} outside {min}..{max}");
            }
        }
        assert_eq!(g.scaled(2.0).values()[5], 2.0 * g.values()[5]);
    }
}
