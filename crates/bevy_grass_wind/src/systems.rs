//! The plugin's systems, in [`GrassWindSystems`] order: the clock and the winds' tables,
//! every blade's pose (in parallel), then attachments.

use bevy::ecs::schedule::{InternedScheduleLabel, ScheduleLabel};
use std::sync::Arc;

use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use grass_wind::batch::{FastBlade, influence_coefficients};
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
        self.winds.vector_at(position, time)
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
            cache.rotation = rotation;
            (cache.up, cache.x_axis) = BendPlane::axes(rotation);
        }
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
    mut frame: ResMut<WindFrame>,
    mut reported: Local<HashMap<Entity, String>>,
) {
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

    // Spatial waves shift each blade's time by its position: the tables cover the
    // field's bounds (any time outside is still right, only slower).
    let needs_bounds = winds.iter().any(|(_, w, _)| w.wave_speed > 0.0);
    let (min, max) = if needs_bounds {
        blades
            .iter()
            .map(GlobalTransform::translation)
            .filter(|p| p.is_finite())
            .fold(
                (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
                |(lo, hi), p| (lo.min(p), hi.max(p)),
            )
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
        let before = pose.fault.clone();
        prepare(blade, &mut pose, |influence, n| {
            coefficients
                .entry(curve_key(influence, n))
                .or_insert_with(|| influence_coefficients(influence, n).into())
                .clone()
        });
        if let Some(fault) = &pose.fault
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
            pose.fault = None;
            (Some(shape), false)
        }
        Err(e) => {
            let shape = straight_shape(blade);
            pose.fault = Some(if shape.is_some() {
                format!("{e}; it is left standing straight")
            } else {
                format!("{e}; it has no pose but its root")
            });
            (shape, true)
        }
    };
    pose.cache = shape.map(|shape| PoseCache {
        fast: FastBlade::with_coefficients(
            &shape,
            coefficients(shape.influence(), shape.segments()),
        ),
        shape,
        straight,
        rotation: Quat::IDENTITY,
        root: Vec3::ZERO,
        up: Vec3::Y,
        x_axis: Vec3::X,
    });
    pose.generation = 0;
}

/// Writes every blade's pose that needs it, in parallel, in place.
fn update_poses(
    frame: Res<WindFrame>,
    mut blades: Query<(Entity, Ref<GlobalTransform>, &mut BladePose), With<Blade>>,
) {
    let frame = &*frame;
    blades
        .par_iter_mut()
        .for_each(|(entity, transform, mut pose)| {
            let moved = transform.is_changed() || pose.generation == 0;
            // Nothing changed, or the transform is still not finite (marked u64::MAX).
            if !moved && (pose.generation == frame.generation || pose.generation == u64::MAX) {
                return;
            }
            let pose = &mut *pose;
            if moved {
                let (_, rotation, root) = transform.to_scale_rotation_translation();
                if !(root.is_finite() && rotation.is_finite()) {
                    if pose.generation != u64::MAX {
                        warn!(
                            "Blade on {entity}: its GlobalTransform is not finite; it has no pose"
                        );
                    }
                    pose.joints.clear();
                    pose.steps.clear();
                    pose.segments.reset();
                    pose.bend = Vec3::ZERO;
                    pose.generation = u64::MAX;
                    return;
                }
                if let Some(cache) = &mut pose.cache {
                    cache.rotation = rotation;
                    cache.root = root;
                    (cache.up, cache.x_axis) = BendPlane::axes(rotation);
                } else {
                    pose.joints.clear();
                    pose.joints.push(root);
                    pose.steps.clear();
                    pose.segments.reset();
                }
            }
            let Some(cache) = &pose.cache else {
                pose.generation = frame.generation;
                return;
            };
            let root = cache.root;
            let wind = frame
                .uniform
                .unwrap_or_else(|| frame.winds.vector_at(root, frame.time));
            pose_blade(pose, wind, frame.solver, frame.time);
            pose.generation = frame.generation;
        });
}

/// One blade's pose from its cache (root, axes, constants), written into `pose` (its
/// vectors reused).
pub(crate) fn pose_blade(pose: &mut BladePose, wind: Vec3, solver: Solver, time: f64) {
    pose.time = time;
    pose.segments.reset();
    let BladePose {
        joints,
        steps,
        bend,
        cache,
        ..
    } = pose;
    let Some(cache) = cache else {
        steps.clear();
        *bend = Vec3::ZERO;
        return;
    };
    let wind = if cache.straight { Vec3::ZERO } else { wind };
    *bend = wind;
    let plane = cache.plane(wind);
    let n = cache.shape.segments() as usize;
    joints.resize(n + 1, Vec3::ZERO);
    steps.resize(n, Vec2::ZERO);
    joints[0] = cache.root;
    let mut emit = |i: usize, end: Vec3, step: Vec2| {
        joints[i + 1] = end;
        steps[i] = step;
    };
    match solver {
        Solver::Fast => cache.fast.world_pose_with(cache.root, &plane, emit),
        Solver::Reference => {
            cache
                .shape
                .reference_world_pose_with(cache.root, &plane, &mut emit);
        }
    }
}

/// The blade's height and segments alone, if those are usable, for standing straight.
fn straight_shape(blade: &Blade) -> Option<BladeShape> {
    BladeShape::new(blade.height, blade.segments).ok()
}

/// Moves attachments to their blade's segment.
fn follow_blades(
    blades: Query<&BladePose>,
    mut attachments: Query<(&BladeAttachment, &mut Transform, &mut GlobalTransform)>,
) {
    attachments
        .par_iter_mut()
        .for_each(|(attachment, mut transform, mut global)| {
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
        });
}
