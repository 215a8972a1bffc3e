//! A field's blades under its lasting edits ([`EditMask`]), and a chunk's blades.

use glam::{Vec2, Vec3};

use super::{BladeId, EditMask, FieldChunk, FieldSpec, Ground, seed};
use crate::gpu::FieldBlade;

impl FieldSpec {
    /// [`blade`](Self::blade) under a field's lasting edits: `None` too where the mask
    /// clears it, and its height scaled by the share the mask keeps. An empty mask gives
    /// [`blade`](Self::blade)'s blades, bit for bit.
    pub fn blade_edited(
        &self,
        id: BladeId,
        center: Vec3,
        ground: &Ground,
        density: &dyn Fn(Vec2) -> f32,
        edits: &EditMask,
    ) -> Option<FieldBlade> {
        self.blade_of(id, center, ground, density, Some(edits))
    }

    /// [`chunk_with`](Self::chunk_with) under a field's lasting edits, as
    /// [`blade_edited`](Self::blade_edited) makes its blades.
    pub fn chunk_edited(
        &self,
        cell: (u32, u32),
        center: Vec3,
        ground: &Ground,
        density: &dyn Fn(Vec2) -> f32,
        edits: &EditMask,
    ) -> FieldChunk {
        self.chunk_from(cell, center, ground, density, Some(edits))
    }

    /// The chunk at `cell`, its blades made under `edits` if any.
    pub(crate) fn chunk_from(
        &self,
        cell: (u32, u32),
        center: Vec3,
        ground: &Ground,
        density: &dyn Fn(Vec2) -> f32,
        edits: Option<&EditMask>,
    ) -> FieldChunk {
        let chunk = seed::chunk_key(seed::field_key(self.seed), cell);
        let (cx, cz) = self.grid();
        let count = if cell.0 < cx && cell.1 < cz {
            self.blades_per_chunk()
        } else {
            0
        };
        let mut indices = Vec::new();
        let mut blades = Vec::new();
        for index in 0..count {
            let id = BladeId { cell, index };
            let key = seed::blade_key(chunk, index);
            if let Some(blade) = self.blade_from(key, id, center, ground, density, edits) {
                indices.push(index);
                blades.push(blade);
            }
        }
        let mut min = Vec3::splat(f32::INFINITY);
        let mut max = Vec3::splat(f32::NEG_INFINITY);
        let mut tallest = 0.0f32;
        for blade in &blades {
            min = min.min(blade.root);
            max = max.max(blade.root);
            tallest = tallest.max(blade.height);
        }
        // Every joint lies within H of its root, whatever the wind.
        let (min, max) = if blades.is_empty() {
            let (lo, hi) = self.chunk_rect(cell);
            let c = center + Vec3::new((lo.x + hi.x) * 0.5, 0.0, (lo.y + hi.y) * 0.5);
            (c, c)
        } else {
            (min - Vec3::splat(tallest), max + Vec3::splat(tallest))
        };
        FieldChunk {
            cell,
            indices,
            blades,
            min,
            max,
        }
    }
}
