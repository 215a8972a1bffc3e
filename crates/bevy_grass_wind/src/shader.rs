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
//! The winds are storage buffers at bindings 100 (`array<GpuWind>`), 101
//! (`array<GpuLayer>`) and 102 (`array<f32>`, the hashes), and a uniform buffer at 103 (a
//! `vec4<u32>` whose `x` is the number of winds), of the material's bind group, or of the
//! group the shader def [`WIND_GROUP_DEF`] names.

/// The WGSL source of `bevy_grass_wind::model`.
pub const MODEL_WGSL: &str = include_str!("shaders/model.wgsl");

/// The path the model is imported by.
pub const MODEL_IMPORT_PATH: &str = "bevy_grass_wind::model";

/// The WGSL source of `bevy_grass_wind::field`: a field's blades and vertices
/// (`make_blade`, `blade_pose`, `field_vertex`, `field_blade_scale`), which the field pass
/// and the field's vertex shader import. It reads the field's settings
/// (`FieldParams` of the `field` module) and ground (binding 104), its slots (107)
/// and its instances (108) from the group `MATERIAL_BIND_GROUP` names; `blade_pose` reads
/// the winds too.
pub const FIELD_COMMON_WGSL: &str = include_str!("shaders/field_common.wgsl");

/// The path `FIELD_COMMON_WGSL` is imported by.
pub const FIELD_IMPORT_PATH: &str = "bevy_grass_wind::field";

/// The shader def naming the bind group of the winds.
pub const WIND_GROUP_DEF: &str = "GRASS_WIND_GROUP";

/// The bindings of the winds, in the bind group [`WIND_GROUP_DEF`] names: the winds, the
/// layers, the hashes and the count.
pub const WIND_BINDINGS: [u32; 4] = [100, 101, 102, 103];

/// The asset path of a field's vertex shader (main pass, prepass and shadows).
pub const FIELD_SHADER_PATH: &str = "embedded://bevy_grass_wind/shaders/field.wgsl";

/// The asset path of a field's fragment shader (main pass).
pub const FIELD_FRAGMENT_SHADER_PATH: &str =
    "embedded://bevy_grass_wind/shaders/field_fragment.wgsl";

/// The asset path of the fragment shader of the ground under a field
/// (`FieldGroundExtension`).
pub const FIELD_GROUND_SHADER_PATH: &str = "embedded://bevy_grass_wind/shaders/field_ground.wgsl";

/// The asset path of the field pass's compute shader.
pub const FIELD_PASS_SHADER_PATH: &str = "embedded://bevy_grass_wind/shaders/field_pass.wgsl";

/// The WGSL source of the field pass (`main`), which poses the blades of the chunks in
/// view into their field's instances; composed with `MATERIAL_BIND_GROUP` and
/// [`WIND_GROUP_DEF`] 0 and the def `FIELD_PASS`.
pub const FIELD_PASS_WGSL: &str = include_str!("shaders/field_pass.wgsl");

/// The asset path of the field cull's compute shader, which keeps each camera's blades.
pub const FIELD_CULL_SHADER_PATH: &str = "embedded://bevy_grass_wind/shaders/field_cull.wgsl";

/// The asset path of the drawn blades' readback compute shader (for the cameras with
/// `field::ReadDrawnBlades`), which lays out the blades a camera's main view drew by the
/// field's own vertex function.
pub const FIELD_READ_SHADER_PATH: &str = "embedded://bevy_grass_wind/shaders/field_read.wgsl";

/// Adds the model and the field's shaders to the app's shaders.
pub(crate) fn load_field_shaders(app: &mut bevy::app::App) {
    bevy::shader::load_shader_library!(app, "shaders/model.wgsl");
    bevy::shader::load_shader_library!(app, "shaders/field_common.wgsl");
    bevy::asset::embedded_asset!(app, "shaders/field.wgsl");
    bevy::asset::embedded_asset!(app, "shaders/field_fragment.wgsl");
    bevy::asset::embedded_asset!(app, "shaders/field_ground.wgsl");
    bevy::asset::embedded_asset!(app, "shaders/field_pass.wgsl");
    bevy::asset::embedded_asset!(app, "shaders/field_cull.wgsl");
    bevy::asset::embedded_asset!(app, "shaders/field_read.wgsl");
}
