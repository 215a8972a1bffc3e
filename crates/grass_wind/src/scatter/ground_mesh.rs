//! [`GroundTriangles`]: ground made of triangles (a mesh's), baked once into a lookup grid
//! that the CPU and the GPU both read, triangle for triangle.

use glam::{Vec2, Vec3, Vec3Swizzles};

use crate::error::ModelError;

/// The most triangles a [`GroundTriangles`] takes.
pub const MAX_GROUND_TRIANGLES: usize = 1 << 19;

/// The most cells along a side of a [`GroundTriangles`]'s lookup grid.
pub const MAX_GROUND_MESH_CELLS: u32 = 1024;

/// The most triangles one cell of a [`GroundTriangles`]'s lookup grid may list (each blade in
/// the cell tries them all, on the GPU too).
pub const MAX_CELL_TRIANGLES: usize = 1024;

/// The most entries a [`GroundTriangles`]'s lookup grid holds in all (its triangles listed
/// once for each cell their box overlaps).
pub const MAX_GROUND_MESH_ENTRIES: usize = 1 << 22;

/// How far outside a triangle, in its barycentric coordinates, a point still stands on
/// it, so that a point on an edge shared by two triangles is on both, whichever way the
/// last bit of either side's arithmetic rounds.
pub const EDGE_SLACK: f32 = 1e-5;

/// How much higher than the triangles before it in its cell's list a triangle under a
/// point must be to stand the point on it: two triangles that meet at an edge give a
/// point on it the same height but for the last bits, and the first in the list keeps
/// it, on the CPU and the GPU alike.
pub const STACK_GAP: f32 = 1e-4;

/// Floats a triangle takes in [`GroundTriangles::gpu_floats`]: its first corner `a`, its
/// edges `b - a` and `c - a`, its upward unit normal and the inverse of its area's
/// determinant on the ground.
pub const TRIANGLE_FLOATS: usize = 13;

/// Ground made of triangles, relative to a field's center (X, Z on the ground, Y up): a
/// point stands on the highest triangle under it that is not upright (seen from above it
/// covers some ground), at the height of that triangle's plane, along its upward normal;
/// of triangles within [`STACK_GAP`] of each other there, on the first in the list.
/// Ground no triangle covers has no height ([`at`](Self::at) gives `None`), so no blade
/// stands there.
///
/// Triangles are found through a grid over the mesh's ground box, each cell listing the
/// triangles whose box overlaps it. Both the CPU ([`at`](Self::at)) and the field's
/// shader read exactly the numbers [`gpu_floats`](Self::gpu_floats) gives, with the same
/// arithmetic, so both put a blade at the same place.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundTriangles {
    /// Each triangle's [`TRIANGLE_FLOATS`] numbers.
    triangles: Vec<f32>,
    /// Per cell, row by row (−Z first), where its list starts in `list` and how long it is.
    cells: Vec<(u32, u32)>,
    /// Triangle numbers, cell by cell.
    list: Vec<u32>,
    /// The grid's lowest corner on the ground.
    lo: Vec2,
    /// Cells along X and Z.
    size: (u32, u32),
    /// 1 / the side of a cell.
    inv_cell: f32,
    /// The lowest and highest corner of any triangle.
    y_range: (f32, f32),
}

impl GroundTriangles {
    /// The ground of `triangles` (corners relative to the field's center). Upright
    /// triangles (no area seen from above) are left out.
    ///
    /// # Errors
    /// When there is no triangle that covers ground, when a corner is not finite, when
    /// there are more than [`MAX_GROUND_TRIANGLES`], or when the lookup grid would list
    /// more than [`MAX_CELL_TRIANGLES`] in a cell or [`MAX_GROUND_MESH_ENTRIES`] in all.
    pub fn new(triangles: &[[Vec3; 3]]) -> Result<Self, ModelError> {
        if triangles.len() > MAX_GROUND_TRIANGLES {
            return Err(ModelError::new(
                "ground mesh triangles",
                triangles.len(),
                format!("must be at most {MAX_GROUND_TRIANGLES}"),
            ));
        }
        let mut floats = Vec::new();
        let mut boxes = Vec::new();
        let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
        let mut y_range = (f32::INFINITY, f32::NEG_INFINITY);
        for (n, t) in triangles.iter().enumerate() {
            if let Some(bad) = t.iter().find(|c| !c.is_finite()) {
                return Err(ModelError::new(
                    format!("ground mesh triangle {n}"),
                    bad,
                    "must have finite corners",
                ));
            }
            let [a, b, c] = *t;
            let (e1, e2) = (b - a, c - a);
            let det = e1.x * e2.z - e2.x * e1.z;
            let normal = e1.cross(e2);
            let normal = if normal.y < 0.0 { -normal } else { normal };
            let normal = normal.normalize_or_zero();
            if !det.is_finite()
                || det.abs() <= f32::EPSILON * e1.length() * e2.length()
                || normal.y <= 0.0
                || !normal.is_finite()
            {
                continue;
            }
            floats.extend_from_slice(&[a.x, a.y, a.z, e1.x, e1.y, e1.z, e2.x, e2.y, e2.z]);
            floats.extend_from_slice(&[normal.x, normal.y, normal.z, 1.0 / det]);
            let tlo = a.xz().min(b.xz()).min(c.xz());
            let thi = a.xz().max(b.xz()).max(c.xz());
            boxes.push((tlo, thi));
            lo = lo.min(tlo);
            hi = hi.max(thi);
            for y in [a.y, b.y, c.y] {
                y_range = (y_range.0.min(y), y_range.1.max(y));
            }
        }
        if boxes.is_empty() {
            return Err(ModelError::new(
                "ground mesh triangles",
                0,
                "must hold at least one triangle that covers ground (not upright)",
            ));
        }
        // About two cells a triangle, square, at most MAX_GROUND_MESH_CELLS a side.
        let extent = (hi - lo).max(Vec2::splat(1e-6));
        let cell = ((extent.x * extent.y) / (2.0 * boxes.len() as f32))
            .sqrt()
            .max(extent.x.max(extent.y) / MAX_GROUND_MESH_CELLS as f32);
        let side = |e: f32| ((e / cell).ceil() as u32).clamp(1, MAX_GROUND_MESH_CELLS);
        let size = (side(extent.x), side(extent.y));
        let inv_cell = 1.0 / cell;
        let index = |p: Vec2| {
            let at = ((p - lo) * inv_cell).floor();
            (
                (at.x.max(0.0) as u32).min(size.0 - 1),
                (at.y.max(0.0) as u32).min(size.1 - 1),
            )
        };
        let mut counts = vec![0u32; (size.0 * size.1) as usize];
        let mut entries = 0usize;
        for &(tlo, thi) in &boxes {
            let ((x0, z0), (x1, z1)) = (index(tlo), index(thi));
            entries += ((x1 - x0 + 1) * (z1 - z0 + 1)) as usize;
            if entries > MAX_GROUND_MESH_ENTRIES {
                return Err(ModelError::new(
                    "ground mesh lookup entries",
                    entries,
                    format!(
                        "must be at most {MAX_GROUND_MESH_ENTRIES} (triangles far larger than the mesh's others)"
                    ),
                ));
            }
            for z in z0..=z1 {
                for x in x0..=x1 {
                    counts[(z * size.0 + x) as usize] += 1;
                }
            }
        }
        if let Some(most) = counts.iter().copied().max()
            && most as usize > MAX_CELL_TRIANGLES
        {
            return Err(ModelError::new(
                "ground mesh triangles in one lookup cell",
                most,
                format!(
                    "must be at most {MAX_CELL_TRIANGLES} (many triangles over one small spot)"
                ),
            ));
        }
        let mut cells = Vec::with_capacity(counts.len());
        let mut start = 0u32;
        for &n in &counts {
            cells.push((start, 0));
            start += n;
        }
        let mut list = vec![0u32; entries];
        for (t, &(tlo, thi)) in boxes.iter().enumerate() {
            let ((x0, z0), (x1, z1)) = (index(tlo), index(thi));
            for z in z0..=z1 {
                for x in x0..=x1 {
                    let cell = &mut cells[(z * size.0 + x) as usize];
                    list[(cell.0 + cell.1) as usize] = t as u32;
                    cell.1 += 1;
                }
            }
        }
        Ok(Self {
            triangles: floats,
            cells,
            list,
            lo,
            size,
            inv_cell,
            y_range,
        })
    }

    /// The height and upward unit normal of the ground at `p` (relative to the field's
    /// center): of the highest triangle under `p` (the first of those within
    /// [`STACK_GAP`]); `None` where no triangle is.
    pub fn at(&self, p: Vec2) -> Option<(f32, Vec3)> {
        let at = ((p - self.lo) * self.inv_cell).floor();
        if !(at.x >= 0.0 && at.y >= 0.0 && at.x < self.size.0 as f32 && at.y < self.size.1 as f32) {
            return None;
        }
        let (start, count) = self.cells[(at.y as u32 * self.size.0 + at.x as u32) as usize];
        let mut best: Option<(f32, Vec3)> = None;
        for &t in &self.list[start as usize..(start + count) as usize] {
            let f = &self.triangles[t as usize * TRIANGLE_FLOATS..][..TRIANGLE_FLOATS];
            if let Some(y) = height_on(f, p)
                && best.is_none_or(|(b, _)| y > b + STACK_GAP)
            {
                best = Some((y, Vec3::new(f[9], f[10], f[11])));
            }
        }
        best
    }

    /// The lowest and highest height [`at`](Self::at) may give between `lo` and `hi`:
    /// of every triangle listed in the cells over that part (held to 0 where none is).
    pub fn range_over(&self, lo: Vec2, hi: Vec2) -> (f32, f32) {
        let index = |p: Vec2| {
            let at = ((p - self.lo) * self.inv_cell).floor();
            let at = if at.is_finite() { at } else { Vec2::ZERO };
            (
                (at.x.max(0.0) as u32).min(self.size.0 - 1),
                (at.y.max(0.0) as u32).min(self.size.1 - 1),
            )
        };
        let ((x0, z0), (x1, z1)) = (index(lo.min(hi)), index(lo.max(hi)));
        let mut range = (f32::INFINITY, f32::NEG_INFINITY);
        for z in z0..=z1 {
            for x in x0..=x1 {
                let (start, count) = self.cells[(z * self.size.0 + x) as usize];
                for &t in &self.list[start as usize..(start + count) as usize] {
                    let f = &self.triangles[t as usize * TRIANGLE_FLOATS..];
                    for y in [f[1], f[1] + f[4], f[1] + f[7]] {
                        range = (range.0.min(y), range.1.max(y));
                    }
                }
            }
        }
        if range.0 > range.1 { (0.0, 0.0) } else { range }
    }

    /// The lowest and highest corner of any of its triangles.
    pub fn y_range(&self) -> (f32, f32) {
        self.y_range
    }

    /// How many triangles it kept.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len() / TRIANGLE_FLOATS
    }

    /// The lookup grid's cells along X and Z.
    pub fn grid_size(&self) -> (u32, u32) {
        self.size
    }

    /// The grid's lowest corner on the ground.
    pub fn grid_origin(&self) -> Vec2 {
        self.lo
    }

    /// 1 / the side of a lookup cell.
    pub fn inv_cell(&self) -> f32 {
        self.inv_cell
    }

    /// The floats [`gpu_floats`](Self::gpu_floats) gives.
    pub fn gpu_len(&self) -> usize {
        2 * self.cells.len() + self.list.len() + self.triangles.len()
    }

    /// Where the triangles start in [`gpu_floats`](Self::gpu_floats).
    pub fn gpu_triangle_start(&self) -> usize {
        2 * self.cells.len() + self.list.len()
    }

    /// The ground as the shader reads it, from its offset: per cell (row by row) the
    /// start of its list and its length, then the lists (triangle numbers), then the
    /// triangles' [`TRIANGLE_FLOATS`] numbers each. Whole numbers are stored as floats
    /// (exact: there are fewer than 2²⁴).
    pub fn gpu_floats(&self) -> Vec<f32> {
        let mut out = Vec::with_capacity(self.gpu_len());
        for &(start, count) in &self.cells {
            out.extend([start as f32, count as f32]);
        }
        out.extend(self.list.iter().map(|&t| t as f32));
        out.extend_from_slice(&self.triangles);
        out
    }
}

/// The height of triangle `f` (its [`TRIANGLE_FLOATS`] numbers) at ground point `p`, if
/// `p` is on it: as the shader computes it.
fn height_on(f: &[f32], p: Vec2) -> Option<f32> {
    let (dx, dz) = (p.x - f[0], p.y - f[2]);
    let u = (dx * f[8] - f[6] * dz) * f[12];
    let v = (f[3] * dz - dx * f[5]) * f[12];
    (u >= -EDGE_SLACK && v >= -EDGE_SLACK && u + v <= 1.0 + EDGE_SLACK)
        .then(|| f[1] + u * f[4] + v * f[7])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4 × 4 m square of two triangles, raised along X (y = 0.5 x), centered on the
    /// origin.
    fn slope() -> Vec<[Vec3; 3]> {
        let h = |x: f32, z: f32| Vec3::new(x, 0.5 * x, z);
        vec![
            [h(-2.0, -2.0), h(-2.0, 2.0), h(2.0, -2.0)],
            [h(2.0, -2.0), h(-2.0, 2.0), h(2.0, 2.0)],
        ]
    }

    #[test]
    fn a_point_stands_on_the_plane_of_the_triangle_under_it() {
        let g = GroundTriangles::new(&slope()).expect("two triangles");
        assert_eq!(g.triangle_count(), 2);
        for p in [
            Vec2::new(0.3, -1.1),
            Vec2::new(-1.9, 1.9),
            Vec2::new(1.5, 0.2),
        ] {
            let (y, n) = g.at(p).expect("on the square");
            assert!((y - 0.5 * p.x).abs() < 1e-6, "{p}: {y}");
            // The plane y = x / 2: its upward normal is (-1/2, 1, 0) normalised.
            let want = Vec3::new(-0.5, 1.0, 0.0).normalize();
            assert!((n - want).length() < 1e-6, "{n}");
        }
        // Off the mesh: no ground.
        assert_eq!(g.at(Vec2::new(2.5, 0.0)), None);
        assert_eq!(g.at(Vec2::new(0.0, -2.01)), None);
        assert_eq!(g.at(Vec2::NAN), None);
        // The whole range, and part of it.
        assert_eq!(g.y_range(), (-1.0, 1.0));
        let (lo, hi) = g.range_over(Vec2::new(-1.0, -1.0), Vec2::new(1.0, 1.0));
        assert!(lo <= -0.5 && hi >= 0.5, "{lo}..{hi}");
    }

    #[test]
    fn the_highest_triangle_under_a_point_wins_and_upright_ones_are_left_out() {
        let mut t = slope();
        // A shelf at y = 3 over x in [0, 1], wound the other way (facing down).
        t.push([
            Vec3::new(0.0, 3.0, 0.0),
            Vec3::new(1.0, 3.0, 0.0),
            Vec3::new(0.0, 3.0, 1.0),
        ]);
        // A wall: no area seen from above.
        t.push([
            Vec3::ZERO,
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 5.0, 0.0),
        ]);
        let g = GroundTriangles::new(&t).expect("a shelf and a wall");
        assert_eq!(g.triangle_count(), 3);
        let (y, n) = g.at(Vec2::new(0.2, 0.2)).expect("under the shelf");
        assert_eq!((y, n), (3.0, Vec3::Y));
        assert!((g.at(Vec2::new(0.2, -0.2)).expect("beside it").0 - 0.1).abs() < 1e-6);
    }

    #[test]
    fn bad_meshes_are_refused_with_the_value_and_the_limit() {
        let e = GroundTriangles::new(&[]).expect_err("no triangle");
        assert!(e.limit.contains("at least one"), "{e}");
        let wall = [[Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0)]];
        assert!(GroundTriangles::new(&wall).is_err());
        let mut nan = slope();
        nan[1][2].y = f32::NAN;
        let e = GroundTriangles::new(&nan).expect_err("a NaN corner");
        assert_eq!(e.field, "ground mesh triangle 1");
        // Many triangles over one spot.
        let fan: Vec<[Vec3; 3]> = (0..MAX_CELL_TRIANGLES + 1)
            .map(|k| {
                let a = k as f32 * 1e-3;
                [
                    Vec3::ZERO,
                    Vec3::new(a.cos(), 0.0, a.sin()),
                    Vec3::new(-a.sin(), 0.0, a.cos()),
                ]
            })
            .collect();
        let e = GroundTriangles::new(&fan).expect_err("a fan of 1025 over one point");
        assert_eq!(e.field, "ground mesh triangles in one lookup cell");
    }

    #[test]
    fn the_gpu_floats_hold_the_cells_lists_and_triangles() {
        let g = GroundTriangles::new(&slope()).expect("two triangles");
        let f = g.gpu_floats();
        assert_eq!(f.len(), g.gpu_len());
        let (nx, nz) = g.grid_size();
        let cells = (nx * nz) as usize;
        let listed: f32 = (0..cells).map(|c| f[2 * c + 1]).sum();
        assert_eq!(g.gpu_triangle_start(), 2 * cells + listed as usize);
        let tris = &f[g.gpu_triangle_start()..];
        assert_eq!(tris.len(), 2 * TRIANGLE_FLOATS);
        // The first triangle's corner and 1 / its determinant.
        assert_eq!(&tris[..3], &[-2.0, -1.0, -2.0]);
        assert_eq!(tris[12], 1.0 / (0.0 * 0.0 - 4.0 * 4.0));
    }
}
