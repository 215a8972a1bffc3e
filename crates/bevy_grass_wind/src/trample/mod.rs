//! Trampling and cutting: grass that remembers what walked through it, as docs/model.md's
//! "Interaction" section has it.
//!
//! Put a [`GrassTrampler`] (or a [`GrassCutter`]) on any entity with a `Transform`: each
//! tick it stamps the disc it swept, from where it was last tick to where it is, into
//! the [`TrampleMap`] on the ground. Every [`Blade`](crate::Blade) then leans away from
//! the footprint while its tip still moves with the wind, and recovers over
//! [`TrampleSettings::recovery`]; cut grass stands at a share of its height and grows
//! back over [`TrampleSettings::regrow`]. Time is [`GrassClock`](crate::GrassClock)'s:
//! paused grass does not recover, and a server's clock gives every client the same
//! trails.
//!
//! ```
//! use bevy::prelude::*;
//! use bevy_grass_wind::prelude::*;
//! use bevy_grass_wind::trample::{GrassTrampler, TrampleMap};
//!
//! let mut app = App::new();
//! app.add_plugins((MinimalPlugins, TransformPlugin, GrassWindPlugin::default()));
//! let walker = app
//!     .world_mut()
//!     .spawn((GrassTrampler { radius: 0.4, strength: 1.0 }, Transform::default()))
//!     .id();
//! app.update();
//! app.world_mut().entity_mut(walker).insert(Transform::from_xyz(1.0, 0.0, 0.0));
//! app.update();
//! let map = app.world().resource::<TrampleMap>();
//! // Beside the path the grass is pushed away from it (toward +Z here).
//! assert!(map.trample_at(Vec3::new(0.5, 0.0, 0.2)).y > 0.1);
//! assert_eq!(map.height_share_at(Vec3::new(0.5, 0.0, 0.2)), 1.0);
//! ```
//!
//! With no trampler, no cutter and an empty map, the systems touch nothing.

use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use grass_wind::ModelError;
use grass_wind::trample::{
    MAX_MAP_CELLS, MAX_STAMP_CELLS, StampReport, TrampleCells, TrampleParams, check_cutter,
    check_trampler,
};

use crate::frame::WindFrame;

pub mod body;
pub mod file;

pub use body::{BodyFootprint, BodyShape, TramplerShape, body_footprint};
pub use file::TrampleLoadError;
pub use grass_wind::trample::FootprintShape;

/// Tramples the grass under its entity: each tick, the disc of `radius` it swept since
/// the last tick, at depth up to `strength` (docs/model.md's ρ and q).
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default, Debug)]
#[require(Transform, TrampleTrail)]
pub struct GrassTrampler {
    /// The footprint's radius ρ ∈ (0, 64] in world units.
    pub radius: f32,
    /// The depth q ∈ (0, 1] at the footprint's center.
    pub strength: f32,
}

impl Default for GrassTrampler {
    fn default() -> Self {
        Self {
            radius: 0.4,
            strength: 1.0,
        }
    }
}

/// Cuts the grass under its entity to the share `keep` of its height, over the disc of
/// `radius` it swept since the last tick (docs/model.md's ρ and κ).
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default, Debug)]
#[require(Transform, TrampleTrail)]
pub struct GrassCutter {
    /// The cut's radius ρ ∈ (0, 64] in world units.
    pub radius: f32,
    /// The share κ ∈ [0, 1) of the height left standing.
    pub keep: f32,
}

impl Default for GrassCutter {
    fn default() -> Self {
        Self {
            radius: 0.5,
            keep: 0.2,
        }
    }
}

/// Where a trampler or cutter stood on the ground (X, Z) at the last tick; `None` before
/// its first. Kept by the plugin.
#[derive(Component, Reflect, Clone, Copy, Debug, Default, PartialEq)]
#[reflect(Component, Default, Debug)]
pub struct TrampleTrail(pub Option<Vec2>);

/// The trample map's settings: docs/model.md's cell side h, recovery T_r, flatten λ and
/// regrowth T_g. A change that is out of range is reported and not taken; a new cell
/// size starts an empty map.
#[derive(Resource, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Resource, Default, Debug)]
pub struct TrampleSettings {
    /// The side of a cell, in world units (default 0.25, within [0.01, 16]).
    pub cell_size: f32,
    /// Seconds a trampled blade takes to stand again (default 3).
    pub recovery: f32,
    /// How far a fully trampled blade lies down, in [0, 1] (default 0.8).
    pub flatten: f32,
    /// Seconds cut grass takes to grow back (default 30).
    pub regrow: f32,
}

impl Default for TrampleSettings {
    fn default() -> Self {
        TrampleParams::default().into()
    }
}

impl From<TrampleParams> for TrampleSettings {
    /// The settings of the model's parameters (its times in f32).
    fn from(p: TrampleParams) -> Self {
        Self {
            cell_size: p.cell_size,
            recovery: p.recovery as f32,
            flatten: p.flatten,
            regrow: p.regrow as f32,
        }
    }
}

impl TrampleSettings {
    /// The model's parameters, checked.
    pub fn params(&self) -> Result<TrampleParams, ModelError> {
        let params = TrampleParams {
            cell_size: self.cell_size,
            recovery: f64::from(self.recovery),
            flatten: self.flatten,
            regrow: f64::from(self.regrow),
        };
        params.validate()?;
        Ok(params)
    }
}

/// The trample map: what the grass remembers, on the CPU, for gameplay and for every
/// blade's pose. Answers for the time of the last tick.
#[derive(Resource, Debug, Clone, Default)]
pub struct TrampleMap {
    pub(crate) cells: TrampleCells,
    pub(crate) time: f64,
    /// Whether a tick has set the map's time.
    ticked: bool,
    /// A map loaded before the first tick: its times move on by the first tick's time.
    shift_at_first_tick: bool,
    /// The map is another's copy (a network client's, following its server): the
    /// tramplers here stamp nothing and no cell is forgotten here.
    pub(crate) remote: bool,
}

impl TrampleMap {
    /// a⃗ at `point` (its X and Z): the trample vector, horizontal (X, Z), of length up to 1.
    pub fn trample_at(&self, point: Vec3) -> Vec2 {
        let a = self.cells.trample_at(point, self.time);
        Vec2::new(a.x, a.z)
    }

    /// h at `point`: the share of their height that blades stand at (1: uncut).
    pub fn height_share_at(&self, point: Vec3) -> f32 {
        self.cells.height_share_at(point, self.time)
    }

    /// The cells in use (each differs from untouched grass).
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether all grass is untouched.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// The time of the last tick, on the grass clock.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The pose `blade` at `transform` would have at `time` under the winds of `frame`
    /// and this map, as the systems compute it: [`WindFrame::pose_at`] with the trample
    /// and the cut.
    pub fn pose_at(
        &self,
        frame: &WindFrame,
        blade: &crate::Blade,
        transform: &GlobalTransform,
        time: f64,
    ) -> crate::BladePose {
        frame.pose_with(blade, transform, time, Some(&self.cells))
    }

    /// The map itself: its cells and settings.
    pub fn cells(&self) -> &TrampleCells {
        &self.cells
    }

    /// Forgets every trail and cut.
    pub fn clear(&mut self) {
        self.cells.clear();
    }
}

/// Faults reported once per entity (and the settings' once per value). A resource, so
/// that what it holds can be counted: it forgets each entity once the entity is gone.
#[derive(Resource, Default)]
pub(crate) struct Reported {
    /// The fault last reported for each entity, and which of the budget's limits it was
    /// told of (each once, whatever the values).
    entities: HashMap<Entity, (String, [bool; LIMITS])>,
    /// The settings' fault last reported (a message: NaN settings never equal
    /// themselves).
    settings: Option<String>,
}

/// The limits a stamp is told of (a teleport, a footprint past the budget, a full map),
/// for a trampler and for a cutter.
const LIMITS: usize = 6;

impl Reported {
    /// Warns of `message` unless it is the last one said for `entity`.
    fn once(&mut self, entity: Entity, message: impl FnOnce() -> String) {
        let message = message();
        let said = self.entities.entry(entity).or_default();
        if said.0 != message {
            warn!("{message}");
            said.0 = message;
        }
    }

    /// Warns of `message` the first time `entity` meets limit `limit`.
    fn limit(&mut self, entity: Entity, limit: usize, message: impl FnOnce() -> String) {
        let said = self.entities.entry(entity).or_default();
        if !said.1[limit] {
            warn!("{}", message());
            said.1[limit] = true;
        }
    }
}

type Tramplers<'w, 's> = Query<
    'w,
    's,
    (
        Entity,
        &'static GlobalTransform,
        &'static mut TrampleTrail,
        Option<&'static GrassTrampler>,
        Option<&'static GrassCutter>,
        Option<&'static TramplerShape>,
    ),
    Or<(With<GrassTrampler>, With<GrassCutter>)>,
>;

/// Stamps every trampler's and cutter's swept disc at this tick's time, then forgets
/// the cells that have recovered. Runs after the wind frame is built, so it uses its
/// time.
pub(crate) fn stamp_tramplers(
    frame: Res<WindFrame>,
    settings: Res<TrampleSettings>,
    mut map: ResMut<TrampleMap>,
    mut tramplers: Tramplers,
    mut reported: ResMut<Reported>,
) {
    // The once-per-entity warnings forget the entities that are gone, also when the
    // last trampler has gone.
    if !reported.entities.is_empty() {
        reported.entities.retain(|e, _| tramplers.contains(*e));
    }
    if map.remote {
        // A client's map is the server's: its own tramplers are told once.
        for (entity, ..) in &tramplers {
            reported.once(entity, || {
                format!(
                    "GrassTrampler or GrassCutter on {entity}: this app's trample map follows \
                     its server's, so it stamps nothing here (put it on the server's entity)"
                )
            });
        }
        return;
    }
    if tramplers.is_empty() && map.is_empty() && !settings.is_changed() {
        // Nothing to do: the map is not marked changed, so no pose is redone.
        map.bypass_change_detection().time = frame.time();
        return;
    }
    if settings.is_changed() || reported.settings.is_some() {
        match settings.params() {
            Ok(params) => {
                if *map.cells.params() != params {
                    // Checked above, so this cannot fail.
                    let _ = map.cells.set_params(params);
                }
                reported.settings = None;
            }
            Err(e) => {
                let message = format!("TrampleSettings: {e}; the settings in use are kept");
                if reported.settings.as_ref() != Some(&message) {
                    warn!("{message}");
                    reported.settings = Some(message);
                }
            }
        }
    }
    let t = frame.time();
    let map = &mut *map;
    if map.shift_at_first_tick {
        map.cells.shift_times(t - map.time);
        map.shift_at_first_tick = false;
    }
    map.time = t;
    map.ticked = true;
    let h = map.cells.params().cell_size;
    for (entity, transform, mut trail, trampler, cutter, shape) in &mut tramplers {
        let here = transform.translation();
        let here = Vec2::new(here.x, here.z);
        if !here.is_finite() {
            reported.once(entity, || {
                format!("GrassTrampler on {entity}: its position {here} is not finite; it stamps nothing")
            });
            trail.0 = None;
            continue;
        }
        let from = trail.0.unwrap_or(here);
        trail.0 = Some(here);
        if let Some(trampler) = trampler {
            let shape = shape.map_or(FootprintShape::Point, |s| s.0);
            match check_trampler(trampler.radius, trampler.strength).and(shape.check()) {
                Ok(()) => {
                    let report = map.cells.stamp_shape(
                        (from, here),
                        shape,
                        trampler.radius,
                        trampler.strength,
                        t,
                    );
                    let what = || format!("GrassTrampler on {entity}");
                    report_stamp(
                        &mut reported,
                        entity,
                        &report,
                        false,
                        what,
                        (from, here),
                        trampler.radius,
                        h,
                    );
                }
                Err(e) => reported.once(entity, || {
                    format!("GrassTrampler on {entity}: {e}; it tramples nothing")
                }),
            }
        }
        if let Some(cutter) = cutter {
            match check_cutter(cutter.radius, cutter.keep) {
                Ok(()) => {
                    let report = map.cells.cut(from, here, cutter.radius, cutter.keep, t);
                    let what = || format!("GrassCutter on {entity}");
                    report_stamp(
                        &mut reported,
                        entity,
                        &report,
                        true,
                        what,
                        (from, here),
                        cutter.radius,
                        h,
                    );
                }
                Err(e) => reported.once(entity, || {
                    format!("GrassCutter on {entity}: {e}; it cuts nothing")
                }),
            }
        }
    }
    map.cells.sweep(t);
}

/// Says once for `entity` what the budget left out of its stamp or cut `report`: a
/// move too long (a teleport), a footprint past [`MAX_STAMP_CELLS`], new cells past
/// [`MAX_MAP_CELLS`]; each message names the value and the limit.
#[allow(clippy::too_many_arguments)]
fn report_stamp(
    reported: &mut Reported,
    entity: Entity,
    report: &StampReport,
    cutter: bool,
    what: impl Fn() -> String,
    (from, to): (Vec2, Vec2),
    radius: f32,
    cell_size: f32,
) {
    let kind = if cutter { 3 } else { 0 };
    if report.refused {
        reported.limit(entity, kind + 1, || {
            format!(
                "{}: its footprint of radius {radius} m covers {} cells of {cell_size} m, more \
                 than the {MAX_STAMP_CELLS} a stamp may touch; it stamps nothing",
                what(),
                report.over_budget
            )
        });
    } else if report.over_budget > 0 {
        reported.limit(entity, kind + 1, || {
            format!(
                "{}: its sweep of {} m covers {} cells of {cell_size} m, more than the \
                 {MAX_STAMP_CELLS} a stamp may touch; only where it arrived is stamped",
                what(),
                from.distance(to),
                report.over_budget
            )
        });
    } else if report.teleported {
        reported.limit(entity, kind, || {
            format!(
                "{}: it moved {} m in one tick (more than {} m); only where it arrived is \
                 stamped",
                what(),
                from.distance(to),
                grass_wind::trample::MAX_SWEEP
            )
        });
    }
    if report.dropped > 0 {
        reported.limit(entity, kind + 2, || {
            format!(
                "{}: the trample map holds its limit of {MAX_MAP_CELLS} cells; {} new cells \
                 were left out",
                what(),
                report.dropped
            )
        });
    }
}

/// A trampler or cutter taken off its entity forgets where it was, so that put back
/// later (a body landing again) it stamps no line from where it left.
fn forget_trail<T: Component>(removed: On<Remove, T>, mut trails: Query<&mut TrampleTrail>) {
    if let Ok(mut trail) = trails.get_mut(removed.entity) {
        trail.0 = None;
    }
}

/// Registers the types and adds the resources; the system is added by the plugin.
pub(crate) fn build(app: &mut App) {
    app.add_observer(forget_trail::<GrassTrampler>)
        .add_observer(forget_trail::<GrassCutter>);
    app.register_type::<GrassTrampler>()
        .register_type::<TramplerShape>()
        .register_type::<GrassCutter>()
        .register_type::<TrampleTrail>()
        .register_type::<TrampleSettings>()
        .init_resource::<TrampleSettings>()
        .init_resource::<TrampleMap>()
        .init_resource::<Reported>();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GrassWindPlugin;

    /// The warnings' memory of a trampler ends with it: bad tramplers spawned, warned
    /// of and despawned leave nothing behind (as many again would be kept otherwise).
    #[test]
    fn warnings_forget_despawned_entities() {
        let mut app = App::new();
        app.add_plugins((MinimalPlugins, TransformPlugin, GrassWindPlugin::default()));
        let bad: Vec<Entity> = (0..50)
            .map(|i| {
                let trampler = GrassTrampler {
                    radius: f32::NAN,
                    ..default()
                };
                app.world_mut()
                    .spawn((trampler, Transform::from_xyz(i as f32, 0.0, 0.0)))
                    .id()
            })
            .collect();
        app.update();
        assert_eq!(app.world().resource::<Reported>().entities.len(), 50);
        // One good trampler stays for the first half; then none is left at all.
        let good = app
            .world_mut()
            .spawn((GrassTrampler::default(), Transform::default()))
            .id();
        for e in &bad[..25] {
            app.world_mut().despawn(*e);
        }
        app.update();
        assert_eq!(app.world().resource::<Reported>().entities.len(), 25);
        for e in &bad[25..] {
            app.world_mut().despawn(*e);
        }
        app.world_mut().despawn(good);
        app.world_mut().resource_mut::<TrampleMap>().clear();
        app.update();
        assert!(app.world().resource::<Reported>().entities.is_empty());
    }
}
