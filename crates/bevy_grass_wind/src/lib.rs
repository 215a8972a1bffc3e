//! Grass that bends in the wind, for Bevy.
//!
//! Add [`GrassWindPlugin`], spawn a [`Wind`] and some [`Blade`]s: every tick each blade
//! gets a [`BladePose`], its joints and segment transforms in world space, computed from
//! the blade-and-wind model of the [`grass_wind`] crate.
//!
//! # Getting started
//!
//! ```
//! use bevy::prelude::*;
//! use bevy_grass_wind::prelude::*;
//!
//! let mut app = App::new();
//! app.add_plugins((MinimalPlugins, TransformPlugin, GrassWindPlugin::default()));
//!
//! app.world_mut().spawn(Wind::default()); // the model's wind, exactly
//! let blade = app
//!     .world_mut()
//!     .spawn((Blade::new(1.0, 8), Transform::from_xyz(2.0, 0.0, 3.0)))
//!     .id();
//! app.world_mut().spawn((
//!     Blade::new(0.6, 5).with_influence(Influence::Power(2.0)),
//!     Transform::default(),
//! ));
//!
//! app.update();
//! let pose = app.world().get::<BladePose>(blade).unwrap();
//! assert_eq!(pose.joints().len(), 9);
//! assert_eq!(pose.joints()[0], Vec3::new(2.0, 0.0, 3.0));
//! assert_eq!(pose.segments().len(), 8);
//! ```
//!
//! # What the plugin does
//!
//! | set ([`GrassWindSystems`]) | work |
//! |---|---|
//! | `Winds` | reads the clock ([`GrassClock`]) and every [`Wind`]; tabulates each wind's hashes for the tick in [`WindFrame`] |
//! | `Poses` | writes every [`BladePose`], in parallel, in place |
//! | `Attachments` | moves every [`BladeAttachment`] to its point on its blade |
//!
//! The sets run in `PostUpdate` by default (or the schedule given to
//! [`GrassWindPlugin::new`]), after `TransformSystems::Propagate`.
//!
//! - Winds add as horizontal vectors (the sum's length clamped to 1). A [`Wind`] with a
//!   region ([`WindRegion`]) is local to its entity's position, with a falloff, and may
//!   blow radially. A wind with a wave speed sends its gusts across the field.
//! - [`GrassClock`] takes the time from `Time` (virtual: pause and speed apply) or from
//!   the game, such as a server's clock.
//! - [`WindFrame`] answers gameplay's questions: [`WindFrame::wind_at`],
//!   [`WindFrame::pose_at`].
//! - A blade or wind with a value out of range is reported once with `warn!`, and the
//!   blade is left standing straight; nothing panics and no NaN reaches a transform.
//!
//! # Plugins
//!
//! | plugin | feature | what it adds |
//! |---|---|---|
//! | [`GrassWindPlugin`] | | the clock, the wind frame, the poses, attachments; with Bevy's `AssetPlugin` and feature `presets`, RON presets as assets ([`presets`]) |
//! | [`patch::GrassPatchPlugin`] | `render` | [`patch::GrassPatch`] meshes of CPU-posed blades |
//! | [`field::GrassFieldPlugin`] | `render` | [`field::GrassField`]s of GPU-drawn blades (added by [`GrassWindPlugin`] where the app has Bevy's PBR) |
//! | `net::GrassServerPlugin`, `net::GrassClientPlugin` | `replicon` | a server's grass shared with its clients, bit for bit |
//!
//! The other plugins run in the schedule given to [`GrassWindPlugin`].
//!
//! # Feature flags
//!
//! | flag | what it adds |
//! |---|---|
//! | `render` (default) | [`field`]: GPU fields of any size; [`patch`]: blades drawn as ribbons in patch meshes, lit by Bevy's PBR; [`shader`]: the model in WGSL |
//! | `presets` (default) | [`presets`]: [`presets::GrassPreset`] files (RON) as Bevy assets; with `render`, field styles ([`field::FieldStyle`]) |
//! | `avian` | [`avian`]: an avian3d collider with a `ColliderTrampler` tramples the grass in its shape |
//! | `rapier` | [`rapier`]: the same for a bevy_rapier3d collider |
//! | `serde` | `Serialize` and `Deserialize` on the edits ([`field::GrassEdit`], [`field::GrassBrush`], [`field::EditAction`]) |
//! | `replicon` | [`net`]: a server's clock, winds, trample map and edits shared with its clients through bevy_replicon |
//!
//! # Modules
//!
//! [`Blade`] and [`Wind`] are what a game spawns; [`BladePose`] is what the plugin
//! writes; [`WindFrame`] answers gameplay's questions; [`BladeAttachment`] follows a
//! blade. Each lives in a module of its own, re-exported here. [`trample`] (part of
//! [`GrassWindPlugin`]) lets tramplers and cutters flatten and cut the grass, with a
//! map that gameplay can ask.

mod attachments;
#[cfg(feature = "avian")]
pub mod avian;
mod blade;
#[cfg(feature = "render")]
pub mod field;
mod frame;
#[doc(hidden)]
pub mod headless;
#[cfg(feature = "replicon")]
pub mod net;
#[cfg(feature = "render")]
pub mod patch;
mod plugin;
mod pose;
mod poses;
#[cfg(feature = "presets")]
pub mod presets;
#[cfg(feature = "rapier")]
pub mod rapier;
mod schedule;
mod settings;
#[cfg(feature = "render")]
pub mod shader;
pub mod trample;
mod wind;

pub use attachments::{BladeAttachment, BladeAttachments};
pub use blade::Blade;
pub use frame::{WindCover, WindFrame};
pub use grass_wind::{self, Influence, NoiseLayer, RegionShape, WindModel, WindNoise, WindRegion};
pub use plugin::{FIELDS_AFTER_RENDERER, GrassWindPlugin};
pub use pose::{BladeFault, BladePose};
pub use schedule::{GrassWindSchedule, GrassWindSystems};
pub use settings::{GrassClock, GrassWindSettings, Solver, UnknownSolver};
pub use wind::Wind;

/// The types a game uses: `use bevy_grass_wind::prelude::*;`.
pub mod prelude {
    #[cfg(feature = "render")]
    pub use crate::field::{
        DrawnBlade, DrawnBlades, EditAction, FieldBladeAnchor, FieldBlades, FieldGroundExtension,
        FieldHorizon, FieldQuality, FieldSoil, GrassBrush, GrassEdit, GrassField, GrassFieldEdits,
        GrassFieldPlugin, ReadDrawnBlades,
    };
    #[cfg(all(feature = "render", feature = "presets"))]
    pub use crate::field::{FieldStyle, FieldStyleHandle};
    #[cfg(feature = "presets")]
    pub use crate::presets::GrassPreset;
    pub use crate::trample::{GrassCutter, GrassTrampler, TrampleMap};
    pub use crate::{
        Blade, BladeAttachment, BladePose, GrassClock, GrassWindPlugin, GrassWindSettings,
        GrassWindSystems, Influence, NoiseLayer, Solver, Wind, WindFrame, WindModel, WindNoise,
        WindRegion,
    };
}

/// The README's code, compiled and run as a doctest so it cannot rot.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
