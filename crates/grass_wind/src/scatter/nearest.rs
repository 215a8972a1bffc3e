//! The blade nearest a point, made from the strata around it alone.

use glam::{Vec2, Vec3};

use super::{BladeId, EditMask, FieldSpec, Ground, NEAREST_RINGS, seed};
use crate::gpu::FieldBlade;

impl FieldSpec {
    /// The blade whose root is nearest ground position `p` (relative to the center) by
    /// ground distance, made from the strata around it alone: those within
    /// [`NEAREST_RINGS`] rings of the stratum nearest `p` (and as many more as the
    /// clumps' [`shift`](super::FieldClumps::shift) spans). `None` where none stands
    /// there (or for a spec that does not [`validate`](Self::validate)).
    pub fn nearest(
        &self,
        p: Vec2,
        center: Vec3,
        ground: &Ground,
        density: &dyn Fn(Vec2) -> f32,
    ) -> Option<(BladeId, FieldBlade)> {
        self.nearest_from(p, center, ground, density, None)
    }

    /// [`nearest`](Self::nearest) under a field's lasting edits: a cleared blade is passed
    /// by ([`blade_edited`](Self::blade_edited)).
    pub fn nearest_edited(
        &self,
        p: Vec2,
        center: Vec3,
        ground: &Ground,
        density: &dyn Fn(Vec2) -> f32,
        edits: &EditMask,
    ) -> Option<(BladeId, FieldBlade)> {
        self.nearest_from(p, center, ground, density, Some(edits))
    }

    fn nearest_from(
        &self,
        p: Vec2,
        center: Vec3,
        ground: &Ground,
        density: &dyn Fn(Vec2) -> f32,
        edits: Option<&EditMask>,
    ) -> Option<(BladeId, FieldBlade)> {
        if self.validate().is_err() || !p.is_finite() || self.blades_per_chunk() == 0 {
            return None;
        }
        let c = self.strata();
        let n = self.blades_per_chunk();
        let side = self.chunk_size / c as f32;
        let (cx, cz) = self.grid();
        let columns = (i64::from(cx) * i64::from(c), i64::from(cz) * i64::from(c));
        // The nearest stratum to `p`: a blade of any other ring r + 1 is drawn at least r
        // strata from the point the field holds nearest `p`, and so from `p` too, and
        // stands at most the clumps' shift nearer.
        let at = ((p.clamp(-self.half_size, self.half_size) + self.half_size) / side).floor();
        let g0 = (
            (at.x as i64).clamp(0, columns.0 - 1),
            (at.y as i64).clamp(0, columns.1 - 1),
        );
        let field = seed::field_key(self.seed);
        let mut best: Option<(f32, BladeId, FieldBlade)> = None;
        let visit = |gx: i64, gz: i64, best: &mut Option<(f32, BladeId, FieldBlade)>| {
            if gx < 0 || gz < 0 || gx >= columns.0 || gz >= columns.1 {
                return;
            }
            let cell = ((gx / i64::from(c)) as u32, (gz / i64::from(c)) as u32);
            let s = (gz % i64::from(c)) as u32 * c + (gx % i64::from(c)) as u32;
            let chunk = seed::chunk_key(field, cell);
            let mut index = s;
            while index < n {
                let id = BladeId { cell, index };
                let key = seed::blade_key(chunk, index);
                if let Some(blade) = self.blade_from(key, id, center, ground, density, edits) {
                    let root = Vec2::new(blade.root.x - center.x, blade.root.z - center.z);
                    let d = root.distance_squared(p);
                    if best.as_ref().is_none_or(|b| (d, id) < (b.0, b.1)) {
                        *best = Some((d, id, blade));
                    }
                }
                index += c * c;
            }
        };
        // A blade stands up to `shift` from its stratum.
        let shift = self.clump_shift();
        let rings = i64::from(NEAREST_RINGS) + (shift / side).ceil() as i64;
        for r in 0..=rings {
            if r == 0 {
                visit(g0.0, g0.1, &mut best);
            } else {
                for k in -r..=r {
                    visit(g0.0 + k, g0.1 - r, &mut best);
                    visit(g0.0 + k, g0.1 + r, &mut best);
                }
                for k in -r + 1..r {
                    visit(g0.0 - r, g0.1 + k, &mut best);
                    visit(g0.0 + r, g0.1 + k, &mut best);
                }
            }
            let reach = r as f32 * side - shift;
            if reach >= 0.0 && best.as_ref().is_some_and(|b| b.0 <= reach * reach) {
                break;
            }
            let past = g0.0 - r <= 0
                && g0.1 - r <= 0
                && g0.0 + r >= columns.0 - 1
                && g0.1 + r >= columns.1 - 1;
            if past {
                break;
            }
        }
        best.map(|(_, id, blade)| (id, blade))
    }
}
