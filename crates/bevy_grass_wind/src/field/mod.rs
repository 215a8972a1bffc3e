//! Fields of grass drawn by the GPU (feature `render`): a [`GrassField`] fills a
//! rectangle with blades from a seed, in chunks that Bevy culls one by one. No blade is
//! stored, on the GPU or the CPU: the shaders make each from the field's seed, its chunk
//! and its index ([`BladeId`]), as [`FieldLayout::blade`] does, so a field's memory is
//! its ground's whatever its size, plus the poses of the chunks in view. Once a frame a
//! compute pass, the field pass, bends each blade of each chunk in view (of a camera or
//! a shadow) by the same model as the CPU (`bevy_grass_wind::model`, see
//! [`crate::shader`]), once a blade, into its field's instances ([`FieldSlots`]); every
//! pass that draws the blade only lays its ribbon out from that pose, and the motion
//! vectors come from the previous frame's. Then a second compute pass, the field cull,
//! keeps for each camera the blades it draws (in its frustum, widened for the blades whose
//! shadows may fall into it, kept by its fade and level of detail), compacted
//! ([`FieldDrawn`]), and each chunk is drawn for the camera and for each of its shadow
//! maps by one indirect draw of as many instances of one blade's ribbon
//! (the field's own render command). A camera with [`ReadDrawnBlades`] gets what it drew back as
//! [`DrawnBlades`]. Only the chunks within the
//! field's draw range of a camera are spawned ([`FieldStream`]). Each frame the CPU uploads only the winds, a few KiB
//! whatever the number of blades, and the trample map's cells that changed near each
//! camera ([`FieldTrample`]).
//! [`FieldBlades`] answers where a drawn blade is, with the same numbers the shader used,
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

mod blades;
mod edits;
mod plugin;
mod queries;
mod render;
mod spec;
mod streaming;

// The modules by their own names, as the field's other modules (and its render world)
// reach them: the spec and look, the blades made on the CPU, what follows the cameras,
// the CPU's answers.
use blades::{baked, buffer, build, layout, params};
use queries::{anchor, query, readback};
use spec::{component, ground, horizon, material, mesh, quality, thin, variety};
#[cfg(feature = "presets")]
use spec::{style, style_apply};
use streaming::{cameras, drawn, previous, reach, slots, stream, support, trample, winds};

pub use anchor::FieldBladeAnchor;
pub use baked::MAX_IMAGE_SAMPLES;
pub use build::{FieldChunkBlades, FieldChunkCell, FieldChunkOf, FieldChunks, FieldLevel};
pub use cameras::{FieldCamera, FieldCameras, MAX_FIELD_CAMERAS};
pub use component::{
    FieldCurve, FieldDryness, FieldHeightmap, FieldLod, FieldShadows, GrassField, HeightFn,
    MeshGround,
};
pub use drawn::{COUNTS_EVERY, DRAWN_BYTES, FieldDrawn, MAX_FIELD_VIEWS};
#[cfg(feature = "replicon")]
pub(crate) use edits::RemoteEdits;
pub use edits::{EditAction, GrassBrush, GrassEdit, GrassEditError, GrassFieldEdits, apply_edit};
pub use grass_wind::scatter::{BladeId, FieldClumps, FieldSpec, FieldVariation};
pub use ground::{
    FieldGroundExtension, FieldGroundMaterial, FieldGroundOf, FieldGroundUniform, FieldSoil,
    MAX_SOIL_QUADS,
};
pub use horizon::FieldHorizon;
pub use layout::{FieldLayout, HEIGHT_FN_SPACING, MAX_GROUND_SAMPLES};
pub use material::{FieldParams, GrassFieldExtension, GrassFieldMaterial};
pub use plugin::{GrassFieldPlugin, GrassFieldSystems};
pub use quality::{FieldQuality, MEDIUM_SHADOW_DISTANCE, QualityTier};
pub use query::{FieldBladeRef, FieldBlades};
pub use readback::{DrawnBlade, DrawnBlades, MAX_DRAWN_READ_WORDS, ReadDrawnBlades};
pub use render::FieldFrameStats;

/// The fields' render-world types, for the crate's own tests and tools: not part of the
/// API (they change with the renderer).
#[doc(hidden)]
pub mod render_world {
    pub use super::render::{
        DrawField, DrawFieldChunk, DrawFieldPrepass, FieldCullUndercount, FieldDraws,
        FieldGpuObjects, FieldItems, FieldMainPipeline, SLOT_DRAWS, SetFieldMaterialBindGroup,
    };
}
pub use slots::{FieldPassSettings, FieldSlots, INSTANCE_HEAD_BYTES, NO_SLOT, instance_bytes};
pub use stream::{FieldStats, FieldStream, FieldsUnsupported, MAX_UNFADED_CHUNKS, UNFADED_RANGE};
#[cfg(feature = "presets")]
pub use style::{FieldStyle, FieldStyleError, FieldStyleHandle, FieldStyleLoader, StyleHues};
pub use support::DEFAULT_BINDING_BYTES;
pub use trample::{FieldTrample, FieldTrampleSettings};
pub use variety::{
    EAR_START, EAR_WIDTH, FieldHues, FieldLight, FieldPlant, FieldPlants, STEM_WIDTH,
};
pub use winds::FieldWinds;
