//! Quality a player chooses: [`FieldQuality`] on a field scales what the field costs
//! (its density, segments, levels of detail, distances and shadows) from the values it
//! was given, which are its [`High`](FieldQuality::High) tier; on a camera, it draws
//! every field at that tier's distances for that camera alone.

use bevy::prelude::*;

use crate::field::cameras::FieldCamera;
use crate::field::component::{FieldShadows, GrassField};

/// A field's quality tier, for a game's graphics menu. On a [`GrassField`]'s entity it
/// scales the field's own values, which are its `High` tier, as [`tier`](Self::tier)
/// says; on a camera it draws every field at the tier's distances for that camera
/// (its [`FieldCamera::detail`], as [`camera_detail`](Self::camera_detail) says).
///
/// The field keeps the values it was given: a style applied, or a value the panel or the
/// game sets while a tier holds, is taken as the `High` value the tier scales (a value
/// set to what the tier shows is kept as shown). Removing the component gives the field
/// its own values back.
#[derive(Component, Reflect, Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[reflect(Component, Default, Debug, PartialEq, Hash)]
pub enum FieldQuality {
    /// The cheapest: 40% of the blades, half the segments (a far level of one), half
    /// the distances, no shadows.
    Low,
    /// 65% of the blades, two thirds of the segments, three quarters of the distances,
    /// shadows near the camera alone.
    Medium,
    /// The field as it was given.
    #[default]
    High,
    /// Every blade, the distances half as far again, shadows half as far again.
    Ultra,
}

/// What a [`FieldQuality`] tier does to a field's values ([`FieldQuality::tier`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QualityTier {
    /// The share of the field's density kept, in (0, 1].
    pub density: f32,
    /// The share of its segments kept (rounded up, at least 1), in (0, 1].
    pub segments: f32,
    /// The factor its distances are multiplied by: the level of detail's distance and
    /// margin, the fade's start and length, and a `FieldShadows::Near` distance.
    pub distance: f32,
    /// The most segments the far level of detail keeps (`u32::MAX`: as given).
    pub far_segments: u32,
    /// The shadows the tier allows: `Off` takes them away, `Near(d)` casts no farther than
    /// `d` (scaled by [`distance`](Self::distance) like any other), `Full` keeps them.
    pub shadows: FieldShadows,
}

/// The distance a `Medium` field's shadows reach at most where the field casts in full.
pub const MEDIUM_SHADOW_DISTANCE: f32 = 12.0;

impl FieldQuality {
    /// Every tier, cheapest first.
    pub const ALL: [Self; 4] = [Self::Low, Self::Medium, Self::High, Self::Ultra];

    /// The tier's lower-case name, as `--quality` and the panel spell it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Low => "low",
            Self::Medium => "medium",
            Self::High => "high",
            Self::Ultra => "ultra",
        }
    }

    /// The tier named `name` (`low`, `medium`, `high` or `ultra`, any case).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|q| q.name().eq_ignore_ascii_case(name))
    }

    /// What the tier does to a field's values.
    pub fn tier(self) -> QualityTier {
        match self {
            Self::Low => QualityTier {
                density: 0.4,
                segments: 0.5,
                distance: 0.5,
                far_segments: 1,
                shadows: FieldShadows::Off,
            },
            Self::Medium => QualityTier {
                density: 0.65,
                segments: 2.0 / 3.0,
                distance: 0.75,
                far_segments: 2,
                shadows: FieldShadows::Near(MEDIUM_SHADOW_DISTANCE),
            },
            Self::High => QualityTier {
                density: 1.0,
                segments: 1.0,
                distance: 1.0,
                far_segments: u32::MAX,
                shadows: FieldShadows::Full,
            },
            Self::Ultra => QualityTier {
                density: 1.0,
                segments: 1.0,
                distance: 1.5,
                far_segments: u32::MAX,
                shadows: FieldShadows::Full,
            },
        }
    }

    /// The detail a camera with this tier draws the fields at: the tier's distance
    /// factor, at most 1 (a camera draws no farther than the fields' own distances).
    pub fn camera_detail(self) -> f32 {
        self.tier().distance.min(1.0)
    }

    /// `field` (its `High` values) at this tier.
    pub fn apply(self, field: &GrassField) -> GrassField {
        let t = self.tier();
        let mut out = field.clone();
        out.spec.density = field.spec.density * t.density;
        out.spec.segments = scaled_segments(field.spec.segments, t.segments);
        out.lod = field.lod.map(|mut lod| {
            lod.distance *= t.distance;
            lod.margin *= t.distance;
            lod.segments = lod
                .segments
                .min(t.far_segments)
                .min(out.spec.segments)
                .max(1);
            lod
        });
        out.fade_start = field.fade_start.map(|f| f * t.distance);
        out.fade_distance = field.fade_distance * t.distance;
        out.shadows = match (field.shadows, t.shadows) {
            (FieldShadows::Off, _) | (_, FieldShadows::Off) => FieldShadows::Off,
            (FieldShadows::Near(d), FieldShadows::Near(most)) => {
                FieldShadows::Near(d.min(most) * t.distance)
            }
            (FieldShadows::Near(d), FieldShadows::Full) => FieldShadows::Near(d * t.distance),
            (FieldShadows::Full, FieldShadows::Near(most)) => FieldShadows::Near(most * t.distance),
            (FieldShadows::Full, FieldShadows::Full) => FieldShadows::Full,
        };
        out
    }

    /// The `High` values of a field that `seen` shows at this tier, where `applied` is
    /// what the tier last made of `authored`: each value the tier scales that is as the
    /// tier made it is the authored one; one set since is taken back through the tier
    /// (a density set to 100 at `Low` is 250 authored), so the field shows what was set.
    fn authored_from(
        self,
        authored: &GrassField,
        applied: &GrassField,
        seen: &GrassField,
    ) -> GrassField {
        let t = self.tier();
        let mut out = seen.clone();
        out.spec.density = if seen.spec.density == applied.spec.density {
            authored.spec.density
        } else {
            seen.spec.density / t.density
        };
        if seen.spec.segments == applied.spec.segments {
            out.spec.segments = authored.spec.segments;
        }
        out.lod = if seen.lod == applied.lod {
            authored.lod
        } else {
            seen.lod.map(|mut lod| {
                lod.distance /= t.distance;
                lod.margin /= t.distance;
                lod
            })
        };
        out.fade_start = if seen.fade_start == applied.fade_start {
            authored.fade_start
        } else {
            seen.fade_start.map(|f| f / t.distance)
        };
        out.fade_distance = if seen.fade_distance == applied.fade_distance {
            authored.fade_distance
        } else {
            seen.fade_distance / t.distance
        };
        out.shadows = if seen.shadows == applied.shadows {
            authored.shadows
        } else {
            match seen.shadows {
                FieldShadows::Near(d) => FieldShadows::Near(d / t.distance),
                other => other,
            }
        };
        out
    }
}

/// `segments` × `share`, rounded up, at least 1.
fn scaled_segments(segments: u32, share: f32) -> u32 {
    ((segments as f32 * share).ceil() as u32).clamp(1, segments.max(1))
}

/// A field's own values under its [`FieldQuality`], and what the tier last made of them.
#[derive(Component, Clone, Debug)]
pub(crate) struct QualityBase {
    /// The field's `High` values.
    pub(crate) authored: GrassField,
    /// What the tier made of them, as last written to the field.
    pub(crate) applied: GrassField,
}

/// Gives each field with a [`FieldQuality`] its tier's values, when the tier or the field
/// changes; gives a field whose tier was taken away its own values back.
pub(crate) fn apply_field_quality(
    mut commands: Commands,
    mut fields: Query<(
        Entity,
        &mut GrassField,
        Ref<FieldQuality>,
        Option<&mut QualityBase>,
    )>,
    mut removed: RemovedComponents<FieldQuality>,
    mut bases: Query<(&mut GrassField, &QualityBase), Without<FieldQuality>>,
) {
    for entity in removed.read() {
        if let Ok((mut field, base)) = bases.get_mut(entity) {
            let own = base.authored_for(&field);
            if *field != own {
                *field = own;
            }
            commands.entity(entity).remove::<QualityBase>();
        }
    }
    for (entity, mut field, quality, base) in &mut fields {
        if !(field.is_changed() || quality.is_changed()) {
            continue;
        }
        let tier_changed = quality.is_changed();
        let quality = *quality;
        match base {
            Some(mut base) => {
                if *field == base.applied && !tier_changed {
                    continue;
                }
                if *field != base.applied {
                    base.authored = quality.authored_from(&base.authored, &base.applied, &field);
                }
                let want = quality.apply(&base.authored);
                if *field != want {
                    *field = want.clone();
                }
                base.applied = want;
            }
            None => {
                let want = quality.apply(&field);
                commands.entity(entity).insert(QualityBase {
                    authored: field.clone(),
                    applied: want.clone(),
                });
                if *field != want {
                    *field = want;
                }
            }
        }
    }
}

impl QualityBase {
    /// The field's own values, with what was set since the tier last wrote it kept.
    fn authored_for(&self, seen: &GrassField) -> GrassField {
        if *seen == self.applied {
            self.authored.clone()
        } else {
            seen.clone()
        }
    }
}

/// The cameras whose [`FieldQuality`] changed.
type ChangedCameraQuality<'w, 's> = Query<
    'w,
    's,
    (Entity, &'static FieldQuality, Option<&'static FieldCamera>),
    (With<Camera>, Changed<FieldQuality>),
>;

/// Gives each camera with a [`FieldQuality`] its tier's [`FieldCamera`] detail.
pub(crate) fn apply_camera_quality(mut commands: Commands, cameras: ChangedCameraQuality) {
    for (entity, quality, camera) in &cameras {
        let want = FieldCamera {
            detail: quality.camera_detail(),
        };
        if camera != Some(&want) {
            commands.entity(entity).insert(want);
        }
    }
}
