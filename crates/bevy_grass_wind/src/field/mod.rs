//! Fields of grass drawn by the GPU (feature `render`): a [`GrassField`] fills a
//! rectangle with blades from a seed, in chunks that Bevy culls one by one, and bends
//! them in a vertex shader that runs the same model as the CPU (`bevy_grass_wind::model`,
//! see [`crate::shader`]). Blade data goes to the GPU once, when the field is built;
//! each frame the CPU uploads only the winds, a few KiB whatever the number of blades,
//! and the trample map's cells that changed near each camera ([`FieldTrample`]).
//! [`GrassFields`] answers where a drawn blade is, with the same numbers the shader used,
//! and a [`FieldBladeAnchor`] makes a CPU twin of a drawn blade for attachments.
//!
//! ```no_run
//! use bevy::prelude::*;
//! use bevy_grass_wind::field::{GrassField, GrassFieldPlugin};
//! use bevy_grass_wind::prelude::*;
//!
//! App::new()
//!     .add_plugins((DefaultPlugins, GrassWindPlugin::default(), GrassFieldPlugin))
//!     .add_systems(Startup, |mut commands: Commands| {
//!         commands.spawn(Wind::default());
//!         commands.spawn(GrassField::default()); // 40 × 40 units, 400 blades a unit²
//!     })
//!     .run();
//! ```

mod anchor;
mod build;
mod component;
mod material;
mod plugin;
mod query;
mod render;
mod trample;
mod winds;

pub use anchor::FieldBladeAnchor;
pub use build::{FieldBlades, FieldChunkOf, FieldChunks, FieldLevel};
pub use component::{FieldCurve, FieldHeightmap, FieldLod, GrassField, HeightFn};
pub use material::{FieldMaterial, FieldParams, GrassFieldMaterial};
pub use plugin::{GrassFieldPlugin, GrassFieldSystems};
pub use query::{FieldBladeRef, GrassFields};
pub use trample::{FieldTrample, FieldTrampleSettings};
pub use winds::FieldWinds;
