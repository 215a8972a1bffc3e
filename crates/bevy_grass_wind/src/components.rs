//! The components a game spawns ([`Blade`], [`Wind`], [`BladeAttachment`]) and the one
//! the plugin writes ([`BladePose`]).

use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, OnceLock, PoisonError};

use bevy::prelude::*;
use grass_wind::{BendPlane, BladeShape, Influence, ModelError, WindModel};

use crate::systems::Solver;

/// A blade of grass rooted at its entity's position, standing along its entity's up axis
/// (the `GlobalTransform`'s Y).
///
/// Its fields may be changed at any time; the pose follows on the next tick. A blade
/// whose values are out of range is reported once with `warn!` and left standing
/// straight (see [`Blade::shape`] for the limits).
///
/// Height is in world units: the entity's scale does not stretch the blade.
#[derive(Component, Reflect, Clone, Debug, PartialEq)]
#[reflect(Component, Default, Debug, PartialEq)]
#[require(BladePose, Transform)]
pub struct Blade {
    /// H: the blade's height, finite and > 0.
    pub height: f32,
    /// N: its number of segments, from 1 to [`grass_wind::MAX_SEGMENTS`].
    pub segments: u32,
    /// How strongly the wind bends it at each height.
    pub influence: Influence,
    /// k ∈ (0, 1]: scales every angle (1 bends as the model does; lower is stiffer).
    pub stiffness: f32,
}

impl Default for Blade {
    fn default() -> Self {
        Self::new(1.0, 8)
    }
}

impl Blade {
    /// A blade of `height` in `segments`, with linear influence and stiffness 1.
    pub fn new(height: f32, segments: u32) -> Self {
        Self {
            height,
            segments,
            influence: Influence::Linear,
            stiffness: 1.0,
        }
    }

    /// The same blade with another influence curve.
    pub fn with_influence(mut self, influence: Influence) -> Self {
        self.influence = influence;
        self
    }

    /// The same blade with stiffness `k`.
    pub fn with_stiffness(mut self, stiffness: f32) -> Self {
        self.stiffness = stiffness;
        self
    }

    /// The blade's values, checked: the error names the field, the value and the limit.
    pub fn shape(&self) -> Result<BladeShape, ModelError> {
        BladeShape::from_parts(self.height, self.segments, self.influence, self.stiffness)
    }
}

/// A wind: the model's ω(t) placed in the world ([`WindModel`], whose fields it derefs
/// to). `Wind::default()` is the model exactly: direction +X, strength 1, the seed's two
/// layers, no spatial wave, blowing everywhere.
///
/// With a [`region`](WindModel::region) it is a local wind centred on its entity's
/// position (a fan, a blast, a rotor's downwash); without one its position is unused.
/// Several winds add as vectors. With no `Wind` at all, blades stand straight.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_grass_wind::{Wind, WindRegion};
///
/// let mut gust = Wind::default();
/// gust.direction = Vec3::Z;
/// gust.strength = 0.5;
/// gust.wave_speed = 6.0;
/// let fan = Wind::steady(0.8).with_region(WindRegion::sphere(3.0, 1.0));
/// assert!(fan.region.is_some());
/// ```
#[derive(Component, Reflect, Clone, Debug, Default, PartialEq, Deref, DerefMut)]
#[reflect(Component, Default, Debug, PartialEq)]
#[require(Transform)]
pub struct Wind(pub WindModel);

impl Wind {
    /// A wind of these settings.
    pub fn new(model: WindModel) -> Self {
        Self(model)
    }

    /// A steady wind of `mean` ∈ [−1, 1] with no gusts: a fan, a blast.
    pub fn steady(mean: f64) -> Self {
        Self(
            WindModel::default()
                .with_noise(grass_wind::WindNoise::none())
                .with_mean(mean),
        )
    }

    /// The same wind confined to `region` (around the entity's position).
    pub fn with_region(self, region: grass_wind::WindRegion) -> Self {
        Self(self.0.with_region(region))
    }

    /// The same wind blowing toward `direction` (horizontal).
    pub fn with_direction(self, direction: Vec3) -> Self {
        Self(self.0.with_direction(direction))
    }

    /// The same wind with strength `s` ∈ [0, 1].
    pub fn with_strength(self, strength: f64) -> Self {
        Self(self.0.with_strength(strength))
    }

    /// The same wind with spatial waves of speed `c` (world units per second).
    pub fn with_wave_speed(self, wave_speed: f64) -> Self {
        Self(self.0.with_wave_speed(wave_speed))
    }
}

impl From<WindModel> for Wind {
    fn from(model: WindModel) -> Self {
        Self(model)
    }
}

/// A blade's pose, written by the plugin every tick: its joints and segments in world
/// space. Spawned with every [`Blade`], empty until the first tick.
///
/// The joints are written every tick; the segments' transforms are derived from them
/// the first time [`segments`](Self::segments) is called after a tick (and kept until
/// the next), so a game that reads only joints does not pay for them.
#[derive(Component, Reflect, Clone, Debug, Default, PartialEq)]
#[reflect(Component, Default, Debug)]
pub struct BladePose {
    pub(crate) joints: Vec<Vec3>,
    /// The solver the joints came from: the segments' steps (sin α, cos α) are made
    /// again from it when asked for, not stored.
    #[reflect(ignore)]
    pub(crate) solver: Solver,
    pub(crate) bend: Vec3,
    pub(crate) time: f64,
    /// What the solvers need of the blade, cached when it changes.
    #[reflect(ignore)]
    pub(crate) cache: Option<PoseCache>,
    /// The `WindFrame` generation this pose was computed for (0: never).
    #[reflect(ignore)]
    pub(crate) generation: u64,
    /// Whether `cold.segments` holds transforms made since the last tick: the one thing
    /// of `cold` a tick looks at, kept here so the tick does not read the box.
    #[reflect(ignore)]
    pub(crate) segments_made: SegmentsMade,
    /// What a tick does not touch, out of the component so a tick streams fewer bytes
    /// per blade.
    #[reflect(ignore)]
    pub(crate) cold: Box<ColdPose>,
}

/// The parts of a [`BladePose`] a tick does not touch.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct ColdPose {
    /// Why the blade is left straight.
    pub(crate) fault: Option<String>,
    pub(crate) segments: LazySegments,
    /// The blade's shape (the straight one a faulty blade keeps), with the cache.
    pub(crate) shape: Option<BladeShape>,
    /// The blade's rotation, set with the cache's axes.
    pub(crate) rotation: Quat,
}

/// Set when segment transforms are made (through `&self`), cleared by the next tick.
#[derive(Default)]
pub(crate) struct SegmentsMade(AtomicBool);

impl Clone for SegmentsMade {
    fn clone(&self) -> Self {
        // A clone's segments are made again (see `LazySegments`).
        Self::default()
    }
}

impl PartialEq for SegmentsMade {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl fmt::Debug for SegmentsMade {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("SegmentsMade")
    }
}

/// Segment transforms made on first use after a tick; the buffer is kept for reuse, so
/// steady state allocates nothing.
#[derive(Default)]
pub(crate) struct LazySegments {
    made: OnceLock<Vec<Transform>>,
    spare: Mutex<Vec<Transform>>,
}

impl LazySegments {
    /// Forgets the transforms made for the last tick (keeping their buffer).
    pub(crate) fn reset(&mut self) {
        if let Some(made) = self.made.take() {
            *self.spare.get_mut().unwrap_or_else(PoisonError::into_inner) = made;
        }
    }

    fn get_or_make(&self, make: impl FnOnce(&mut Vec<Transform>)) -> &[Transform] {
        self.made.get_or_init(|| {
            let mut buffer =
                std::mem::take(&mut *self.spare.lock().unwrap_or_else(PoisonError::into_inner));
            buffer.clear();
            make(&mut buffer);
            buffer
        })
    }
}

impl Clone for LazySegments {
    fn clone(&self) -> Self {
        // Derived data: a clone makes its own on first use.
        Self::default()
    }
}

impl PartialEq for LazySegments {
    fn eq(&self, _: &Self) -> bool {
        // Derived from the joints, bend and cache, which the pose compares.
        true
    }
}

impl fmt::Debug for LazySegments {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("LazySegments")
    }
}

impl BladePose {
    /// Forgets the segment transforms of the last tick, if any were made.
    #[inline]
    pub(crate) fn reset_segments(&mut self) {
        if *self.segments_made.0.get_mut() {
            self.cold.segments.reset();
            *self.segments_made.0.get_mut() = false;
        }
    }

    /// The N + 1 joints in world space; `joints()[0]` is the root.
    pub fn joints(&self) -> &[Vec3] {
        &self.joints
    }

    /// One transform per segment, in world space: at the segment's start joint, its
    /// local +Y along the segment (the blade's own rotation turned in the bending
    /// plane), scale 1.
    pub fn segments(&self) -> &[Transform] {
        self.segments_made.0.store(true, Ordering::Relaxed);
        self.cold.segments.get_or_make(|out| {
            if let Some(cache) = &self.cache {
                let plane = cache.plane(self.bend);
                out.extend(
                    self.joints
                        .iter()
                        .take(self.segment_count())
                        .enumerate()
                        .map(|(i, &start)| {
                            let step = self.step(cache, &plane, i);
                            segment_transform(&plane, self.cold.rotation, start, step)
                        }),
                );
            }
        })
    }

    /// Segment `i`'s transform (0 at the root), as in [`segments`](Self::segments),
    /// without making the others.
    pub fn segment(&self, i: usize) -> Option<Transform> {
        let cache = self.cache.as_ref()?;
        if i >= self.segment_count() {
            return None;
        }
        let plane = cache.plane(self.bend);
        let step = self.step(cache, &plane, i);
        Some(segment_transform(
            &plane,
            self.cold.rotation,
            self.joints[i],
            step,
        ))
    }

    /// Segment `i`'s step (sin α, cos α) in `plane`, as the pose's solver computed it.
    fn step(&self, cache: &PoseCache, plane: &BendPlane, i: usize) -> Vec2 {
        match (self.solver, &self.cold.shape) {
            (Solver::Reference, Some(shape)) => {
                let (sin, cos) = shape.angle(i as u32 + 1, plane.bend).sin_cos();
                Vec2::new(sin as f32, cos as f32)
            }
            _ => {
                let kb = cache.fast.stiffness * plane.bend as f32;
                let (sin, cos) = grass_wind::batch::segment_step(cache.fast.coefficients[i], kb);
                Vec2::new(sin, cos)
            }
        }
    }

    /// The number of segments posed.
    pub fn segment_count(&self) -> usize {
        if self.cache.is_some() {
            self.joints.len().saturating_sub(1)
        } else {
            0
        }
    }

    /// The tip, the last joint (`None` before the first tick).
    pub fn tip(&self) -> Option<Vec3> {
        self.joints.last().copied()
    }

    /// The wind vector the blade felt (horizontal, length ≤ 1).
    pub fn bend(&self) -> Vec3 {
        self.bend
    }

    /// The time the pose was computed for.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Why the blade is left straight, when its values are out of range.
    pub fn fault(&self) -> Option<&str> {
        self.cold.fault.as_deref()
    }
}

fn segment_transform(plane: &BendPlane, rotation: Quat, start: Vec3, step: Vec2) -> Transform {
    Transform {
        translation: start,
        rotation: plane.segment_rotation(rotation, step),
        scale: Vec3::ONE,
    }
}

/// A blade's constants, computed when the blade or its transform changes.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PoseCache {
    pub(crate) fast: grass_wind::batch::FastBlade,
    /// A faulty blade stands straight whatever the wind.
    pub(crate) straight: bool,
    pub(crate) root: Vec3,
    pub(crate) up: Vec3,
    pub(crate) x_axis: Vec3,
}

impl PoseCache {
    /// The bending plane under the wind vector `wind`.
    #[inline]
    pub(crate) fn plane(&self, wind: Vec3) -> BendPlane {
        BendPlane::from_axes(self.up, self.x_axis, wind)
    }
}

/// Makes its entity follow a point on a blade's segment every tick: a flower on the tip,
/// a butterfly, a dew-drop emitter.
///
/// The plugin writes the entity's `Transform` and `GlobalTransform` in world space, so
/// the entity should have no parent. `offset` is applied in the segment's frame (its
/// local +Y along the segment).
#[derive(Component, Reflect, Clone, Debug, PartialEq)]
#[reflect(Component, Debug)]
#[require(Transform)]
pub struct BladeAttachment {
    /// The blade entity to follow.
    pub blade: Entity,
    /// The segment index, 0 for the one at the root; indices past the last segment mean
    /// the last.
    pub segment: u32,
    /// Where along the segment, 0 at its start joint, 1 at its end.
    pub along: f32,
    /// A transform relative to that point, in the segment's frame.
    pub offset: Transform,
}

impl BladeAttachment {
    /// Follow the tip of `blade`.
    pub fn tip(blade: Entity) -> Self {
        Self {
            blade,
            segment: u32::MAX,
            along: 1.0,
            offset: Transform::IDENTITY,
        }
    }

    /// Follow the start of segment `segment` of `blade`.
    pub fn segment(blade: Entity, segment: u32) -> Self {
        Self {
            blade,
            segment,
            along: 0.0,
            offset: Transform::IDENTITY,
        }
    }

    /// The same attachment, `along` the segment (0 start, 1 end).
    pub fn along(mut self, along: f32) -> Self {
        self.along = along;
        self
    }

    /// The same attachment with an offset in the segment's frame.
    pub fn with_offset(mut self, offset: Transform) -> Self {
        self.offset = offset;
        self
    }
}
