//! Trampling and cutting: grass that remembers what walked through it, as MODEL.md's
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
use grass_wind::trample::{TrampleCell, TrampleCells, TrampleParams, check_cutter, check_trampler};

use crate::frame::WindFrame;

/// Tramples the grass under its entity: each tick, the disc of `radius` it swept since
/// the last tick, at depth up to `strength` (MODEL.md's ρ and q).
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default, Debug)]
#[require(Transform, TrampleTrail)]
pub struct GrassTrampler {
    /// The footprint's radius ρ ∈ (0, 64] in world units.
    pub radius: f32,
    /// The depth q ∈ (0, 1] at the footprint's centre.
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
/// `radius` it swept since the last tick (MODEL.md's ρ and κ).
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

/// The trample map's settings: MODEL.md's cell side h, recovery T_r, flatten λ and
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
        let p = TrampleParams::default();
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
}

/// Why saved cells could not be loaded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrampleLoadError {
    /// Not a saved map, or of another version.
    #[error("not a saved trample map (the header is missing or of another version)")]
    Header,
    /// Shorter than its cells.
    #[error("the saved trample map is cut short: {0} bytes, {1} needed")]
    Short(usize, usize),
    /// Saved with another cell size than the settings in use.
    #[error("the saved trample map has cells of {saved} m, the settings {current} m")]
    CellSize {
        /// The saved map's cell size.
        saved: f32,
        /// The settings' cell size.
        current: f32,
    },
}

const MAGIC: &[u8; 8] = b"GWTRAMP1";
const CELL_BYTES: usize = 4 + 4 + 8 + 4 + 4 + 8 + 4 + 8;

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

    /// The cells as bytes, to persist a trail (little-endian, sorted, versioned).
    pub fn save(&self) -> Vec<u8> {
        let cells = self.cells.cells();
        let mut out = Vec::with_capacity(16 + cells.len() * CELL_BYTES);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&self.cells.params().cell_size.to_le_bytes());
        out.extend_from_slice(&(cells.len() as u32).to_le_bytes());
        for ((i, k), c) in cells {
            out.extend_from_slice(&i.to_le_bytes());
            out.extend_from_slice(&k.to_le_bytes());
            out.extend_from_slice(&c.depth.to_le_bytes());
            out.extend_from_slice(&c.direction.x.to_le_bytes());
            out.extend_from_slice(&c.direction.y.to_le_bytes());
            out.extend_from_slice(&c.stamped.to_le_bytes());
            out.extend_from_slice(&c.keep.to_le_bytes());
            out.extend_from_slice(&c.cut.to_le_bytes());
        }
        out
    }

    /// Puts saved cells back (from [`save`](Self::save)), replacing the map's. A saved
    /// cell out of range is skipped.
    ///
    /// # Errors
    /// When the bytes are not a saved map or were saved with another cell size; the map
    /// is then left as it was.
    pub fn load(&mut self, bytes: &[u8]) -> Result<(), TrampleLoadError> {
        if bytes.len() < 16 || &bytes[..8] != MAGIC {
            return Err(TrampleLoadError::Header);
        }
        let f32_at =
            |at: usize| f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap_or_default());
        let i32_at =
            |at: usize| i32::from_le_bytes(bytes[at..at + 4].try_into().unwrap_or_default());
        let f64_at =
            |at: usize| f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap_or_default());
        let saved = f32_at(8);
        let current = self.cells.params().cell_size;
        if saved != current {
            return Err(TrampleLoadError::CellSize { saved, current });
        }
        let count = u32::from_le_bytes(bytes[12..16].try_into().unwrap_or_default()) as usize;
        let needed = count
            .checked_mul(CELL_BYTES)
            .and_then(|n| n.checked_add(16))
            .unwrap_or(usize::MAX);
        if bytes.len() < needed {
            return Err(TrampleLoadError::Short(bytes.len(), needed));
        }
        let cells = (0..count).map(|n| {
            let at = 16 + n * CELL_BYTES;
            (
                (i32_at(at), i32_at(at + 4)),
                TrampleCell {
                    depth: f64_at(at + 8),
                    direction: Vec2::new(f32_at(at + 16), f32_at(at + 20)),
                    stamped: f64_at(at + 24),
                    keep: f32_at(at + 32),
                    cut: f64_at(at + 36),
                },
            )
        });
        self.cells.clear();
        self.cells.insert_cells(cells);
        Ok(())
    }
}

/// Faults reported once per entity (and the settings' once per value).
#[derive(Default)]
pub(crate) struct Reported {
    entities: HashMap<Entity, String>,
    /// The settings' fault last reported (a message: NaN settings never equal
    /// themselves).
    settings: Option<String>,
}

impl Reported {
    fn once(&mut self, entity: Entity, message: impl FnOnce() -> String) {
        let message = message();
        if self.entities.get(&entity) != Some(&message) {
            warn!("{message}");
            self.entities.insert(entity, message);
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
    mut reported: Local<Reported>,
) {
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
    map.time = t;
    for (entity, transform, mut trail, trampler, cutter) in &mut tramplers {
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
            match check_trampler(trampler.radius, trampler.strength) {
                Ok(()) => {
                    let report = map
                        .cells
                        .stamp(from, here, trampler.radius, trampler.strength, t);
                    if report.teleported {
                        reported.once(entity, || {
                            format!(
                                "GrassTrampler on {entity}: it moved {} m in one tick (more than {} m); only where it arrived is trampled",
                                from.distance(here),
                                grass_wind::trample::MAX_SWEEP
                            )
                        });
                    }
                }
                Err(e) => reported.once(entity, || {
                    format!("GrassTrampler on {entity}: {e}; it tramples nothing")
                }),
            }
        }
        if let Some(cutter) = cutter {
            match check_cutter(cutter.radius, cutter.keep) {
                Ok(()) => {
                    map.cells.cut(from, here, cutter.radius, cutter.keep, t);
                }
                Err(e) => reported.once(entity, || {
                    format!("GrassCutter on {entity}: {e}; it cuts nothing")
                }),
            }
        }
    }
    map.cells.sweep(t);
}

/// Registers the types and adds the resources; the system is added by the plugin.
pub(crate) fn build(app: &mut App) {
    app.register_type::<GrassTrampler>()
        .register_type::<GrassCutter>()
        .register_type::<TrampleTrail>()
        .register_type::<TrampleSettings>()
        .init_resource::<TrampleSettings>()
        .init_resource::<TrampleMap>();
}
