//! The plugin's systems, in [`GrassWindSystems`] order: the clock and the winds' tables,
//! every blade's pose (in parallel), then attachments.

use bevy::ecs::schedule::{InternedScheduleLabel, ScheduleLabel};
use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use grass_wind::{BladeShape, WindSet, check_segments};

use crate::components::{Blade, BladeAttachment, BladePose, Wind};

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
            .init_resource::<GrassClock>()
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
                    update_poses.in_set(GrassWindSystems::Poses),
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
    /// Writes every [`BladePose`], in parallel over blades.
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
    /// This many seconds.
    Manual(f64),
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
        pose_blade(blade, transform, &self.winds, time, &mut pose);
        pose
    }
}

/// Reads the clock and resolves every wind for this tick.
fn update_wind_frame(
    clock: Res<GrassClock>,
    time: Res<Time>,
    winds: Query<(Entity, &Wind, &GlobalTransform)>,
    blades: Query<&GlobalTransform, With<Blade>>,
    mut frame: ResMut<WindFrame>,
    mut reported: Local<HashMap<Entity, String>>,
) {
    let now = match *clock {
        GrassClock::Game => time.elapsed_secs_f64(),
        GrassClock::Manual(t) if t.is_finite() => t,
        GrassClock::Manual(t) => {
            warn_once_per_value(&mut reported, Entity::PLACEHOLDER, || {
                format!(
                    "GrassClock::Manual({t}) is invalid: must be finite; the wind keeps its last time"
                )
            });
            frame.time
        }
    };
    frame.time = now;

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
        match set.push(wind, origin, times) {
            Ok(()) => {
                reported.remove(&entity);
            }
            Err(e) => warn_once_per_value(&mut reported, entity, || {
                format!("Wind on {entity}: {e}; this wind is left out")
            }),
        }
    }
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

/// Writes every blade's pose, in parallel, in place.
fn update_poses(
    frame: Res<WindFrame>,
    mut blades: Query<(Entity, &Blade, &GlobalTransform, &mut BladePose)>,
) {
    let winds = &frame.winds;
    let now = frame.time;
    blades
        .par_iter_mut()
        .for_each(|(entity, blade, transform, mut pose)| {
            let before = pose.fault.is_some();
            pose_blade(blade, transform, winds, now, &mut pose);
            if let Some(fault) = &pose.fault
                && !before
            {
                warn!("Blade on {entity}: {fault}");
            }
        });
}

/// One blade's pose, written into `pose` (its vectors reused).
pub(crate) fn pose_blade(
    blade: &Blade,
    transform: &GlobalTransform,
    winds: &WindSet,
    time: f64,
    pose: &mut BladePose,
) {
    pose.time = time;
    let (_, rotation, root) = transform.to_scale_rotation_translation();
    if !(root.is_finite() && rotation.is_finite()) {
        set_fault(
            pose,
            format!("its GlobalTransform is not finite ({transform:?}); it has no pose"),
        );
        pose.joints.clear();
        pose.segments.clear();
        pose.bend = Vec3::ZERO;
        return;
    }
    let (shape, wind) = match blade.shape() {
        Ok(shape) => {
            pose.fault = None;
            (shape, winds.vector_at(root, time))
        }
        Err(e) => {
            set_fault(pose, format!("{e}; it is left standing straight"));
            match straight_shape(blade) {
                Some(shape) => (shape, Vec3::ZERO),
                None => {
                    pose.joints.clear();
                    pose.joints.push(root);
                    pose.segments.clear();
                    pose.bend = Vec3::ZERO;
                    return;
                }
            }
        }
    };
    let n = shape.segments() as usize;
    pose.bend = wind;
    pose.joints.resize(n + 1, Vec3::ZERO);
    pose.segments.resize(n, Transform::IDENTITY);
    pose.joints[0] = root;
    let BladePose {
        joints, segments, ..
    } = pose;
    shape.reference_world_pose_with(root, rotation, wind, |i, end, segment| {
        joints[i + 1] = end;
        segments[i] = Transform {
            translation: joints[i],
            rotation: segment,
            scale: Vec3::ONE,
        };
    });
}

fn set_fault(pose: &mut BladePose, fault: String) {
    if pose.fault.as_deref() != Some(fault.as_str()) {
        pose.fault = Some(fault);
    }
}

/// The blade's height and segments alone, if those are usable, for standing straight.
fn straight_shape(blade: &Blade) -> Option<BladeShape> {
    check_segments(blade.segments).ok()?;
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
            let Some(last) = pose.segments.len().checked_sub(1) else {
                return;
            };
            let i = (attachment.segment as usize).min(last);
            let segment = pose.segments[i];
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
