//! [`WindFrame`]: the winds of the tick, resolved once for every blade, and the way for
//! gameplay to ask the wind and a blade's pose; and the system that builds it.

use std::sync::Arc;

use bevy::ecs::system::SystemParam;
use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use grass_wind::batch::influence_coefficients;
use grass_wind::{BendPlane, Influence, MAX_TABLE_STEPS, WindSet};

use crate::blade::Blade;
use crate::pose::{BladePose, pose_blade, prepare};
use crate::settings::{GrassClock, GrassWindSettings, Solver};
use crate::wind::Wind;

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
    pub(crate) winds: WindSet,
    pub(crate) time: f64,
    pub(crate) solver: Solver,
    /// The wind every blade feels, when it is the same everywhere.
    pub(crate) uniform: Option<Vec3>,
    /// Bumped whenever anything a pose depends on, other than the blade itself, changes.
    pub(crate) generation: u64,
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
    ///
    /// Without trampling: the trample map's `TrampleMap::pose_at` (in `trample`) adds it.
    pub fn pose_at(&self, blade: &Blade, transform: &GlobalTransform, time: f64) -> BladePose {
        self.pose_with(blade, transform, time, None)
    }

    /// [`pose_at`](Self::pose_at), trampled by `map` (with its flatten λ) when given.
    pub(crate) fn pose_with(
        &self,
        blade: &Blade,
        transform: &GlobalTransform,
        time: f64,
        map: Option<&grass_wind::trample::TrampleCells>,
    ) -> BladePose {
        let mut pose = BladePose::default();
        prepare_blade(blade, &mut pose, |i, n| influence_coefficients(i, n).into());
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
        if let Some(map) = map {
            let (a, share) = map.sample(root, time);
            if a != Vec3::ZERO || share != 1.0 {
                crate::pose::pose_trampled(&mut pose, wind, a, share, map.params().flatten, time);
                return pose;
            }
        }
        pose_blade(&mut pose, wind, self.solver, time);
        pose
    }

    /// The solver the poses of this tick use.
    pub fn solver(&self) -> Solver {
        self.solver
    }
}

/// What the wind frame is made from: the clock, the settings and every wind.
#[derive(SystemParam)]
pub(crate) struct WindInputs<'w, 's> {
    clock: Res<'w, GrassClock>,
    settings: Res<'w, GrassWindSettings>,
    time: Res<'w, Time>,
    winds: Query<'w, 's, (Entity, Ref<'static, Wind>, Ref<'static, GlobalTransform>)>,
    removed: RemovedComponents<'w, 's, Wind>,
}

/// Ground where blades stand that the plugin does not pose as [`Blade`]s, such as a GPU
/// field's rectangle (the field plugin keeps one on every
/// `GrassField` of the `field` module): each tick's wind tables cover the times
/// felt over it, as they cover every blade's root, so what is drawn there is the model.
///
/// A box in world space, `min` to `max`; only X and Z matter (a wind's felt time depends
/// on the ground position alone). The default is empty (`min > max`) and covers nothing.
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default, Debug)]
pub struct WindCover {
    /// The box's lowest corner.
    pub min: Vec3,
    /// The box's highest corner.
    pub max: Vec3,
}

impl Default for WindCover {
    fn default() -> Self {
        Self {
            min: Vec3::INFINITY,
            max: Vec3::NEG_INFINITY,
        }
    }
}

impl WindCover {
    /// The box from `min` to `max`.
    pub fn new(min: Vec3, max: Vec3) -> Self {
        Self { min, max }
    }

    /// Whether the box covers anything (finite corners, `min <= max`).
    pub fn is_empty(&self) -> bool {
        !(self.min.is_finite() && self.max.is_finite() && self.min.cmple(self.max).all())
    }
}

/// A blade moved or a cover changed: the ground to cover is to be found again.
type MovedGround = Or<((With<Blade>, Changed<GlobalTransform>), Changed<WindCover>)>;

/// The ground the wind tables must cover, which spatial waves need: every blade's root
/// and every [`WindCover`]; kept while none of them moves, comes or goes.
#[derive(SystemParam)]
pub(crate) struct FieldBounds<'w, 's> {
    blades: Query<'w, 's, &'static GlobalTransform, With<Blade>>,
    covers: Query<'w, 's, &'static WindCover>,
    moved: Query<'w, 's, (), MovedGround>,
    removed: RemovedComponents<'w, 's, Blade>,
    uncovered: RemovedComponents<'w, 's, WindCover>,
    bounds: Local<'s, Option<(Vec3, Vec3)>>,
}

impl FieldBounds<'_, '_> {
    /// Forgets the bounds when they are not needed or no longer right.
    fn refresh(&mut self, needed: bool) {
        let left = self.removed.read().count() + self.uncovered.read().count() > 0;
        if !needed || left || !self.moved.is_empty() {
            *self.bounds = None;
        }
    }

    /// The lowest and highest corners of every blade root and cover (an empty box,
    /// min > max, with neither).
    fn get(&mut self) -> (Vec3, Vec3) {
        let (blades, covers) = (&self.blades, &self.covers);
        *self.bounds.get_or_insert_with(|| {
            let roots = blades.iter().map(|t| (t.translation(), t.translation()));
            let boxes = covers
                .iter()
                .filter(|c| !c.is_empty())
                .map(|c| (c.min, c.max));
            roots
                .chain(boxes)
                .filter(|(lo, hi)| lo.is_finite() && hi.is_finite())
                .fold(
                    (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
                    |(lo, hi), (a, b)| (lo.min(a), hi.max(b)),
                )
        })
    }
}

/// Reads the clock and resolves every wind for this tick.
pub(crate) fn update_wind_frame(
    mut inputs: WindInputs,
    mut field: FieldBounds,
    mut frame: ResMut<WindFrame>,
    mut reported: Local<HashMap<Entity, String>>,
) {
    // Spatial waves shift each blade's time by its position: the tables cover the felt
    // times over every blade and every cover (a GPU field's ground), with a step of
    // margin. The bounds are kept while waves blow and nothing moves, comes or goes;
    // without waves nothing is checked, and they are found again when waves start.
    let needs_bounds = inputs.winds.iter().any(|(_, w, _)| w.wave_speed > 0.0);
    field.refresh(needs_bounds);
    let now = match inputs.clock.seconds(inputs.time.elapsed_secs_f64()) {
        Some(now) => now,
        None => {
            let clock = *inputs.clock;
            warn_once_per_value(&mut reported, Entity::PLACEHOLDER, || {
                format!(
                    "GrassClock::{clock:?} is invalid: its seconds must be finite; the wind keeps its last time"
                )
            });
            frame.time
        }
    };
    let winds_changed = inputs.removed.read().count() > 0
        || inputs.settings.is_changed()
        || inputs
            .winds
            .iter()
            .any(|(_, w, t)| w.is_changed() || t.is_changed());
    let time_changed = now != frame.time;
    if !(winds_changed || time_changed && frame.winds.depends_on_time()) && frame.generation > 0 {
        // Nothing a pose depends on moved: the poses stay as they are.
        frame.time = now;
        return;
    }
    frame.time = now;
    frame.solver = inputs.settings.solver;
    frame.generation += 1;

    let (min, max) = if needs_bounds {
        field.get()
    } else {
        (Vec3::ZERO, Vec3::ZERO)
    };

    let WindFrame { winds: set, .. } = &mut *frame;
    set.clear();
    for (entity, wind, transform) in &inputs.winds {
        let origin = transform.translation();
        let times = match wind.resolve(origin) {
            Ok(resolved) if needs_bounds && min.x <= max.x => {
                resolved.felt_time_range(min, max, now)
            }
            _ => (now, now),
        };
        match set.push(&wind, origin, times) {
            Ok(()) => match set.iter().last().and_then(|(_, t)| t.held().next()) {
                Some((layer, step, needed)) => warn_once_per_value(&mut reported, entity, || {
                    format!(
                        "Wind on {entity}: with wave speed {} its layer {layer} (step {step} s) \
                         needs {needed} steps to cover the ground of its blades and fields, \
                         more than a wind table holds ({MAX_TABLE_STEPS}); beyond the table the \
                         felt time is held at its edge, on the CPU and the GPU alike (raise the \
                         wave speed, lengthen the step or cover less ground)",
                        wind.wave_speed
                    )
                }),
                None => {
                    reported.remove(&entity);
                }
            },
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

/// Checks `blade` and fills its pose's cache (see [`prepare`]).
pub(crate) fn prepare_blade(
    blade: &Blade,
    pose: &mut BladePose,
    coefficients: impl FnOnce(Influence, u32) -> Arc<[f32]>,
) {
    prepare(pose, blade.shape(), || blade.straight_shape(), coefficients);
}
