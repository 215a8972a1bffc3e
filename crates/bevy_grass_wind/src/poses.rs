//! The pose systems: take in changed blades, then write every pose that needs it, in
//! parallel, eight blades at a time.

use std::sync::Arc;

use bevy::ecs::change_detection::{ContiguousMut, ContiguousRef, Tick};
use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use bevy::tasks::ComputeTaskPool;
use grass_wind::batch::{LANES, PoseLanes, influence_coefficients};
use grass_wind::{BendPlane, Influence};

use crate::blade::Blade;
use crate::frame::{WindFrame, prepare_blade};
use crate::pose::{BladePose, begin_pose, pose_blade, pose_trampled};
use crate::settings::Solver;
use crate::trample::{TrampleMap, TrampleSettings};

/// The trample map as the poses of a tick read it.
#[derive(Clone, Copy)]
struct Trample<'a> {
    map: &'a TrampleMap,
    flatten: f32,
    /// The map changed this tick: every pose is written again.
    changed: bool,
}

/// A key for the influence coefficients shared by blades of the same curve and N.
#[derive(PartialEq, Eq, Hash, Clone, Copy)]
pub(crate) struct CurveKey(u8, u32, u32);

fn curve_key(influence: Influence, segments: u32) -> CurveKey {
    match influence {
        Influence::Linear => CurveKey(0, 0, segments),
        Influence::Power(p) => CurveKey(1, p.to_bits(), segments),
        Influence::PowerPlusLinear(p) => CurveKey(2, p.to_bits(), segments),
    }
}

/// Checks every new or changed blade once, reports a fault once, and caches what the
/// solvers need of it (the influence coefficients shared by blades of a curve and N).
pub(crate) fn prepare_blades(
    mut blades: Query<(Entity, &Blade, &mut BladePose), Changed<Blade>>,
    mut coefficients: Local<HashMap<CurveKey, Arc<[f32]>>>,
) {
    for (entity, blade, mut pose) in &mut blades {
        let before = pose.cold.fault.clone();
        prepare_blade(blade, &mut pose, |influence, n| {
            coefficients
                .entry(curve_key(influence, n))
                .or_insert_with(|| influence_coefficients(influence, n).into())
                .clone()
        });
        if let Some(fault) = &pose.cold.fault
            && before.as_ref() != Some(fault)
        {
            warn!("Blade on {entity}: {fault}");
        }
    }
}

/// Writes every blade's pose that needs it, in parallel, in place.
///
/// Each table's blades are cut into chunks, one task each; within a chunk, runs of
/// [`LANES`] neighbours of the same curve and N are posed together by the lanes kernel
/// ([`PoseLanes`]), which gives each the bits it would get alone.
pub(crate) fn update_poses(
    frame: Res<WindFrame>,
    map: Option<Res<TrampleMap>>,
    settings: Option<Res<TrampleSettings>>,
    mut blades: Query<(Entity, Ref<GlobalTransform>, &mut BladePose), With<Blade>>,
) {
    let frame = &*frame;
    let trample = map.as_ref().map(|map| Trample {
        map,
        flatten: map.cells.params().flatten,
        changed: map.is_changed() || settings.as_ref().is_some_and(|s| s.is_changed()),
    });
    let trample = trample.as_ref();
    let Ok(tables) = blades.contiguous_iter_mut() else {
        // Blade, BladePose and GlobalTransform are all table components, so their
        // query is always contiguous.
        warn_once!("bevy_grass_wind: the blades' query is not contiguous; no pose is written");
        return;
    };
    let pool = ComputeTaskPool::get();
    let tasks = pool.thread_num().max(1);
    for (entities, transforms, poses) in tables {
        let (transforms, moved) = ContiguousRef::split(transforms);
        let (poses, mut ticks) = ContiguousMut::bypass_change_detection_split(poses);
        let (last_run, this_run) = (moved.last_run(), moved.this_run());
        let rows = Rows {
            entities,
            transforms,
            moved: moved.changed(),
            last_run,
            this_run,
        };
        let changed = ticks.changed_mut();
        let chunk = chunk_rows(entities.len(), tasks);
        if chunk >= entities.len() {
            pose_rows(frame, trample, &rows, 0, poses, changed);
        } else {
            pool.scope(|scope| {
                let rows = &rows;
                for (k, (poses, changed)) in poses
                    .chunks_mut(chunk)
                    .zip(changed.chunks_mut(chunk))
                    .enumerate()
                {
                    scope.spawn(async move {
                        pose_rows(frame, trample, rows, k * chunk, poses, changed)
                    });
                }
            });
        }
        // With `track_location`, the poses written this tick name this system.
        if ticks.changed_by().into_option().is_some() {
            let location = std::panic::Location::caller();
            for i in 0..entities.len() {
                if ticks.changed()[i] == this_run
                    && let Some(by) = ticks.changed_by_mut().into_option()
                {
                    by[i] = location;
                }
            }
        }
    }
}

/// The blades' rows of one table, read-only.
struct Rows<'a> {
    entities: &'a [Entity],
    transforms: &'a [GlobalTransform],
    /// The transforms' change ticks.
    moved: &'a [Tick],
    last_run: Tick,
    this_run: Tick,
}

/// Rows a task takes: a few tasks a thread, whole runs of lanes, not too small to pay
/// for a task.
fn chunk_rows(rows: usize, tasks: usize) -> usize {
    const MIN_ROWS: usize = 1024;
    if tasks <= 1 {
        return rows.max(1);
    }
    rows.div_ceil(tasks * 4)
        .max(MIN_ROWS)
        .next_multiple_of(LANES)
}

/// What a blade's row needs after [`prepare_row`].
enum Next {
    /// Nothing: its pose is current.
    Skip,
    /// Its pose is written.
    Written,
    /// The fast solver, under this wind.
    Lane(Vec3),
}

/// Poses rows `first ..` of `rows` (`poses` and `changed` are theirs): each window of
/// [`LANES`] rows by the lanes kernel, a group of the same coefficients at a time.
fn pose_rows(
    frame: &WindFrame,
    trample: Option<&Trample>,
    rows: &Rows,
    first: usize,
    poses: &mut [BladePose],
    changed: &mut [Tick],
) {
    let mut lanes = PoseLanes::new();
    for (w, (window, changed)) in poses
        .chunks_mut(LANES)
        .zip(changed.chunks_mut(LANES))
        .enumerate()
    {
        let base = first + w * LANES;
        // Rows of the window waiting for the lanes kernel, a bit each.
        let mut pending = 0u32;
        let mut winds = [Vec3::ZERO; LANES];
        for (j, (pose, changed)) in window.iter_mut().zip(changed.iter_mut()).enumerate() {
            let r = base + j;
            let moved = rows.moved[r].is_newer_than(rows.last_run, rows.this_run);
            match prepare_row(
                rows.entities[r],
                &rows.transforms[r],
                moved,
                pose,
                frame,
                trample,
            ) {
                Next::Skip => continue,
                Next::Written => {}
                Next::Lane(wind) => {
                    pending |= 1 << j;
                    winds[j] = wind;
                }
            }
            *changed = rows.this_run;
        }
        // A pass per curve and N among them: one, nearly always.
        while pending != 0 {
            lanes.clear();
            let mut outputs: [Option<&mut Vec<Vec3>>; LANES] = Default::default();
            // The first waiting blade's coefficients, which every blade of the pass shares
            // (borrowed, not cloned: an `Arc` count bumped by every task would be one
            // contended cache line).
            let mut coefficients: Option<&Arc<[f32]>> = None;
            for (j, pose) in window.iter_mut().enumerate() {
                if pending & (1 << j) == 0 {
                    continue;
                }
                let fits = match (&pose.cache, coefficients) {
                    (None, _) => {
                        // Nothing to pose (prepare_row does not hand these out).
                        pending &= !(1 << j);
                        continue;
                    }
                    (Some(_), None) => true,
                    (Some(cache), Some(c)) => Arc::ptr_eq(cache.fast.coefficients(), c),
                };
                if !fits {
                    continue;
                }
                pending &= !(1 << j);
                let Some(wind) = begin_pose(pose, winds[j], Solver::Fast, frame.time) else {
                    continue;
                };
                let BladePose {
                    joints,
                    cache: Some(cache),
                    ..
                } = pose
                else {
                    continue;
                };
                lanes.push(&cache.fast, cache.root, cache.up, cache.x_axis, wind);
                outputs[lanes.len() - 1] = Some(joints);
                coefficients.get_or_insert(cache.fast.coefficients());
            }
            let Some(coefficients) = coefficients else {
                continue;
            };
            lanes.pose(coefficients, |first, block| {
                for (lane, joints) in outputs.iter_mut().flatten().enumerate() {
                    let joints = &mut joints[first + 1..][..block.len()];
                    for (joint, segment) in joints.iter_mut().zip(block) {
                        *joint = segment.end(lane);
                    }
                }
            });
        }
    }
}

/// Brings a blade's cache up to its transform when it moved, and says whether its pose
/// needs writing; writes it when it is not for the lanes.
fn prepare_row(
    entity: Entity,
    transform: &GlobalTransform,
    transform_changed: bool,
    pose: &mut BladePose,
    frame: &WindFrame,
    trample: Option<&Trample>,
) -> Next {
    let moved = transform_changed || pose.generation == 0;
    let retrample = trample.is_some_and(|t| t.changed);
    // Nothing changed, or the transform is still not finite (marked u64::MAX).
    if !moved
        && (pose.generation == u64::MAX || (pose.generation == frame.generation && !retrample))
    {
        return Next::Skip;
    }
    if moved {
        let (_, rotation, root) = transform.to_scale_rotation_translation();
        if !(root.is_finite() && rotation.is_finite()) {
            if pose.generation != u64::MAX {
                warn!("Blade on {entity}: its GlobalTransform is not finite; it has no pose");
            }
            pose.joints.clear();
            pose.reset_segments();
            pose.bend = Vec3::ZERO;
            pose.generation = u64::MAX;
            return Next::Written;
        }
        if let Some(cache) = &mut pose.cache {
            cache.root = root;
            (cache.up, cache.x_axis) = BendPlane::axes(rotation);
            pose.cold.rotation = rotation;
        } else {
            pose.joints.clear();
            pose.joints.push(root);
            pose.reset_segments();
        }
    }
    pose.generation = frame.generation;
    let Some(cache) = &pose.cache else {
        return Next::Written;
    };
    let root = cache.root;
    let wind = frame
        .uniform
        .unwrap_or_else(|| frame.winds.vector_at(root, frame.time));
    if let Some(trample) = trample
        && !trample.map.is_empty()
    {
        let (a, share) = trample.map.cells.sample(root, frame.time);
        if a != Vec3::ZERO || share != 1.0 {
            pose_trampled(pose, wind, a, share, trample.flatten, frame.time);
            return Next::Written;
        }
    }
    match frame.solver {
        Solver::Fast => Next::Lane(wind),
        Solver::Reference => {
            pose_blade(pose, wind, Solver::Reference, frame.time);
            Next::Written
        }
    }
}
