//! Patches across a field: low-frequency value noise drawn from the field's seed, which
//! makes some stretches taller, some darker and some bare. The noise is made of the
//! same integer hash as the blades ([`seed`](super::seed)) and a few `f32` operations,
//! which `field_common.wgsl`'s `patch_noise` repeats, so the GPU's blades have the
//! CPU's heights, shades and gaps (within 1e-6: a GPU may fuse a multiply and an add).

use glam::Vec2;

use super::seed;
use crate::error::ModelError;

/// The width, in noise, over which blades thin out at a bare patch's edge.
pub const BARE_EDGE: f32 = 0.1;

/// Variation across a field, in patches: a value noise of [`size`](Self::size) that scales heights
/// and shades, and leaves the lowest share of it bare. Off (`None` on
/// [`FieldSpec::variation`](super::FieldSpec::variation)) it costs nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "bevy_reflect", derive(bevy_reflect::Reflect))]
#[cfg_attr(feature = "bevy_reflect", reflect(Debug, PartialEq))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct FieldVariation {
    /// The patches' size: the noise's lattice spacing, in units (finite, over 0).
    pub size: f32,
    /// How much heights vary from patch to patch: a factor from 1 − `height` to
    /// 1 + `height`, in [0, 1).
    pub height: f32,
    /// How much shades vary, the same way (another noise), in [0, 1).
    pub shade: f32,
    /// How much widths vary with the heights (the heights' noise: a taller patch has
    /// wider blades), the same way, in [0, 1).
    pub width: f32,
    /// How much of the ground is bare, in [0, 1): where the noise is below it no blade
    /// stands, and over [`BARE_EDGE`] of noise above it the blades thin in.
    pub bare: f32,
}

impl Default for FieldVariation {
    fn default() -> Self {
        Self {
            size: 6.0,
            height: 0.3,
            shade: 0.2,
            width: 0.0,
            bare: 0.0,
        }
    }
}

/// What the patches do to a blade at a place: its height's, width's and shade's
/// factors, and the scale of the density there (1 full, 0 bare).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VariationAt {
    /// The height's factor.
    pub height: f32,
    /// The shade's factor.
    pub shade: f32,
    /// The width's factor.
    pub width: f32,
    /// The density's scale.
    pub keep: f32,
}

impl FieldVariation {
    /// Checks every value; the error names the first bad one and its limit.
    pub fn validate(&self) -> Result<(), ModelError> {
        if !(self.size.is_finite() && self.size > 0.0) {
            return Err(ModelError::new(
                "variation.size",
                self.size,
                "must be finite and > 0",
            ));
        }
        for (name, v) in [
            ("variation.height", self.height),
            ("variation.shade", self.shade),
            ("variation.width", self.width),
            ("variation.bare", self.bare),
        ] {
            if !(0.0..1.0).contains(&v) {
                return Err(ModelError::new(name, v, "must be in [0, 1)"));
            }
        }
        Ok(())
    }

    /// The patches at ground position `p` (relative to the field's center) of the field
    /// whose key is `field` ([`seed::field_key`]).
    pub fn at(&self, field: u32, p: Vec2) -> VariationAt {
        let q = p / self.size;
        let n = |salt: u32| noise(seed::hash(field ^ salt), q);
        let tall = 2.0 * n(0x1B87_3593) - 1.0;
        VariationAt {
            height: 1.0 + self.height * tall,
            shade: 1.0 + self.shade * (2.0 * n(0x2F1B_C7A1) - 1.0),
            width: 1.0 + self.width * tall,
            keep: ((n(0x6A09_E667) - self.bare) / BARE_EDGE).clamp(0.0, 1.0),
        }
    }
}

/// The lattice value at integer point (x, z) of the noise keyed `key`, in [0, 1).
fn lattice(key: u32, x: i32, z: i32) -> f32 {
    seed::unit(seed::hash(
        key ^ seed::hash(x as u32 ^ seed::hash(z as u32)),
    ))
}

/// Value noise keyed `key` at `q` (in lattice units): the four lattice values around
/// it, blended by the smoothstep of the place within the cell; in [0, 1).
pub fn noise(key: u32, q: Vec2) -> f32 {
    let f = q.floor();
    let t = q - f;
    let s = t * t * (Vec2::splat(3.0) - 2.0 * t);
    let (x, z) = (f.x as i32, f.y as i32);
    let a = lattice(key, x, z);
    let b = lattice(key, x.wrapping_add(1), z);
    let c = lattice(key, x, z.wrapping_add(1));
    let d = lattice(key, x.wrapping_add(1), z.wrapping_add(1));
    let near = a + (b - a) * s.x;
    let far = c + (d - c) * s.x;
    near + (far - near) * s.y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_noise_is_smooth_in_range_and_its_own_at_each_seed() {
        let (mut lo, mut hi) = (1.0f32, 0.0f32);
        for i in 0..4000 {
            let q = Vec2::new(i as f32 * 0.037 - 70.0, (i as f32 * 0.61).sin() * 40.0);
            let n = noise(7, q);
            assert!((0.0..1.0).contains(&n), "{n} at {q}");
            (lo, hi) = (lo.min(n), hi.max(n));
            // Smooth: a step of 1e-3 moves it by at most 1.5e-3 (the slope is at most
            // 1.5 a unit).
            let m = noise(7, q + Vec2::new(1e-3, 0.0));
            assert!((m - n).abs() <= 1.6e-3, "{n} → {m} at {q}");
        }
        assert!(lo < 0.2 && hi > 0.8, "spans {lo}..{hi}");
        // At the lattice points it is the lattice's values.
        assert_eq!(noise(7, Vec2::new(3.0, -2.0)), lattice(7, 3, -2));
        assert_ne!(noise(7, Vec2::new(0.5, 0.5)), noise(8, Vec2::new(0.5, 0.5)));
    }

    #[test]
    fn patches_bound_heights_and_shades_and_bare_their_share() {
        let patches = FieldVariation {
            size: 4.0,
            height: 0.3,
            shade: 0.2,
            width: 0.4,
            bare: 0.3,
        };
        patches.validate().expect("valid");
        let mut bare = 0;
        let n = 20_000;
        for i in 0..n {
            let p = Vec2::new((i % 200) as f32 * 0.7, (i / 200) as f32 * 0.7);
            let at = patches.at(seed::field_key(3), p);
            assert!((0.7..=1.3).contains(&at.height), "{at:?}");
            assert!((0.8..=1.2).contains(&at.shade), "{at:?}");
            assert!((0.6..=1.4).contains(&at.width), "{at:?}");
            // Wider where taller: both from the same noise.
            assert_eq!(at.width > 1.0, at.height > 1.0, "{at:?}");
            assert!((0.0..=1.0).contains(&at.keep), "{at:?}");
            if at.keep == 0.0 {
                bare += 1;
            }
        }
        // Roughly the share asked for (value noise is not uniform: it gathers to the
        // middle, so less than 0.3 of it is below 0.3).
        let share = bare as f32 / n as f32;
        assert!((0.05..0.35).contains(&share), "{share} bare");
        for bad in [
            FieldVariation {
                size: 0.0,
                ..patches
            },
            FieldVariation {
                size: f32::NAN,
                ..patches
            },
            FieldVariation {
                height: 1.0,
                ..patches
            },
            FieldVariation {
                bare: -0.1,
                ..patches
            },
            FieldVariation {
                width: 1.5,
                ..patches
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
    }
}
