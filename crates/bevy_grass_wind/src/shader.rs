//! The model in WGSL (feature `render`): one shader module, `bevy_grass_wind::model`,
//! that runs the fast solver and the winds exactly as the CPU does, reading the frame's
//! winds as [`grass_wind::gpu::GpuWinds`] packs them.
//!
//! A shader imports it by name (naga_oil, as Bevy's own shaders are imported):
//!
//! ```wgsl
//! #import bevy_grass_wind::model::{wind_at, blade_bend, segment_offset, influence_coefficient}
//! ```
//!
//! and sets the shader def [`WIND_GROUP_DEF`] to the bind group that holds the winds,
//! at bindings 100 (`array<GpuWind>`), 101 (`array<GpuLayer>`), 102 (`array<f32>`, the
//! hashes) and 103 (a `vec4<u32>` uniform whose `x` is the number of winds).

/// The WGSL source of `bevy_grass_wind::model`.
pub const MODEL_WGSL: &str = include_str!("shaders/model.wgsl");

/// The path the model is imported by.
pub const MODEL_IMPORT_PATH: &str = "bevy_grass_wind::model";

/// The shader def naming the bind group of the winds.
pub const WIND_GROUP_DEF: &str = "GRASS_WIND_GROUP";

/// The bindings of the winds, in the bind group [`WIND_GROUP_DEF`] names: the winds, the
/// layers, the hashes and the count.
pub const WIND_BINDINGS: [u32; 4] = [100, 101, 102, 103];
