//! Lasting edits to a field's grass: a mask of square cells, kept only where an edit is,
//! that clears blades (all of them where an edit is at full strength, a share where it
//! fades) and mows them (their height scaled). The same mask is read by the CPU, when it
//! makes a blade ([`FieldSpec::blade_edited`](super::FieldSpec::blade_edited)), and by the
//! GPU, from [`EditMask::gpu_floats`], with the same arithmetic: the same blades are
//! cleared and mowed on both.
//!
//! Every value is a whole number of 256ths, so two masks made by the same edits in the
//! same order are equal bit for bit, and so are their saves.

use std::collections::BTreeMap;

use glam::Vec2;

use crate::error::ModelError;

mod brush;
mod file;

pub use brush::{EditOp, EditShape};
pub use file::EditFileError;

/// Cells a tile side: the mask is kept in tiles of `EDIT_TILE × EDIT_TILE` cells, made
/// where an edit first touches and dropped once every cell is as it was.
pub const EDIT_TILE: i32 = 16;
pub(super) const TILE_CELLS: usize = (EDIT_TILE * EDIT_TILE) as usize;

/// The cell size a field's mask has by default, in world units.
pub const DEFAULT_EDIT_CELL: f32 = 0.25;

/// The range a mask's cell size may take, in world units.
pub const EDIT_CELL_RANGE: (f32, f32) = (1.0 / 64.0, 16.0);

/// The most cells one edit may touch (its brush's bounding square, in cells).
pub const MAX_EDIT_CELLS: u64 = 1 << 20;

/// The most tiles a mask may hold (each [`EDIT_TILE`]² cells, 1 KiB on the GPU): 16 MiB.
pub const MAX_EDIT_TILES: usize = 1 << 14;

/// The farthest a brush may reach from the field's center, in cells along X or Z.
pub const MAX_EDIT_REACH: f32 = 8_000_000.0;

/// A cell's fractions, in 256ths.
pub(super) const WHOLE: u32 = 256;
/// A cell's code: `clear + CODE × keep`.
pub(super) const CODE: u32 = 512;
/// An untouched cell: nothing cleared, the whole height kept.
pub(super) const UNTOUCHED: u32 = CODE * WHOLE;

/// The channel of a blade's draw that a clearing compares against
/// ([`channel`](super::channel)); the same in `field_common.wgsl`.
pub const CLEAR_CHANNEL: u32 = 14;

/// What an edit changed, and what it was refused for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EditReport {
    /// Cells whose value changed.
    pub changed: u64,
}

/// A field's lasting edits: per cell of [`cell`](Self::cell) units, the share of blades
/// cleared and the share of height kept, stored in tiles only where an edit is.
#[derive(Debug, Clone, PartialEq)]
pub struct EditMask {
    pub(super) cell: f32,
    pub(super) inv_cell: f32,
    pub(super) tiles: BTreeMap<(i32, i32), Box<[u32; TILE_CELLS]>>,
}

impl Default for EditMask {
    fn default() -> Self {
        Self::new(DEFAULT_EDIT_CELL).expect("the default cell size is valid")
    }
}

impl EditMask {
    /// An empty mask of cells `cell` units wide, or why the size is refused.
    pub fn new(cell: f32) -> Result<Self, ModelError> {
        let (lo, hi) = EDIT_CELL_RANGE;
        if !(lo..=hi).contains(&cell) {
            return Err(ModelError::new(
                "edit cell size",
                f64::from(cell),
                "must be in [1/64, 16]",
            ));
        }
        Ok(Self {
            cell,
            inv_cell: 1.0 / cell,
            tiles: BTreeMap::new(),
        })
    }

    /// The cells' size, in world units.
    pub fn cell(&self) -> f32 {
        self.cell
    }

    /// Whether no edit is in force.
    pub fn is_empty(&self) -> bool {
        self.tiles.is_empty()
    }

    /// The tiles held (each [`EDIT_TILE`]² cells): the mask's memory.
    pub fn tiles(&self) -> usize {
        self.tiles.len()
    }

    /// The cell holding ground position `p` (relative to the field's center), as the
    /// shader finds it: `floor(p × (1 / cell))` in `f32`.
    fn cell_of(&self, p: Vec2) -> (i32, i32) {
        let q = (p * self.inv_cell).floor();
        // Held to the cells just past either end of those an edit may reach (which no
        // edit writes), so that ground farther out is never edited.
        let clamp = |v: f32| v.clamp(-MAX_EDIT_REACH - 1.0, MAX_EDIT_REACH) as i32;
        (clamp(q.x), clamp(q.y))
    }

    fn code_at(&self, (x, z): (i32, i32)) -> u32 {
        self.tiles
            .get(&(x >> 4, z >> 4))
            .map_or(UNTOUCHED, |t| t[((z & 15) * EDIT_TILE + (x & 15)) as usize])
    }

    /// At ground position `p` (relative to the field's center): the share of blades
    /// cleared and the share of height kept, each a whole number of 256ths.
    pub fn at(&self, p: Vec2) -> (f32, f32) {
        if self.tiles.is_empty() || !p.is_finite() {
            return (0.0, 1.0);
        }
        decode(self.code_at(self.cell_of(p)))
    }

    /// Applies one edit: every cell whose center the brush reaches at strength s takes
    /// the action at s. The same edits in the same order give the same mask, bit for
    /// bit.
    ///
    /// # Errors
    /// A bad brush or action, a brush touching more than [`MAX_EDIT_CELLS`] cells or
    /// reaching past [`MAX_EDIT_REACH`] cells, or a mask that would hold more than
    /// [`MAX_EDIT_TILES`] tiles: nothing changes.
    pub fn apply(&mut self, shape: &EditShape, op: &EditOp) -> Result<EditReport, ModelError> {
        shape.validate()?;
        op.validate()?;
        let center = shape.center() * self.inv_cell;
        let reach = shape.reach() * self.inv_cell + 1.0;
        let far = center.abs().max_element() + reach;
        if !far.is_finite() || far > MAX_EDIT_REACH {
            return Err(ModelError::new(
                "brush reach in cells",
                f64::from(far),
                "must be within 8,000,000 cells of the field's center",
            ));
        }
        let lo = (center - reach).floor();
        let hi = (center + reach).ceil();
        let side = (hi - lo).max(Vec2::ZERO);
        let cells = u64::from(side.x as u32) * u64::from(side.y as u32);
        if cells > MAX_EDIT_CELLS {
            return Err(ModelError::new(
                "cells under the brush",
                cells as f64,
                "must be at most 1,048,576 (MAX_EDIT_CELLS)",
            ));
        }
        let (x0, z0, x1, z1) = (lo.x as i32, lo.y as i32, hi.x as i32, hi.y as i32);
        // Tiles the edit would make: checked before anything changes.
        if !matches!(op, EditOp::Restore) {
            let mut fresh = 0usize;
            for tz in (z0 >> 4)..=(z1 >> 4) {
                for tx in (x0 >> 4)..=(x1 >> 4) {
                    if !self.tiles.contains_key(&(tx, tz)) {
                        fresh += 1;
                    }
                }
            }
            if self.tiles.len() + fresh > MAX_EDIT_TILES {
                return Err(ModelError::new(
                    "edit mask tiles",
                    (self.tiles.len() + fresh) as f64,
                    "must be at most 16,384 (MAX_EDIT_TILES)",
                ));
            }
        }
        let mut report = EditReport::default();
        for z in z0..z1 {
            for x in x0..x1 {
                let at = Vec2::new((x as f32 + 0.5) * self.cell, (z as f32 + 0.5) * self.cell);
                let s = shape.strength(at);
                if s <= 0.0 {
                    continue;
                }
                let old = self.code_at((x, z));
                let (clear, keep) = (old % CODE, old / CODE);
                let q = |v: f32| (v * WHOLE as f32).round().clamp(0.0, WHOLE as f32) as u32;
                let new = match *op {
                    EditOp::Restore => UNTOUCHED,
                    EditOp::Clear => clear.max(q(s)) + CODE * keep,
                    EditOp::Mow { keep: k } => clear + CODE * keep.min(q(1.0 - s * (1.0 - k))),
                };
                if new != old {
                    report.changed += 1;
                    self.set((x, z), new);
                }
            }
        }
        // The tiles the edit touched that hold no edit any more go.
        for tz in (z0 >> 4)..=((z1 - 1).max(z0) >> 4) {
            for tx in (x0 >> 4)..=((x1 - 1).max(x0) >> 4) {
                if self
                    .tiles
                    .get(&(tx, tz))
                    .is_some_and(|t| t.iter().all(|&c| c == UNTOUCHED))
                {
                    self.tiles.remove(&(tx, tz));
                }
            }
        }
        Ok(report)
    }

    fn set(&mut self, (x, z): (i32, i32), code: u32) {
        let tile = self
            .tiles
            .entry((x >> 4, z >> 4))
            .or_insert_with(|| Box::new([UNTOUCHED; TILE_CELLS]));
        tile[((z & 15) * EDIT_TILE + (x & 15)) as usize] = code;
    }

    /// Forgets every edit.
    pub fn clear(&mut self) {
        self.tiles.clear();
    }

    /// The mask as the shader reads it, in `f32`s (each an exact whole number): a hash
    /// table of `slots` entries, three floats each (the tile's X and Z and its number
    /// from 1; 0 empty), then each tile's [`EDIT_TILE`]² cell codes. Returns the floats,
    /// the table's slots (a power of two; 0 for no edits) and the most probes a lookup
    /// takes.
    pub fn gpu_floats(&self) -> (Vec<f32>, u32, u32) {
        if self.tiles.is_empty() {
            return (Vec::new(), 0, 0);
        }
        let slots = self.table_slots();
        let mut table = vec![0.0f32; slots * 3];
        let mut probes = 1u32;
        let mut cells = Vec::with_capacity(self.tiles.len() * TILE_CELLS);
        for (n, (&(x, z), tile)) in self.tiles.iter().enumerate() {
            let mut at = tile_hash(x, z) as usize & (slots - 1);
            let mut probe = 1;
            while table[at * 3 + 2] != 0.0 {
                at = (at + 1) & (slots - 1);
                probe += 1;
            }
            probes = probes.max(probe);
            table[at * 3] = x as f32;
            table[at * 3 + 1] = z as f32;
            table[at * 3 + 2] = (n + 1) as f32;
            cells.extend(tile.iter().map(|&c| c as f32));
        }
        table.extend(cells);
        (table, slots as u32, probes)
    }

    /// The floats [`gpu_floats`](Self::gpu_floats) gives, without making them.
    pub fn gpu_len(&self) -> usize {
        if self.tiles.is_empty() {
            return 0;
        }
        self.table_slots() * 3 + self.tiles.len() * TILE_CELLS
    }

    /// The slots of the shader's hash table of tiles: a power of two, at least twice the
    /// tiles.
    fn table_slots(&self) -> usize {
        (self.tiles.len() * 2).next_power_of_two().max(2)
    }

    /// `1 / cell`, as the shader multiplies by it.
    pub fn inv_cell(&self) -> f32 {
        self.inv_cell
    }
}

/// A tile's place in the shader's hash table (before the mask of its size), the same in
/// `field_common.wgsl`.
pub fn tile_hash(x: i32, z: i32) -> u32 {
    (x as u32).wrapping_mul(0x9e37_79b1) ^ (z as u32).wrapping_mul(0x85eb_ca77)
}

/// A cell's code as its shares: cleared, kept.
fn decode(code: u32) -> (f32, f32) {
    let scale = 1.0 / WHOLE as f32;
    ((code % CODE) as f32 * scale, (code / CODE) as f32 * scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle(x: f32, z: f32, radius: f32, falloff: f32) -> EditShape {
        EditShape::Circle {
            center: Vec2::new(x, z),
            radius,
            falloff,
        }
    }

    #[test]
    fn a_clear_is_whole_inside_and_fades_over_its_rim() {
        let mut mask = EditMask::default();
        mask.apply(&circle(0.0, 0.0, 2.0, 1.0), &EditOp::Clear)
            .unwrap();
        assert_eq!(mask.at(Vec2::new(0.1, 0.1)), (1.0, 1.0));
        assert_eq!(mask.at(Vec2::new(3.0, 0.0)), (0.0, 1.0));
        // A cell centered 1.625 out: strength 0.375, 96 of 256.
        assert_eq!(mask.at(Vec2::new(1.6, 0.1)).0, {
            let d = Vec2::new(1.625, 0.125).length();
            ((2.0 - d) * 256.0).round() / 256.0
        });
    }

    #[test]
    fn mow_lowers_restore_undoes_and_empty_tiles_go() {
        let mut mask = EditMask::default();
        let rect = EditShape::Rect {
            center: Vec2::new(10.0, -3.0),
            half_size: Vec2::new(2.0, 1.0),
            yaw: 0.5,
        };
        mask.apply(&rect, &EditOp::Mow { keep: 0.25 }).unwrap();
        assert_eq!(mask.at(Vec2::new(10.0, -3.0)), (0.0, 0.25));
        mask.apply(&rect, &EditOp::Mow { keep: 0.5 }).unwrap();
        assert_eq!(mask.at(Vec2::new(10.0, -3.0)), (0.0, 0.25), "no regrowth");
        assert!(mask.tiles() > 0);
        mask.apply(&circle(10.0, -3.0, 5.0, 0.0), &EditOp::Restore)
            .unwrap();
        assert!(mask.is_empty(), "restored tiles are dropped");
    }

    #[test]
    fn the_same_edits_give_the_same_bytes_and_a_load_reads_them() {
        let edits = [
            (circle(1.0, 1.0, 3.0, 1.0), EditOp::Clear),
            (circle(-4.0, 2.0, 2.0, 0.5), EditOp::Mow { keep: 0.3 }),
            (circle(0.0, 0.0, 1.0, 0.0), EditOp::Restore),
        ];
        let make = || {
            let mut m = EditMask::default();
            for (s, o) in &edits {
                m.apply(s, o).unwrap();
            }
            m
        };
        let (a, b) = (make(), make());
        assert_eq!(a.save(), b.save());
        assert_eq!(EditMask::load(&a.save()).unwrap(), a);
    }

    #[test]
    fn bad_edits_and_files_are_refused_and_change_nothing() {
        let mut mask = EditMask::default();
        mask.apply(&circle(0.0, 0.0, 1.0, 0.0), &EditOp::Clear)
            .unwrap();
        let before = mask.clone();
        for (shape, op, field) in [
            (circle(f32::NAN, 0.0, 1.0, 0.0), EditOp::Clear, "center.x"),
            (circle(0.0, 0.0, -1.0, 0.0), EditOp::Clear, "radius"),
            (circle(0.0, 0.0, 1.0, 2.0), EditOp::Clear, "falloff"),
            (
                circle(0.0, 0.0, 1.0, 0.0),
                EditOp::Mow { keep: 1.0 },
                "keep",
            ),
            (
                circle(0.0, 0.0, 1e6, 0.0),
                EditOp::Clear,
                "cells under the brush",
            ),
        ] {
            assert_eq!(mask.apply(&shape, &op).unwrap_err().field, field);
            assert_eq!(mask, before);
        }
        let good = mask.save();
        let mut trailing = good.clone();
        trailing.push(0);
        assert_eq!(EditMask::load(&trailing), Err(EditFileError::Trailing(1)));
        assert!(matches!(
            EditMask::load(&good[..good.len() - 1]),
            Err(EditFileError::Short(_))
        ));
        let mut bad_code = good.clone();
        bad_code[24..28].copy_from_slice(&(300u32).to_le_bytes());
        assert!(matches!(
            EditMask::load(&bad_code),
            Err(EditFileError::Value(_))
        ));
        assert!(matches!(
            EditMask::load(b"GWTRAMP2........"),
            Err(EditFileError::Header(_))
        ));
    }

    #[test]
    fn a_mask_past_its_tiles_is_refused_and_crafted_files_too() {
        let mut mask = EditMask::default();
        // Squares of 170 m (under 2^20 cells each, 1,849 tiles made) side by side, until
        // one would pass 16,384 tiles: refused, the mask as it was.
        let square = |x: f32| EditShape::Rect {
            center: Vec2::new(x, 0.0),
            half_size: Vec2::splat(85.0),
            yaw: 0.0,
        };
        let mut refused = None;
        for i in 0..20 {
            let before = mask.clone();
            match mask.apply(&square(i as f32 * 200.0), &EditOp::Clear) {
                Ok(_) => assert!(mask.tiles() <= MAX_EDIT_TILES),
                Err(e) => {
                    assert_eq!(mask, before);
                    refused = Some((i, e));
                    break;
                }
            }
        }
        let (i, e) = refused.expect("the mask fills up");
        assert!(i >= 6, "refused at the {i}th square");
        assert_eq!(e.field, "edit mask tiles");
        // A brush past the reach.
        let far = circle(3e6, 0.0, 1.0, 0.0);
        assert_eq!(
            mask.apply(&far, &EditOp::Clear).unwrap_err().field,
            "brush reach in cells"
        );

        let mut one = EditMask::default();
        one.apply(&circle(0.0, 0.0, 1.0, 0.0), &EditOp::Clear)
            .unwrap();
        let good = one.save();
        let tile = |bytes: &mut Vec<u8>, t: usize, x: i32, z: i32| {
            let at = 16 + t * (8 + TILE_CELLS * 4);
            bytes[at..at + 4].copy_from_slice(&x.to_le_bytes());
            bytes[at + 4..at + 8].copy_from_slice(&z.to_le_bytes());
        };
        let mut min = good.clone();
        tile(&mut min, 0, i32::MIN, 0);
        assert!(matches!(EditMask::load(&min), Err(EditFileError::Value(_))));
        // The same tile twice, in a file of two.
        let tiles = one.tiles();
        let mut twice = good.clone();
        twice[12..16].copy_from_slice(&((tiles + 1) as u32).to_le_bytes());
        twice.extend_from_slice(&good[good.len() - (8 + TILE_CELLS * 4)..]);
        assert!(matches!(
            EditMask::load(&twice),
            Err(EditFileError::Order(_, _))
        ));
        let mut many = good.clone();
        many[12..16].copy_from_slice(&(u32::MAX).to_le_bytes());
        assert!(matches!(
            EditMask::load(&many),
            Err(EditFileError::TooMany(_))
        ));
        let mut cell = good.clone();
        cell[8..12].copy_from_slice(&100.0f32.to_le_bytes());
        assert!(matches!(
            EditMask::load(&cell),
            Err(EditFileError::Value(_))
        ));
        let mut empty = good.clone();
        let at = 16 + 8;
        for i in 0..TILE_CELLS {
            empty[at + i * 4..at + i * 4 + 4].copy_from_slice(&UNTOUCHED.to_le_bytes());
        }
        assert!(matches!(
            EditMask::load(&empty),
            Err(EditFileError::Value(_))
        ));
    }

    #[test]
    fn the_gpu_table_finds_every_tile() {
        let mut mask = EditMask::default();
        for i in 0..40 {
            mask.apply(
                &circle(i as f32 * 5.0 - 100.0, (i % 7) as f32 * 9.0, 1.0, 0.0),
                &EditOp::Clear,
            )
            .unwrap();
        }
        let (floats, slots, probes) = mask.gpu_floats();
        assert_eq!(floats.len(), mask.gpu_len());
        assert!(slots.is_power_of_two() && slots as usize >= 2 * mask.tiles());
        for &(x, z) in mask.tiles.keys() {
            let mut at = tile_hash(x, z) & (slots - 1);
            let found = (0..probes).any(|_| {
                let e = &floats[at as usize * 3..at as usize * 3 + 3];
                let hit = e[2] != 0.0 && e[0] == x as f32 && e[1] == z as f32;
                at = (at + 1) & (slots - 1);
                hit
            });
            assert!(found, "tile ({x}, {z}) within {probes} probes");
        }
    }
}
