//! The material a field is drawn with: Bevy's `StandardMaterial` (lighting, shadows),
//! extended with the model's vertex shader.

use bevy::pbr::{ExtendedMaterial, MaterialExtension};
use bevy::prelude::*;
use bevy::render::render_resource::{AsBindGroup, ShaderType};
use bevy::render::storage::ShaderBuffer;
use bevy::shader::ShaderRef;

use crate::shader::FIELD_SHADER_PATH;

/// A field's material: the standard material, its vertices from the model.
pub type FieldMaterial = ExtendedMaterial<StandardMaterial, GrassFieldMaterial>;

/// What the field's vertex shader reads: the frame's winds and the trample map (shared
/// by every field), and the field's own blades and settings.
#[derive(Asset, AsBindGroup, Reflect, Debug, Clone)]
pub struct GrassFieldMaterial {
    /// `grass_wind::gpu::GpuWinds::wind_bytes`.
    #[storage(100, read_only)]
    pub winds: Handle<ShaderBuffer>,
    /// `grass_wind::gpu::GpuWinds::layer_bytes`.
    #[storage(101, read_only)]
    pub layers: Handle<ShaderBuffer>,
    /// `grass_wind::gpu::GpuWinds::hash_bytes`.
    #[storage(102, read_only)]
    pub hashes: Handle<ShaderBuffer>,
    /// The number of winds, in the first of four `u32`s.
    #[storage(103, read_only)]
    pub wind_count: Handle<ShaderBuffer>,
    /// The field's blades, 32 bytes each (`grass_wind::gpu::FieldBlade::pack`).
    #[storage(104, read_only)]
    pub blades: Handle<ShaderBuffer>,
    /// The field's settings.
    #[uniform(105)]
    pub params: FieldParams,
    /// The trample map near the cameras (`FieldTrample::buffer`), shared by every
    /// field.
    #[storage(106, read_only)]
    pub trample: Handle<ShaderBuffer>,
}

/// A field's settings as the shader reads them.
#[derive(ShaderType, Reflect, Debug, Clone, Copy, PartialEq)]
pub struct FieldParams {
    /// The colour at the root, linear RGBA.
    pub root_color: Vec4,
    /// The colour at the tip, linear RGBA.
    pub tip_color: Vec4,
    /// Segments per blade.
    pub segments: u32,
    /// The influence curve (0 linear, 1 power, 2 power plus linear).
    pub curve: u32,
    /// How much of the width is left at the tip.
    pub tip_width: f32,
    /// 1 when far chunks are drawn at a lower level of detail, else 0.
    pub lod: u32,
    /// Where the far level starts fading in (and the near one out).
    pub lod_start: f32,
    /// Where the near level is gone.
    pub lod_end: f32,
    /// Where blades start fading out (`f32::MAX` never).
    pub fade_start: f32,
    /// Where they are gone.
    pub fade_end: f32,
}

impl MaterialExtension for GrassFieldMaterial {
    fn vertex_shader() -> ShaderRef {
        FIELD_SHADER_PATH.into()
    }

    fn prepass_vertex_shader() -> ShaderRef {
        FIELD_SHADER_PATH.into()
    }

    fn deferred_vertex_shader() -> ShaderRef {
        FIELD_SHADER_PATH.into()
    }
}
