//! The material a field is drawn with: Bevy's `StandardMaterial` (lighting, shadows),
//! extended with a vertex shader that lays each blade out from its pose and a fragment
//! shader that holds the ambient light back towards the root and lets the sun through
//! the blades.

use bevy::pbr::{ExtendedMaterial, MaterialExtension};
use bevy::prelude::*;
use bevy::render::render_resource::{AsBindGroup, ShaderType};
use bevy::render::storage::ShaderBuffer;
use bevy::shader::ShaderRef;

use crate::shader::{FIELD_FRAGMENT_SHADER_PATH, FIELD_SHADER_PATH};

/// A field's material: the standard material, its vertices from the model.
pub type GrassFieldMaterial = ExtendedMaterial<StandardMaterial, GrassFieldExtension>;

/// What the field's vertex shader reads: the field's own ground and settings, from which
/// it makes the blades, and the poses the field pass made for them this frame (the winds
/// and the trample map are read by that pass, not here).
#[derive(Asset, AsBindGroup, Reflect, Debug, Clone)]
pub struct GrassFieldExtension {
    /// The field's settings ([`params`](Self::params), as a storage buffer lays them
    /// out), then its ground: its heights above the center, then its density scale, as
    /// `f32`s ([`FieldParams::ground_size`], [`FieldParams::density_size`]); one 0 when
    /// it has neither.
    // Visible to the stages that read it, so that the field's draws count against each
    // stage's storage buffers only what it binds (WebGPU's default is 8 a stage): the
    // vertex shader reads five, the fragment shader this one.
    #[storage(104, read_only, visibility(vertex, fragment))]
    pub ground: Handle<ShaderBuffer>,
    /// The field's settings, as written at the head of [`ground`](Self::ground).
    pub params: FieldParams,
    /// The chunk number in each slot, a `u32` each (`u32::MAX`: none), then each slot's
    /// chunk seed: a chunk's mesh tag is its slot ([`FieldSlots`](crate::field::FieldSlots)).
    #[storage(107, read_only, visibility(vertex))]
    pub slots: Handle<ShaderBuffer>,
    /// The blades' instances, [`instance_bytes`](crate::field::instance_bytes) each,
    /// [`FieldParams::per_chunk`] a slot, written by the field pass each frame.
    #[storage(108, read_only, visibility(vertex))]
    pub instances: Handle<ShaderBuffer>,
    /// The cameras that draw the fields at less than full detail
    /// ([`FieldCameras`](crate::field::FieldCameras)), shared by every field.
    #[storage(110, read_only, visibility(vertex))]
    pub cameras: Handle<ShaderBuffer>,
    /// The blades each view draws this frame, kept by the field cull
    /// ([`FieldDrawn`](crate::field::FieldDrawn)), shared by every field.
    #[storage(111, read_only, visibility(vertex))]
    pub drawn: Handle<ShaderBuffer>,
}

impl GrassFieldExtension {
    /// A field's material extension from its buffer and settings; its slots, poses and
    /// cameras are given by the field pass's slots when they first see the field, and
    /// the kept blades by the field plugin.
    pub fn new(ground: Handle<ShaderBuffer>, params: FieldParams) -> Self {
        Self {
            ground,
            params,
            slots: Handle::default(),
            instances: Handle::default(),
            cameras: Handle::default(),
            drawn: Handle::default(),
        }
    }
}

/// A field's settings as the shader reads them.
#[derive(ShaderType, Reflect, Debug, Clone, Copy, PartialEq)]
pub struct FieldParams {
    /// The colour at the root, linear RGBA.
    pub root_color: Vec4,
    /// The colour at the tip, linear RGBA.
    pub tip_color: Vec4,
    /// The field's center, where its entity was when it was built.
    pub center: Vec3,
    /// Segments per blade.
    pub segments: u32,
    /// `FieldSpec::half_size`.
    pub half_size: Vec2,
    /// `FieldSpec::chunk_size`.
    pub chunk_size: f32,
    /// Chunks along X: a chunk's number (its mesh tag) is X + Z × columns.
    pub columns: u32,
    /// `FieldSpec::blades_per_chunk`.
    pub per_chunk: u32,
    /// `FieldSpec::strata`.
    pub strata: u32,
    /// `grass_wind::scatter::seed::field_key` of the seed.
    pub field_key: u32,
    /// 1 where blades stand along the ground's normal.
    pub follow_normal: u32,
    /// The ranges blades are drawn from (start, end).
    pub height: Vec2,
    /// Widths.
    pub width: Vec2,
    /// Stiffnesses.
    pub stiffness: Vec2,
    /// Exponents.
    pub exponent: Vec2,
    /// Shades.
    pub shade: Vec2,
    /// `FieldSpec::normal_step`.
    pub normal_step: f32,
    /// The influence curve (0 linear, 1 power, 2 power plus linear).
    pub curve: u32,
    /// The heights' grid (columns, rows); 0 × 0 for flat ground.
    pub ground_size: UVec2,
    /// The density scale's grid, after the heights'; 0 × 0 for none.
    pub density_size: UVec2,
    /// How much of the width is left at the tip.
    pub tip_width: f32,
    /// 1 when far chunks are drawn at a lower level of detail, else 0.
    pub lod: u32,
    /// Where the far level starts taking over from the near one.
    pub lod_start: f32,
    /// Where the near level is gone.
    pub lod_end: f32,
    /// Where blades start fading out (`f32::MAX` never).
    pub fade_start: f32,
    /// Where they are gone.
    pub fade_end: f32,
    /// Where blades' shadows start thinning out (`f32::MAX` never: `FieldShadows::Full`).
    pub shadow_start: f32,
    /// Where the last blade's shadow is gone.
    pub shadow_end: f32,
    /// The first blades of a chunk that the far level draws (0 without a LOD).
    pub far_blades: u32,
    /// `FieldSpec::patches`' size (0: no patches), height, shade and bare share.
    pub patch_size: f32,
    /// How much heights vary between patches.
    pub patch_height: f32,
    /// How much shades vary between patches.
    pub patch_shade: f32,
    /// The share of the ground left bare.
    pub patch_bare: f32,
    /// The dry colour (`FieldDryness::color`, linear).
    pub dry_color: Vec4,
    /// The share of a living blade's length gone dry, from the tip.
    pub dry_tips: f32,
    /// The share of blades that are dead.
    pub dead: f32,
    /// `FieldSpec::clumps`' size (0: no clumps).
    pub clump_size: f32,
    /// The clumps' pull.
    pub clump_pull: f32,
    /// How much widths vary between patches.
    pub patch_width: f32,
    /// `GrassField::twist`.
    pub twist: f32,
    /// The colour patches' colour (`FieldHues::color`, linear).
    pub hue_color: Vec4,
    /// Their size (0: none).
    pub hue_size: f32,
    /// Their amount.
    pub hue_amount: f32,
    /// The share of their turn a blade of grass takes.
    pub hue_grass: f32,
    /// The share of flowers (`FieldPlants`).
    pub flowers: f32,
    /// The share of seed heads.
    pub seed_heads: f32,
    /// The flowers' colour, linear.
    pub flower_color: Vec4,
    /// The seed heads' colour, linear.
    pub seed_color: Vec4,
    /// The flowers' width.
    pub flower_size: f32,
    /// `FieldLight::rounding`.
    pub rounding: f32,
    /// `FieldLight::root_ambient`.
    pub root_ambient: f32,
    /// `FieldLight::translucency`.
    pub translucency: f32,
    /// Where the lasting edits' mask starts in the field's buffer, in floats after the
    /// settings (`EditMask::gpu_floats`).
    pub edit_offset: u32,
    /// The slots of its hash table of tiles (a power of two); 0: no edits.
    pub edit_slots: u32,
    /// The most probes a lookup in it takes.
    pub edit_probes: u32,
    /// One over its cell size.
    pub edit_inv_cell: f32,
    /// The field's ground mesh's lookup grid ([`GroundTriangles`]): its lowest corner,
    /// relative to the center.
    ///
    /// [`GroundTriangles`]: grass_wind::scatter::GroundTriangles
    pub mesh_lo: Vec2,
    /// Its cells along X and Z (0 × 0: no mesh).
    pub mesh_size: UVec2,
    /// Where its floats start in the ground (`GroundTriangles::gpu_floats`).
    pub mesh_offset: u32,
    /// Where its triangles start in the ground.
    pub mesh_triangles: u32,
    /// One over its cell's side.
    pub mesh_inv_cell: f32,
    /// Whether the field is turned or scaled (`FieldLayout::is_turned`): its blades'
    /// roots go through `basis`, their ups through `normal_basis`, and their yaws turn by
    /// `yaw_turn`.
    pub turned: u32,
    /// How far the field is turned about +Y (`FieldLayout::yaw`).
    pub yaw_turn: f32,
    /// 1 where the blades' instances keep the previous frame's pose as well
    /// ([`FieldLayout::previous`](crate::field::FieldLayout::previous)).
    pub previous: u32,
    /// The field's rotation and scale (`FieldLayout::basis`).
    pub basis: Mat3,
    /// Its inverse transpose (`FieldLayout::normal_basis`).
    pub normal_basis: Mat3,
}

impl MaterialExtension for GrassFieldExtension {
    fn vertex_shader() -> ShaderRef {
        FIELD_SHADER_PATH.into()
    }

    fn fragment_shader() -> ShaderRef {
        FIELD_FRAGMENT_SHADER_PATH.into()
    }

    fn prepass_vertex_shader() -> ShaderRef {
        FIELD_SHADER_PATH.into()
    }

    fn deferred_vertex_shader() -> ShaderRef {
        FIELD_SHADER_PATH.into()
    }

    fn deferred_fragment_shader() -> ShaderRef {
        FIELD_FRAGMENT_SHADER_PATH.into()
    }
}
