//! Where a blade stands: its stratum's square and its own draws across it, then, where
//! the field has [`FieldClumps`], drawn towards the center of its clump. The clumps'
//! centers come from the same integer hash as the blades ([`seed`](super::seed)) and the
//! pull is a few `f32` operations, which `field_common.wgsl`'s `clump_place` repeats, so
//! the GPU's blades stand where the CPU's do (within 1e-6: a GPU may fuse a multiply and
//! an add).

use glam::Vec2;

use super::{BladeId, FieldSpec, channel, seed};
use crate::error::ModelError;

/// How far, in clump sizes, a blade may stand from its clump's center: its own square's
/// center is among the four looked at, so the nearest is within √2 of a size (rounded
/// up).
pub const CLUMP_REACH: f32 = 1.4143;

/// Clumps: blades gathered into tufts around centers scattered from the seed, one in
/// each square of [`size`](Self::size). Each blade is drawn towards the nearest center
/// by [`pull`](Self::pull) of its distance, so the tufts stand apart with thinner ground
/// between them. Off (`None` on [`FieldSpec::clumps`]) it costs nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "bevy_reflect", derive(bevy_reflect::Reflect))]
#[cfg_attr(feature = "bevy_reflect", reflect(Debug, PartialEq))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct FieldClumps {
    /// The spacing of the clumps' centers, in units: finite, over 0, and at most half a
    /// chunk's side.
    pub size: f32,
    /// The share of its distance each blade is drawn towards its center, in [0, 1).
    pub pull: f32,
}

impl Default for FieldClumps {
    fn default() -> Self {
        Self {
            size: 0.3,
            pull: 0.5,
        }
    }
}

impl FieldClumps {
    /// Checks every value against a field of chunks of side `chunk_size`; the error
    /// names the first bad one and its limit.
    pub fn validate(&self, chunk_size: f32) -> Result<(), ModelError> {
        if !(self.size.is_finite() && self.size > 0.0 && self.size <= 0.5 * chunk_size) {
            return Err(ModelError::new(
                "clumps.size",
                self.size,
                format!("must be finite, > 0 and <= half the chunk size ({chunk_size})"),
            ));
        }
        if !(0.0..1.0).contains(&self.pull) {
            return Err(ModelError::new(
                "clumps.pull",
                self.pull,
                "must be in [0, 1)",
            ));
        }
        Ok(())
    }

    /// The most a blade moves: [`pull`](Self::pull) of [`CLUMP_REACH`] sizes.
    pub fn shift(&self) -> f32 {
        self.pull * self.size * CLUMP_REACH
    }

    /// The center of clump square (x, z) of the field whose key is `field`
    /// ([`seed::field_key`]), relative to the field's center: `(x + u, z + v) · size`,
    /// with u and v in [0, 1) from the hash.
    pub fn center(&self, field: u32, x: i32, z: i32) -> Vec2 {
        let key = seed::hash(field ^ 0x510E_527F);
        let bits = seed::hash(key ^ seed::hash(x as u32 ^ seed::hash(z as u32)));
        let u = (bits & 0xFFFF) as f32 * (1.0 / 65_536.0);
        let v = (bits >> 16) as f32 * (1.0 / 65_536.0);
        Vec2::new(x as f32 + u, z as f32 + v) * self.size
    }

    /// Where a blade drawn at `p` (relative to the field's center) stands: drawn towards
    /// the nearest of the centers of its square and of the three squares beside it on
    /// `p`'s side (the first of them on a tie), by [`pull`](Self::pull).
    pub fn place(&self, field: u32, p: Vec2) -> Vec2 {
        let q = p / self.size;
        let f = q.floor();
        let (x, z) = (f.x as i32, f.y as i32);
        let dx = if q.x - f.x < 0.5 { -1 } else { 1 };
        let dz = if q.y - f.y < 0.5 { -1 } else { 1 };
        let mut best = self.center(field, x, z);
        let mut near = best.distance_squared(p);
        for (cx, cz) in [
            (x.wrapping_add(dx), z),
            (x, z.wrapping_add(dz)),
            (x.wrapping_add(dx), z.wrapping_add(dz)),
        ] {
            let c = self.center(field, cx, cz);
            let d = c.distance_squared(p);
            if d < near {
                (best, near) = (c, d);
            }
        }
        best + (p - best) * (1.0 - self.pull)
    }
}

impl FieldSpec {
    /// Where blade `id` stands on the ground, relative to the field's center: drawn in
    /// its stratum, then into its clump. `None` where the id is past the grid or the
    /// chunk's draws, or the place is outside the rectangle; whether the density keeps
    /// the blade is not asked.
    pub fn blade_place(&self, id: BladeId) -> Option<Vec2> {
        let (cx, cz) = self.grid();
        if id.cell.0 >= cx || id.cell.1 >= cz || id.index >= self.blades_per_chunk() {
            return None;
        }
        self.place(self.blade_key(id), id)
    }

    /// [`blade_place`](Self::blade_place) of the blade keyed `key`, not checked.
    pub(crate) fn place(&self, key: u32, id: BladeId) -> Option<Vec2> {
        let unit = |c: u32| seed::unit(seed::draw(key, c));
        let c = self.strata();
        let s = id.index % (c * c);
        let side = self.chunk_size / c as f32;
        let lo = self.chunk_origin(id.cell);
        let across = Vec2::new(
            (s % c) as f32 + unit(channel::X),
            (s / c) as f32 + unit(channel::Z),
        );
        let mut p = lo + across * side;
        if let Some(clumps) = self.clumps {
            p = clumps.place(seed::field_key(self.seed), p);
            if p.x < -self.half_size.x || p.y < -self.half_size.y {
                return None;
            }
        }
        (p.x <= self.half_size.x && p.y <= self.half_size.y).then_some(p)
    }

    /// The most a blade stands from its stratum: the clumps' [`shift`](FieldClumps::shift),
    /// 0 without them.
    pub fn clump_shift(&self) -> f32 {
        self.clumps.map_or(0.0, |c| c.shift())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blades_gather_to_the_nearest_center_and_move_no_further_than_the_shift() {
        let clumps = FieldClumps {
            size: 0.5,
            pull: 0.6,
        };
        clumps.validate(8.0).expect("valid");
        let field = seed::field_key(9);
        let mut pulled_beside = 0;
        for i in 0..5000 {
            let p = Vec2::new(i as f32 * 0.0137 - 30.0, (i as f32 * 0.71).sin() * 20.0);
            let moved = clumps.place(field, p);
            assert!(moved.distance(p) <= clumps.shift(), "{p} → {moved}");
            // Along the line from the center: the nearest of the four.
            // Brute force, from the definition: every center of its square and of the
            // three beside it on p's side, the nearest (the first on a tie) ...
            let q = p / clumps.size;
            let f = q.floor();
            let (x, z) = (f.x as i32, f.y as i32);
            let dx = if q.x - f.x < 0.5 { -1 } else { 1 };
            let dz = if q.y - f.y < 0.5 { -1 } else { 1 };
            let nearest = [(x, z), (x + dx, z), (x, z + dz), (x + dx, z + dz)]
                .into_iter()
                .map(|(x, z)| clumps.center(field, x, z))
                .fold(None::<Vec2>, |best, c| match best {
                    Some(b) if b.distance_squared(p) <= c.distance_squared(p) => Some(b),
                    _ => Some(c),
                })
                .expect("four centers");
            // ... drawn towards it by the pull.
            let want = nearest + (p - nearest) * (1.0 - clumps.pull);
            assert!(
                (moved - want).length() < 1e-6,
                "{p}: {moved}, nearest gives {want}"
            );
            if nearest != clumps.center(field, x, z) {
                pulled_beside += 1;
            }
        }
        // Often to a center beside its own square: the neighbours are looked at.
        assert!(pulled_beside > 500, "{pulled_beside} of 5000");
        // Each center in its square.
        for (x, z) in [(0, 0), (-3, 7), (100, -100)] {
            let c = clumps.center(field, x, z) / clumps.size - Vec2::new(x as f32, z as f32);
            assert!(c.cmpge(Vec2::ZERO).all() && c.cmplt(Vec2::ONE).all(), "{c}");
        }
        assert_ne!(clumps.center(field, 1, 1), clumps.center(field + 1, 1, 1));
        // No pull: where it was drawn.
        let none = FieldClumps {
            pull: 0.0,
            ..clumps
        };
        assert_eq!(
            none.place(field, Vec2::new(1.3, -2.1)),
            Vec2::new(1.3, -2.1)
        );
    }

    #[test]
    fn bad_clumps_are_refused_by_name() {
        for (bad, name) in [
            (
                FieldClumps {
                    size: 0.0,
                    pull: 0.5,
                },
                "clumps.size",
            ),
            (
                FieldClumps {
                    size: f32::NAN,
                    pull: 0.5,
                },
                "clumps.size",
            ),
            (
                FieldClumps {
                    size: 5.0,
                    pull: 0.5,
                },
                "clumps.size",
            ),
            (
                FieldClumps {
                    size: 1.0,
                    pull: 1.0,
                },
                "clumps.pull",
            ),
            (
                FieldClumps {
                    size: 1.0,
                    pull: -0.1,
                },
                "clumps.pull",
            ),
        ] {
            let e = bad.validate(8.0).expect_err("refused");
            assert_eq!(e.field, name, "{bad:?}");
            let spec = FieldSpec {
                clumps: Some(bad),
                ..FieldSpec::default()
            };
            assert_eq!(spec.validate().expect_err("refused").field, name);
        }
    }

    #[test]
    fn clumps_keep_every_blade_in_the_rectangle_and_gather_them() {
        let plain = FieldSpec {
            half_size: Vec2::new(3.0, 2.0),
            density: 200.0,
            chunk_size: 2.0,
            ..FieldSpec::default()
        };
        let spec = FieldSpec {
            clumps: Some(FieldClumps {
                size: 0.4,
                pull: 0.7,
            }),
            ..plain.clone()
        };
        let ground = super::super::Ground::Flat;
        let (mut moved, mut count) = (0, 0);
        for chunk in spec.chunks(glam::Vec3::ZERO, &ground) {
            for (k, blade) in chunk.blades.iter().enumerate() {
                let id = chunk.id(k);
                let p = Vec2::new(blade.root.x, blade.root.z);
                assert!(p.abs().cmple(spec.half_size).all(), "{p}");
                assert_eq!(spec.blade_place(id), Some(p));
                if let Some(before) = plain.blade_place(id) {
                    assert!(before.distance(p) <= spec.clump_shift());
                    moved += usize::from(before != p);
                }
                count += 1;
            }
        }
        assert!(
            count > 4000 && moved > count * 9 / 10,
            "{moved} of {count} moved"
        );
    }
}
