//! [`FieldLayout`]: what a built field's blades are made from.

use std::sync::Arc;

use bevy::prelude::*;
use grass_wind::gpu::FieldBlade;
use grass_wind::scatter::{BladeId, EditMask, FieldChunk, FieldSpec, Grid, Ground, GroundMesh};

use crate::field::material::FieldMaterial;

/// A built field: what its blades are made from (its spec, center and ground), for
/// gameplay's questions ([`GrassFields`](crate::field::GrassFields)) and for the chunks that
/// draw it. No blade is stored: each is made from the seed when asked for, as the GPU
/// makes it.
#[derive(Component, Clone, Debug, PartialEq)]
pub struct FieldLayout {
    /// The spec the field was built from.
    pub spec: FieldSpec,
    /// Where the field's center is (its entity's translation when built).
    pub center: Vec3,
    /// The ground's heights above the center, from the heightmap or the height function
    /// (sampled, [`HEIGHT_FN_SPACING`]); `None` for flat ground.
    pub heights: Option<Arc<Grid>>,
    /// The ground's triangles, from the field's [`MeshGround`](crate::field::MeshGround),
    /// relative to the center; used instead of `heights` when set.
    pub mesh: Option<Arc<GroundMesh>>,
    /// The density scale from the density map, if any.
    pub density: Option<Arc<Grid>>,
    /// The field's lasting edits ([`GrassFieldEdits`](crate::field::GrassFieldEdits)),
    /// if it has any: the blades they clear or mow, the GPU's as the CPU's.
    pub edits: Option<Arc<EditMask>>,
    /// The material every chunk of the field is drawn with.
    pub material: Handle<FieldMaterial>,
    /// The GPU memory the field takes, in bytes: its ground (heights and density),
    /// whatever its size and number of blades.
    pub gpu_bytes: usize,
    /// Whether the spec is valid (else the field has no blade).
    pub valid: bool,
}

/// The spacing, in chunks, of the grid a height function is sampled on for the GPU (the
/// CPU reads the same grid): 1/32 of a chunk, at most [`MAX_GROUND_SAMPLES`] a side.
pub const HEIGHT_FN_SPACING: f32 = 1.0 / 32.0;

/// The most samples along a side of a height function's grid.
pub const MAX_GROUND_SAMPLES: u32 = 2048;

impl FieldLayout {
    /// Runs `f` with the field's ground and density scale.
    fn with_ground<R>(&self, f: impl FnOnce(&Ground, &dyn Fn(Vec2) -> f32) -> R) -> R {
        let half = self.spec.half_extents;
        let heights = self
            .heights
            .as_deref()
            .map(|g| move |p: Vec2| g.at(half, p));
        let ground = match (&self.mesh, &heights) {
            (Some(mesh), _) => Ground::Mesh(mesh),
            (None, Some(h)) => Ground::Heights(h),
            (None, None) => Ground::Flat,
        };
        let density = |p: Vec2| self.density.as_deref().map_or(1.0, |g| g.at(half, p));
        f(&ground, &density)
    }

    /// Blade `id`, as the GPU makes it; `None` where the field has no such blade.
    pub fn blade(&self, id: BladeId) -> Option<FieldBlade> {
        if !self.valid {
            return None;
        }
        self.with_ground(|ground, density| match &self.edits {
            Some(edits) => self
                .spec
                .blade_edited(id, self.center, ground, density, edits),
            None => self.spec.blade(id, self.center, ground, density),
        })
    }

    /// The chunk at `cell`, with its blades.
    pub fn chunk(&self, cell: (u32, u32)) -> FieldChunk {
        self.with_ground(|ground, density| {
            let mut chunk = match &self.edits {
                Some(edits) => self
                    .spec
                    .chunk_edited(cell, self.center, ground, density, edits),
                None => self.spec.chunk_with(cell, self.center, ground, density),
            };
            if !self.valid {
                chunk.blades.clear();
                chunk.indices.clear();
            }
            chunk
        })
    }

    /// Every blade of the field with its id, chunk by chunk: made one by one, so for a
    /// small field (a test, a tool), not a large one.
    pub fn blades(&self) -> Vec<(BladeId, FieldBlade)> {
        if !self.valid {
            return Vec::new();
        }
        let (cx, cz) = self.spec.grid();
        let mut out = Vec::new();
        for z in 0..cz {
            for x in 0..cx {
                let chunk = self.chunk((x, z));
                out.extend((0..chunk.blades.len()).map(|k| (chunk.id(k), chunk.blades[k])));
            }
        }
        out
    }

    /// The blade whose root is nearest `point` by ground distance (X, Z), from the blades
    /// near it alone ([`FieldSpec::nearest`]).
    pub fn nearest(&self, point: Vec3) -> Option<(BladeId, FieldBlade)> {
        if !self.valid {
            return None;
        }
        let p = Vec2::new(point.x - self.center.x, point.z - self.center.z);
        self.with_ground(|ground, density| match &self.edits {
            Some(edits) => self
                .spec
                .nearest_edited(p, self.center, ground, density, edits),
            None => self.spec.nearest(p, self.center, ground, density),
        })
    }

    /// A box that holds every blade the chunk at `cell` may have, bent by any wind.
    pub fn chunk_box(&self, cell: (u32, u32)) -> (Vec3, Vec3) {
        let (lo, hi) = self.spec.chunk_rect(cell);
        let range = match (&self.mesh, &self.heights) {
            (Some(mesh), _) => mesh.range_over(lo, hi),
            (None, Some(g)) => g.range_over(self.spec.half_extents, lo, hi),
            (None, None) => (0.0, 0.0),
        };
        self.spec.chunk_box(cell, self.center, range)
    }

    /// A chunk's number, its mesh tag: X + Z × columns.
    pub fn chunk_number(&self, cell: (u32, u32)) -> u32 {
        cell.0 + cell.1 * self.spec.grid().0
    }
}
