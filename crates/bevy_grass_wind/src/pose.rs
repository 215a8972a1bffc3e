//! [`BladePose`]: a blade's joints and segments in world space, written by the plugin;
//! what the solvers keep of a blade between ticks; and the one-blade solve.

use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock, PoisonError};

use bevy::prelude::*;
use grass_wind::batch::FastBlade;
use grass_wind::{BendPlane, BladeShape, Influence, ModelError};

use crate::settings::Solver;

/// Why a blade is left standing straight: a value out of range (see
/// [`Blade::shape`](crate::Blade::shape)).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BladeFault {
    /// A value is out of range; the blade stands straight at its height in its segments.
    #[error("{0}; it is left standing straight")]
    Straight(ModelError),
    /// Its height or segments are out of range: it has no pose but its root.
    #[error("{0}; it has no pose but its root")]
    RootOnly(ModelError),
}

impl BladeFault {
    /// The value that was out of range.
    pub fn error(&self) -> &ModelError {
        match self {
            BladeFault::Straight(e) | BladeFault::RootOnly(e) => e,
        }
    }
}

/// A blade's pose, written by the plugin every tick: its joints and segments in world
/// space. Spawned with every [`Blade`](crate::Blade), empty until the first tick.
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
    /// Whether a trample or a cut shaped the joints: the segments then follow the joints
    /// themselves, not one bending plane.
    #[reflect(ignore)]
    pub(crate) trampled: bool,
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
    pub(crate) fault: Option<BladeFault>,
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
            if self.trampled {
                out.extend((0..self.segment_count()).filter_map(|i| self.segment(i)));
            } else if let Some(cache) = &self.cache {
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
        if self.trampled {
            // Turned from the blade's up axis onto the segment.
            let (start, end) = (self.joints[i], self.joints[i + 1]);
            let along = (end - start).normalize_or(cache.up);
            return Some(Transform {
                translation: start,
                rotation: Quat::from_rotation_arc(cache.up, along) * self.cold.rotation,
                scale: Vec3::ONE,
            });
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
                let kb = cache.fast.stiffness() * plane.bend as f32;
                let (sin, cos) = grass_wind::batch::segment_step(cache.fast.coefficients()[i], kb);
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
    pub fn fault(&self) -> Option<&BladeFault> {
        self.cold.fault.as_ref()
    }

    /// The blade's own X axis in world space (unit): the axis its ribbon is drawn
    /// across. `+X` before the first tick.
    pub fn x_axis(&self) -> Vec3 {
        self.cache.as_ref().map_or(Vec3::X, |c| c.x_axis)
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

/// Fills the pose's cache from a blade's checked shape: the shape (on an error, the
/// straight one `straight` gives, if the blade's height and segments allow one) and its
/// fast-solver constants.
pub(crate) fn prepare(
    pose: &mut BladePose,
    checked: Result<BladeShape, ModelError>,
    straight: impl FnOnce() -> Option<BladeShape>,
    coefficients: impl FnOnce(Influence, u32) -> Arc<[f32]>,
) {
    let (shape, straight) = match checked {
        Ok(shape) => {
            pose.cold.fault = None;
            (Some(shape), false)
        }
        Err(e) => {
            let shape = straight();
            pose.cold.fault = Some(if shape.is_some() {
                BladeFault::Straight(e)
            } else {
                BladeFault::RootOnly(e)
            });
            (shape, true)
        }
    };
    pose.cache = shape.as_ref().map(|shape| PoseCache {
        fast: FastBlade::with_coefficients(
            shape,
            coefficients(shape.influence(), shape.segments()),
        ),
        straight,
        root: Vec3::ZERO,
        up: Vec3::Y,
        x_axis: Vec3::X,
    });
    pose.cold.shape = shape;
    pose.cold.rotation = Quat::IDENTITY;
    pose.generation = 0;
}

/// Readies a pose to be written for `time` under `wind`: its vectors sized, its root
/// and bend set. Returns the wind the blade feels (none for a faulty one), or `None`
/// for a blade with no shape to pose.
pub(crate) fn begin_pose(
    pose: &mut BladePose,
    wind: Vec3,
    solver: Solver,
    time: f64,
) -> Option<Vec3> {
    pose.time = time;
    pose.solver = solver;
    pose.trampled = false;
    pose.reset_segments();
    let BladePose {
        joints,
        bend,
        cache,
        ..
    } = pose;
    let Some(cache) = cache else {
        *bend = Vec3::ZERO;
        return None;
    };
    let wind = if cache.straight { Vec3::ZERO } else { wind };
    *bend = wind;
    let n = cache.fast.segments();
    joints.resize(n + 1, Vec3::ZERO);
    joints[0] = cache.root;
    Some(wind)
}

/// One blade's pose from its cache (root, axes, constants), written into `pose` (its
/// vectors reused).
pub(crate) fn pose_blade(pose: &mut BladePose, wind: Vec3, solver: Solver, time: f64) {
    let Some(wind) = begin_pose(pose, wind, solver, time) else {
        return;
    };
    let BladePose {
        joints,
        cache: Some(cache),
        cold,
        ..
    } = pose
    else {
        return;
    };
    let plane = cache.plane(wind);
    let mut emit = |i: usize, end: Vec3, _step: Vec2| {
        joints[i + 1] = end;
    };
    match (solver, &cold.shape) {
        (Solver::Reference, Some(shape)) => {
            shape.reference_world_pose_with(cache.root, &plane, &mut emit);
        }
        _ => cache.fast.world_pose_with(cache.root, &plane, emit),
    }
}

/// One blade's pose under the wind and a trample (docs/model.md's β⃗_i): `trample` is a⃗ at its
/// root, `share` the height share h, `flatten` λ. In `f64`, whatever the solver. A faulty
/// blade stays straight.
pub(crate) fn pose_trampled(
    pose: &mut BladePose,
    wind: Vec3,
    trample: Vec3,
    share: f32,
    flatten: f32,
    time: f64,
) {
    let straight = pose.cache.as_ref().is_none_or(|c| c.straight) || pose.cold.shape.is_none();
    if straight {
        return pose_blade(pose, wind, Solver::Reference, time);
    }
    let Some(wind) = begin_pose(pose, wind, Solver::Reference, time) else {
        return;
    };
    let BladePose {
        joints,
        cache: Some(cache),
        cold,
        trampled,
        ..
    } = pose
    else {
        return;
    };
    let Some(shape) = &cold.shape else {
        return;
    };
    *trampled = true;
    grass_wind::trample::trampled_joints(
        shape,
        cache.root,
        cache.up,
        wind,
        trample,
        share,
        flatten,
        |i, end, _| joints[i + 1] = end,
    );
}
