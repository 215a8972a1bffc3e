//! The plugin's systems, in [`GrassWindSystems`] order: the clock and the winds' tables,
//! every blade's pose (in parallel), then attachments.

use bevy::ecs::schedule::{InternedScheduleLabel, ScheduleLabel};
use std::sync::Arc;

use bevy::ecs::change_detection::{ContiguousMut, ContiguousRef, Tick};
use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use bevy::tasks::ComputeTaskPool;
use grass_wind::batch::{FastBlade, LANES, PoseLanes, influence_coefficients};
use grass_wind::{BendPlane, BladeShape, Influence, WindSet};

use crate::components::{Blade, BladeAttachment, BladePose, PoseCache, Wind};

/// Adds grass that bends in the wind: [`Blade`]s get a [`BladePose`] every tick from the
/// [`Wind`]s in the world.
///
/// By default the systems run in `PostUpdate`, after transform propagation, so a pose
/// uses the blade's transform of the same frame. [`GrassWindPlugin::new`] picks another
/// schedule.
#[derive(Debug, Clone)]
pub struct GrassWindPlugin {
    schedule: InternedScheduleLabel,
}

impl Default for GrassWindPlugin {
    fn default() -> Self {
        Self::new(PostUpdate)
    }
}

impl GrassWindPlugin {
    /// The plugin, its systems in `schedule`. Outside `PostUpdate` they are still ordered
    /// after [`TransformSystems::Propagate`] where that schedule has it; elsewhere a pose
    /// uses the blade's `GlobalTransform` as last propagated.
    pub fn new(schedule: impl ScheduleLabel) -> Self {
        Self {
            schedule: schedule.intern(),
        }
    }

    /// The schedule the systems run in.
    pub fn schedule(&self) -> InternedScheduleLabel {
        self.schedule
    }
}

impl Plugin for GrassWindPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<Blade>()
            .register_type::<Wind>()
            .register_type::<BladePose>()
            .register_type::<BladeAttachment>()
            .register_type::<GrassClock>()
            .register_type::<grass_wind::WindModel>()
            .register_type::<grass_wind::WindNoise>()
            .register_type::<grass_wind::NoiseLayer>()
            .register_type::<grass_wind::Influence>()
            .register_type::<grass_wind::WindRegion>()
            .register_type::<grass_wind::RegionShape>()
            .register_type::<GrassWindSettings>()
            .register_type::<Solver>()
            .init_resource::<GrassClock>()
            .init_resource::<GrassWindSettings>()
            .init_resource::<WindFrame>()
            .configure_sets(
                self.schedule,
                (
                    GrassWindSystems::Winds,
                    GrassWindSystems::Poses,
                    GrassWindSystems::Attachments,
                )
                    .chain()
                    .after(TransformSystems::Propagate),
            )
            .add_systems(
                self.schedule,
                (
                    update_wind_frame.in_set(GrassWindSystems::Winds),
                    (prepare_blades, update_poses)
                        .chain()
                        .in_set(GrassWindSystems::Poses),
                    follow_blades.in_set(GrassWindSystems::Attachments),
                ),
            );
    }
}

/// The plugin's system sets, in the order they run. All run after
/// [`TransformSystems::Propagate`].
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GrassWindSystems {
    /// Reads the clock and every [`Wind`], and tabulates each wind's hashes for the tick
    /// into [`WindFrame`].
    Winds,
    /// Takes in changed [`Blade`]s (checks them, reports faults, caches their
    /// constants), then writes every [`BladePose`] that needs it, in parallel.
    Poses,
    /// Moves every [`BladeAttachment`] to its point on its blade.
    Attachments,
}

/// Where the grass's time comes from.
///
/// `Game` (the default) follows the default `Time` (`Time<Virtual>` in `Update` and
/// `PostUpdate`), so pausing and speeding up virtual time pause and speed up the wind.
/// `Manual` uses a time the game sets every frame, such as a server's clock, so every
/// client of a networked game sees the same gusts (the model keeps no state to sync).
#[derive(Resource, Reflect, Clone, Copy, Debug, Default, PartialEq)]
#[reflect(Resource, Default, Debug)]
pub enum GrassClock {
    /// `Time::elapsed_secs_f64()` of the default `Time`.
    #[default]
    Game,
    /// The default `Time` plus this many seconds: a game that starts its wind at another
    /// time, or a slider that scrubs through it while pause and speed still apply.
    Offset(f64),
    /// This many seconds.
    Manual(f64),
}

/// Settings a game may change while it runs. Insert your own before adding the plugin
/// to start with other values.
#[derive(Resource, Reflect, Clone, Debug, Default, PartialEq)]
#[reflect(Resource, Default, Debug)]
pub struct GrassWindSettings {
    /// Which solver computes the poses.
    pub solver: Solver,
}

/// The solver that turns a blade and its wind into a pose.
#[derive(Reflect, Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[reflect(Default, Debug)]
pub enum Solver {
    /// `f32` with a polynomial sine and cosine, within
    /// [`SEGMENT_ERROR_BOUND`](grass_wind::batch::SEGMENT_ERROR_BOUND) of the reference
    /// per unit of segment length.
    #[default]
    Fast,
    /// The model's formulas, plainly, in `f64`: the oracle.
    Reference,
}

/// The winds of the current tick and its time: what every pose was computed from, and
/// the way for gameplay to ask the wind without a blade.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_grass_wind::WindFrame;
///
/// fn sway_lantern(frame: Res<WindFrame>, mut lanterns: Query<&mut Transform, With<Name>>) {
///     for mut t in &mut lanterns {
///         let wind = frame.wind_at(t.translation, frame.time());
///         t.rotation = Quat::from_rotation_z(-wind.x * 0.3) * Quat::from_rotation_x(wind.z * 0.3);
///     }
/// }
/// # bevy::ecs::system::assert_is_system(sway_lantern);
/// ```
#[derive(Resource, Debug, Clone, Default)]
pub struct WindFrame {
    winds: WindSet,
    time: f64,
    solver: Solver,
    /// The wind every blade feels, when it is the same everywhere.
    uniform: Option<Vec3>,
    /// Bumped whenever anything a pose depends on, other than the blade itself, changes.
    generation: u64,
}

impl WindFrame {
    /// The time of the current tick, in seconds.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The winds of the current tick.
    pub fn winds(&self) -> &WindSet {
        &self.winds
    }

    /// The horizontal wind vector (length ≤ 1) a blade at `position` would feel at
    /// `time`: the same number the pose systems use.
    pub fn wind_at(&self, position: Vec3, time: f64) -> Vec3 {
        match self.uniform {
            // The same everywhere at this tick's time: worked out once per tick.
            Some(wind) if time == self.time => wind,
            _ => self.winds.vector_at(position, time),
        }
    }

    /// The pose `blade` at `transform` would have at `time`, as the systems compute it.
    pub fn pose_at(&self, blade: &Blade, transform: &GlobalTransform, time: f64) -> BladePose {
        let mut pose = BladePose::default();
        prepare(blade, &mut pose, |i, n| influence_coefficients(i, n).into());
        let (_, rotation, root) = transform.to_scale_rotation_translation();
        if !(root.is_finite() && rotation.is_finite()) {
            return pose;
        }
        if let Some(cache) = &mut pose.cache {
            cache.root = root;
            (cache.up, cache.x_axis) = BendPlane::axes(rotation);
        }
        pose.cold.rotation = rotation;
        pose.joints = vec![root];
        let wind = self.winds.vector_at(root, time);
        pose_blade(&mut pose, wind, self.solver, time);
        pose
    }

    /// The solver the poses of this tick use.
    pub fn solver(&self) -> Solver {
        self.solver
    }
}

/// Reads the clock and resolves every wind for this tick.
#[allow(clippy::too_many_arguments)]
fn update_wind_frame(
    clock: Res<GrassClock>,
    settings: Res<GrassWindSettings>,
    time: Res<Time>,
    winds: Query<(Entity, Ref<Wind>, Ref<GlobalTransform>)>,
    mut removed: RemovedComponents<Wind>,
    blades: Query<&GlobalTransform, With<Blade>>,
    moved: Query<(), (With<Blade>, Changed<GlobalTransform>)>,
    mut removed_blades: RemovedComponents<Blade>,
    mut frame: ResMut<WindFrame>,
    mut reported: Local<HashMap<Entity, String>>,
    mut bounds: Local<Option<(Vec3, Vec3)>>,
) {
    // Spatial waves shift each blade's time by its position: the tables cover the
    // field's bounds (any time outside is still right, only slower). The bounds are kept
    // while waves blow and no blade moves, comes or goes; without waves nothing is
    // checked, and they are found again when waves start.
    let needs_bounds = winds.iter().any(|(_, w, _)| w.wave_speed > 0.0);
    let blades_left = removed_blades.read().count() > 0;
    if !needs_bounds || blades_left || !moved.is_empty() {
        *bounds = None;
    }
    let now = match *clock {
        GrassClock::Game => time.elapsed_secs_f64(),
        GrassClock::Offset(o) if o.is_finite() => time.elapsed_secs_f64() + o,
        GrassClock::Manual(t) if t.is_finite() => t,
        GrassClock::Offset(t) | GrassClock::Manual(t) => {
            warn_once_per_value(&mut reported, Entity::PLACEHOLDER, || {
                format!("GrassClock {t} s is invalid: must be finite; the wind keeps its last time")
            });
            frame.time
        }
    };
    let winds_changed = removed.read().count() > 0
        || settings.is_changed()
        || winds
            .iter()
            .any(|(_, w, t)| w.is_changed() || t.is_changed());
    let time_changed = now != frame.time;
    if !(winds_changed || time_changed && frame.winds.depends_on_time()) && frame.generation > 0 {
        // Nothing a pose depends on moved: the poses stay as they are.
        frame.time = now;
        return;
    }
    frame.time = now;
    frame.solver = settings.solver;
    frame.generation += 1;

    let (min, max) = if needs_bounds {
        *bounds.get_or_insert_with(|| {
            blades
                .iter()
                .map(GlobalTransform::translation)
                .filter(|p| p.is_finite())
                .fold(
                    (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
                    |(lo, hi), p| (lo.min(p), hi.max(p)),
                )
        })
    } else {
        (Vec3::ZERO, Vec3::ZERO)
    };

    let WindFrame { winds: set, .. } = &mut *frame;
    set.clear();
    for (entity, wind, transform) in &winds {
        let origin = transform.translation();
        let times = match wind.resolve(origin) {
            Ok(resolved) if needs_bounds && min.x <= max.x => {
                resolved.felt_time_range(min, max, now)
            }
            _ => (now, now),
        };
        match set.push(&wind, origin, times) {
            Ok(()) => {
                reported.remove(&entity);
            }
            Err(e) => warn_once_per_value(&mut reported, entity, || {
                format!("Wind on {entity}: {e}; this wind is left out")
            }),
        }
    }
    frame.uniform = frame
        .winds
        .is_uniform()
        .then(|| frame.winds.vector_at(Vec3::ZERO, now));
}

fn warn_once_per_value(
    reported: &mut HashMap<Entity, String>,
    entity: Entity,
    message: impl FnOnce() -> String,
) {
    let message = message();
    if reported.get(&entity) != Some(&message) {
        warn!("{message}");
        reported.insert(entity, message);
    }
}

/// A key for the influence coefficients shared by blades of the same curve and N.
#[derive(PartialEq, Eq, Hash, Clone, Copy)]
struct CurveKey(u8, u32, u32);

fn curve_key(influence: Influence, segments: u32) -> CurveKey {
    match influence {
        Influence::Linear => CurveKey(0, 0, segments),
        Influence::Power(p) => CurveKey(1, p.to_bits(), segments),
        Influence::PowerPlusLinear(p) => CurveKey(2, p.to_bits(), segments),
    }
}

/// Checks every new or changed blade once, reports a fault once, and caches what the
/// solvers need of it (the influence coefficients shared by blades of a curve and N).
fn prepare_blades(
    mut blades: Query<(Entity, &Blade, &mut BladePose), Changed<Blade>>,
    mut coefficients: Local<HashMap<CurveKey, Arc<[f32]>>>,
) {
    for (entity, blade, mut pose) in &mut blades {
        let before = pose.cold.fault.clone();
        prepare(blade, &mut pose, |influence, n| {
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

/// Checks `blade` and fills the pose's cache: its shape (the straight one a faulty blade
/// keeps, if its height and segments allow one) and its fast-solver constants.
fn prepare(
    blade: &Blade,
    pose: &mut BladePose,
    coefficients: impl FnOnce(Influence, u32) -> Arc<[f32]>,
) {
    let (shape, straight) = match blade.shape() {
        Ok(shape) => {
            pose.cold.fault = None;
            (Some(shape), false)
        }
        Err(e) => {
            let shape = straight_shape(blade);
            pose.cold.fault = Some(if shape.is_some() {
                format!("{e}; it is left standing straight")
            } else {
                format!("{e}; it has no pose but its root")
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

/// Writes every blade's pose that needs it, in parallel, in place.
///
/// Each table's blades are cut into chunks, one task each; within a chunk, runs of
/// [`LANES`] neighbours of the same curve and N are posed together by the lanes kernel
/// ([`PoseLanes`]), which gives each the bits it would get alone.
fn update_poses(
    frame: Res<WindFrame>,
    mut blades: Query<(Entity, Ref<GlobalTransform>, &mut BladePose), With<Blade>>,
) {
    let frame = &*frame;
    let Ok(tables) = blades.contiguous_iter_mut() else {
        // Not reached (all three components live in tables); the per-entity form.
        blades
            .par_iter_mut()
            .for_each(|(entity, transform, mut pose)| {
                let next = prepare_row(
                    entity,
                    &transform,
                    transform.is_changed(),
                    pose.bypass_change_detection(),
                    frame,
                );
                match next {
                    Next::Skip => {}
                    Next::Written => pose.set_changed(),
                    Next::Lane(wind) => pose_blade(&mut pose, wind, Solver::Fast, frame.time),
                }
            });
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
            pose_rows(frame, &rows, 0, poses, changed);
        } else {
            pool.scope(|scope| {
                let rows = &rows;
                for (k, (poses, changed)) in poses
                    .chunks_mut(chunk)
                    .zip(changed.chunks_mut(chunk))
                    .enumerate()
                {
                    scope.spawn(async move { pose_rows(frame, rows, k * chunk, poses, changed) });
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
            match prepare_row(rows.entities[r], &rows.transforms[r], moved, pose, frame) {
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
                    (Some(cache), Some(c)) => Arc::ptr_eq(&cache.fast.coefficients, c),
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
                coefficients.get_or_insert(&cache.fast.coefficients);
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
) -> Next {
    let moved = transform_changed || pose.generation == 0;
    // Nothing changed, or the transform is still not finite (marked u64::MAX).
    if !moved && (pose.generation == frame.generation || pose.generation == u64::MAX) {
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
    match frame.solver {
        Solver::Fast => Next::Lane(wind),
        Solver::Reference => {
            pose_blade(pose, wind, Solver::Reference, frame.time);
            Next::Written
        }
    }
}

/// Readies a pose to be written for `time` under `wind`: its vectors sized, its root
/// and bend set. Returns the wind the blade feels (none for a faulty one), or `None`
/// for a blade with no shape to pose.
fn begin_pose(pose: &mut BladePose, wind: Vec3, solver: Solver, time: f64) -> Option<Vec3> {
    pose.time = time;
    pose.solver = solver;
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

/// The blade's height and segments alone, if those are usable, for standing straight.
fn straight_shape(blade: &Blade) -> Option<BladeShape> {
    BladeShape::new(blade.height, blade.segments).ok()
}

/// Moves attachments to their blade's segment: in parallel when there are enough of them
/// to pay for the tasks (a task scope allocates), on this thread otherwise.
fn follow_blades(
    blades: Query<&BladePose>,
    mut attachments: Query<(&BladeAttachment, &mut Transform, &mut GlobalTransform)>,
) {
    const PARALLEL_FROM: usize = 1024;
    let follow = |(attachment, mut transform, mut global): (
        &BladeAttachment,
        Mut<Transform>,
        Mut<GlobalTransform>,
    )| {
        let Ok(pose) = blades.get(attachment.blade) else {
            return;
        };
        let Some(last) = pose.segment_count().checked_sub(1) else {
            return;
        };
        let i = (attachment.segment as usize).min(last);
        let Some(segment) = pose.segment(i) else {
            return;
        };
        let along = if attachment.along.is_finite() {
            attachment.along
        } else {
            0.0
        };
        let start = pose.joints[i];
        let end = pose.joints[i + 1];
        let at = Transform {
            translation: start.lerp(end, along),
            ..segment
        };
        let world = at * attachment.offset;
        if world.translation.is_finite() && world.rotation.is_finite() {
            *transform = world;
            *global = GlobalTransform::from(world);
        }
    };
    if attachments.iter().len() < PARALLEL_FROM {
        attachments.iter_mut().for_each(follow);
    } else {
        attachments.par_iter_mut().for_each(follow);
    }
}
