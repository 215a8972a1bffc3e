//! Patches of CPU-posed blades (feature `render`): each [`GrassPatch`] is one mesh of
//! tapered ribbons, one per member blade ([`InPatch`]), rewritten in place from the
//! blades' poses every tick. The meshes are drawn by Bevy's renderer like any other.
//!
//! ```no_run
//! use bevy::prelude::*;
//! use bevy_grass_wind::prelude::*;
//! use bevy_grass_wind::patch::{GrassPatch, GrassPatchPlugin, Scatter};
//!
//! fn setup(mut commands: Commands) {
//!     commands.spawn(Wind::default());
//!     let patch = commands.spawn(GrassPatch::default()).id();
//!     Scatter { count: 5_000, ..Scatter::default() }.spawn(&mut commands, patch, Vec3::ZERO);
//! }
//!
//! App::new()
//!     .add_plugins((DefaultPlugins, GrassWindPlugin::default(), GrassPatchPlugin))
//!     .add_systems(Startup, setup)
//!     .run();
//! ```

mod components;
mod mesh;
mod plugin;
mod scatter;

pub use components::{BladeLook, GrassPatch, InPatch, PatchBlades};
pub use plugin::{GrassPatchPlugin, GrassPatchSystems};
pub use scatter::Scatter;
