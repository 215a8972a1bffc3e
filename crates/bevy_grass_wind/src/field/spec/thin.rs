//! How a field's blades thin out with their distance from the camera, blade by blade:
//! which level of detail draws each, how the far level's thinning and the field's fade
//! take blades away (each shrinking to nothing at its own distance, from its own draw),
//! and how the survivors widen to keep the field's cover. The vertex shader decides the
//! same (`field_blade_scale` in `field_common.wgsl`), so no fragment is discarded by a
//! dither and the GPU keeps its early depth test, in the main pass and in each shadow.

use bevy::camera::visibility::VisibilityRange;
use grass_wind::scatter::{BladeId, channel, seed};

use crate::field::component::GrassField;

/// The share of a band's progress over which a blade shrinks from its full width to
/// nothing once the band reaches its draw (the shader's `SHRINK`).
pub const SHRINK: f32 = 0.25;

/// The distance ranges, from a blade's root to the camera, over which a field's far
/// level takes over and its blades fade out, how many of a chunk's blades the far level
/// draws, and the chunk ranges that cull by them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Fades {
    /// The LOD band, if the field has a valid LOD.
    pub lod: Option<(f32, f32)>,
    /// The field's own fade-out, if it has one.
    pub fade: Option<(f32, f32)>,
    /// The chunk's first blades that the far level draws (0 without a LOD).
    pub far_blades: u32,
    /// A chunk's blades.
    pub per_chunk: u32,
}

impl Fades {
    pub(crate) fn of(field: &GrassField) -> Self {
        let lod = field.checked_lod().ok().flatten();
        let per_chunk = field.spec.blades_per_chunk();
        let fade = field
            .fade_start
            .filter(|d| d.is_finite() && *d >= 0.0)
            .map(|start| {
                let margin = field.fade_distance;
                let margin = if margin.is_finite() {
                    margin.max(0.0)
                } else {
                    0.0
                };
                (start, start + margin)
            });
        Self {
            lod: lod.map(|lod| (lod.distance, lod.distance + lod.margin)),
            fade,
            far_blades: lod.map_or(0, |lod| lod.far_blades(per_chunk)),
            per_chunk,
        }
    }

    /// The culling range of a chunk at `level` (0 near, 1 far) whose blades' roots lie
    /// within `slack` of its box's center: it is drawn wherever any of its blades is,
    /// so culling never hides a blade the shader would draw. Abrupt (Bevy's dither is
    /// not used: the shader thins blade by blade). `None`: never culled by distance.
    pub(crate) fn culling(&self, level: u32, slack: f32) -> Option<VisibilityRange> {
        self.culling_at(level, slack, 1.0)
    }

    /// [`culling`](Self::culling) for cameras of which the least detail is `detail`
    /// (`FieldCamera`, in (0, 1]): the far level is drawn from that share of its distance
    /// on; the ends stay, for the cameras drawing in full.
    pub(crate) fn culling_at(
        &self,
        level: u32,
        slack: f32,
        detail: f32,
    ) -> Option<VisibilityRange> {
        let (from, to) = match (level, self.lod, self.fade) {
            (0, Some((_, end)), _) | (0, None, Some((_, end))) => (0.0, end + slack),
            (0, None, None) => return None,
            (_, Some((start, _)), fade) => (
                (start * detail - slack).max(0.0),
                fade.map_or(1e30, |(_, end)| end + slack),
            ),
            (_, None, _) => return None,
        };
        let to = to.max(from + 1e-3);
        Some(VisibilityRange {
            start_margin: from..from,
            end_margin: to..to,
            use_aabb: true,
        })
    }

    /// The scale of a blade's width (0: not drawn) for blade `index` of its chunk, drawn
    /// at `level` with the draw `u` ([`channel::LOD`]) by a camera `d` from its root.
    ///
    /// - The field's fade: as its progress over the fade passes `u`, the blade shrinks to
    ///   nothing over [`SHRINK`] of it.
    /// - With a LOD, a blade the far level also draws is drawn by exactly one level: the
    ///   near one until the band's progress reaches `u`, the far one from there on. A
    ///   blade only the near level draws shrinks away as the band passes `u`, as in the
    ///   fade. The survivors widen as the others go, by 1 over the share left (1 over the
    ///   far share at the band's end), so the field keeps its cover.
    pub(crate) fn scale(&self, index: u32, level: u32, d: f32, u: f32) -> f32 {
        let mut scale = match self.fade {
            Some(range) => shrink(u, progress(d, range) * (1.0 + SHRINK)),
            None => 1.0,
        };
        let Some(lod) = self.lod else {
            return if level == 0 { scale } else { 0.0 };
        };
        let p = progress(d, lod);
        if index < self.far_blades {
            if (u < p) != (level == 1) {
                return 0.0;
            }
        } else if level != 0 {
            return 0.0;
        } else {
            scale *= shrink(u, p * (1.0 + SHRINK));
        }
        if self.per_chunk == 0 {
            return scale;
        }
        let share = self.far_blades as f32 / self.per_chunk as f32;
        scale / (share + (1.0 - share) * (1.0 - p))
    }
}

/// How far `d` is into the band from `start` to `end`: 0 before it, 1 past it (a band
/// of no width is a step at its start).
fn progress(d: f32, (start, end): (f32, f32)) -> f32 {
    if end <= start {
        return if d >= start { 1.0 } else { 0.0 };
    }
    ((d - start) / (end - start)).clamp(0.0, 1.0)
}

/// What is left of a blade whose draw is `u` at a band's progress `p` (scaled to run to
/// 1 + [`SHRINK`]): all of it until `p` reaches `u`, nothing from `u` + [`SHRINK`] on.
fn shrink(u: f32, p: f32) -> f32 {
    ((u + SHRINK - p) / SHRINK).clamp(0.0, 1.0)
}

impl GrassField {
    /// How wide blade `id` is drawn at `level` (0 near, 1 far) by a camera `distance`
    /// from its root, as a share of its own width: 0 where that level does not draw it
    /// (thinned out by the LOD, faded, or drawn by the other level), over 1 where it is
    /// widened for the blades thinned around it. The field's vertex shader computes the
    /// same, blade by blade; a shadow view measures from the camera it serves.
    pub fn blade_scale(&self, id: BladeId, level: u32, distance: f32) -> f32 {
        let key = self.spec.blade_key(id);
        let u = seed::unit(seed::draw(key, channel::LOD));
        Fades::of(self).scale(id.index, level, distance, u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fades(lod: Option<(f32, f32)>, fade: Option<(f32, f32)>) -> Fades {
        Fades {
            lod,
            fade,
            far_blades: if lod.is_some() { 40 } else { 0 },
            per_chunk: 100,
        }
    }

    #[test]
    fn a_blade_the_far_level_draws_is_drawn_by_exactly_one_level() {
        let f = fades(Some((10.0, 20.0)), Some((30.0, 40.0)));
        for i in 0..40 {
            let u = (i as f32 + 0.5) / 40.0;
            for k in 0..=300 {
                let d = k as f32 * 0.1;
                let near = f.scale(i, 0, d, u);
                let far = f.scale(i, 1, d, u);
                assert!(
                    (near > 0.0) != (far > 0.0),
                    "blade {i} at {d}: {near} {far}"
                );
                // Switched where the band's progress passes its draw.
                let p = ((d - 10.0) / 10.0).clamp(0.0, 1.0);
                assert_eq!(far > 0.0, u < p, "blade {i} at {d}");
            }
        }
    }

    #[test]
    fn near_only_blades_shrink_away_over_the_band_and_the_survivors_widen() {
        let f = fades(Some((10.0, 20.0)), None);
        // Before the band: every blade at its own width.
        assert_eq!(f.scale(70, 0, 5.0, 0.3), 1.0);
        assert_eq!(f.scale(10, 0, 5.0, 0.3), 1.0);
        // Past it: only the far level's blades, widened by 1 / 0.4.
        assert_eq!(f.scale(70, 0, 25.0, 0.99), 0.0);
        assert!((f.scale(10, 1, 25.0, 0.3) - 2.5).abs() < 1e-6);
        // A near-only blade with draw 0.5: full until the progress (× 1.25) reaches
        // 0.5 (d = 14), gone from 0.75 (d = 16), shrinking evenly between.
        let widen = |d: f32| {
            let p = (d - 10.0) / 10.0;
            1.0 / (0.4 + 0.6 * (1.0 - p))
        };
        assert!((f.scale(70, 0, 14.0, 0.5) - widen(14.0)).abs() < 1e-5);
        assert!((f.scale(70, 0, 15.0, 0.5) - 0.5 * widen(15.0)).abs() < 1e-5);
        assert_eq!(f.scale(70, 0, 16.0, 0.5), 0.0);
        // The cover (the mean scale over the chunk's blades, as drawn by either level)
        // stays near 1 across the band.
        for k in 0..=20 {
            let d = 10.0 + k as f32 * 0.5;
            let cover: f32 = (0..100u32)
                .map(|i| {
                    let u = seed::unit(seed::draw(seed::hash(i), channel::LOD));
                    f.scale(i, 0, d, u) + f.scale(i, 1, d, u)
                })
                .sum::<f32>()
                / 100.0;
            assert!((0.8..1.2).contains(&cover), "cover {cover} at {d}");
        }
    }

    #[test]
    fn the_fade_takes_each_blade_at_its_own_distance_and_none_grows() {
        let f = fades(None, Some((30.0, 40.0)));
        for i in 0..200 {
            let u = seed::unit(seed::draw(seed::hash(i), channel::LOD));
            let mut last = f32::INFINITY;
            for k in 0..=120 {
                let d = 25.0 + k as f32 * 0.125;
                let s = f.scale(i, 0, d, u);
                assert!(
                    (0.0..=1.0).contains(&s) && s <= last,
                    "blade {i} at {d}: {s}"
                );
                last = s;
            }
            assert_eq!(f.scale(i, 0, 29.9, u), 1.0);
            assert_eq!(f.scale(i, 0, 40.0, u), 0.0);
            // No level but the near one without a LOD.
            assert_eq!(f.scale(i, 1, 20.0, u), 0.0);
        }
    }
}
