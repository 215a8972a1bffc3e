//! A field's settings as its shaders read them ([`FieldParams`]), from the field and its
//! layout.

use std::sync::Arc;

use bevy::prelude::*;
use grass_wind::scatter::{Grid, seed};

use crate::field::component::{FieldDryness, GrassField};
use crate::field::layout::FieldLayout;
use crate::field::material::FieldParams;
use crate::field::thin::Fades;

/// The settings of `field` built as `layout`, with its shadow range `shadows` and its
/// dry grass `dry` (both as checked); the ground's offsets are set by `ground_bytes`.
pub(crate) fn field_params(
    field: &GrassField,
    layout: &FieldLayout,
    (shadows, dry): (Option<(f32, f32)>, FieldDryness),
) -> FieldParams {
    let fades = Fades::of(field);
    let spec = &field.spec;
    let size = |g: &Option<Arc<Grid>>| g.as_deref().map_or(UVec2::ZERO, |g| g.size().into());
    let range = |r: &core::ops::Range<f32>| Vec2::new(r.start, r.end);
    FieldParams {
        root_color: field.root_color.to_linear().to_vec4(),
        tip_color: field.tip_color.to_linear().to_vec4(),
        center: layout.center,
        segments: spec.segments,
        half_size: spec.half_size,
        chunk_size: spec.chunk_size,
        columns: spec.grid().0,
        per_chunk: spec.blades_per_chunk(),
        strata: spec.strata(),
        field_key: seed::field_key(spec.seed),
        follow_normal: u32::from(spec.follow_normal),
        height: range(&spec.height),
        width: range(&spec.width),
        stiffness: range(&spec.stiffness),
        exponent: range(&spec.exponent),
        shade: range(&spec.shade),
        normal_step: spec.normal_step(),
        curve: field.curve.index(),
        ground_size: size(&layout.heights),
        density_size: size(&layout.density),
        tip_width: field.tip_width,
        lod: u32::from(fades.lod.is_some()),
        lod_start: fades.lod.map_or(f32::MAX, |l| l.0),
        lod_end: fades.lod.map_or(f32::MAX, |l| l.1),
        fade_start: fades.fade.map_or(f32::MAX, |f| f.0),
        fade_end: fades.fade.map_or(f32::MAX, |f| f.1),
        shadow_start: shadows.map_or(f32::MAX, |s| s.0),
        shadow_end: shadows.map_or(f32::MAX, |s| s.1),
        far_blades: fades.far_blades,
        dry_color: dry.color.to_linear().to_vec4(),
        dry_tips: dry.tips,
        dead: dry.dead,
        patch_size: spec.variation.map_or(0.0, |p| p.size),
        patch_height: spec.variation.map_or(0.0, |p| p.height),
        patch_shade: spec.variation.map_or(0.0, |p| p.shade),
        patch_bare: spec.variation.map_or(0.0, |p| p.bare),
        patch_width: spec.variation.map_or(0.0, |p| p.width),
        clump_size: spec.clumps.map_or(0.0, |c| c.size),
        clump_pull: spec.clumps.map_or(0.0, |c| c.pull),
        twist: field.twist,
        hue_color: field
            .hues
            .map_or(Vec4::ZERO, |h| h.color.to_linear().to_vec4()),
        hue_size: field.hues.map_or(0.0, |h| h.size),
        hue_amount: field.hues.map_or(0.0, |h| h.amount),
        hue_grass: field.hues.map_or(0.0, |h| h.grass),
        flowers: field.plants.flowers,
        seed_heads: field.plants.seed_heads,
        flower_color: field.plants.flower_color.to_linear().to_vec4(),
        seed_color: field.plants.seed_color.to_linear().to_vec4(),
        flower_size: field.plants.flower_size,
        rounding: field.light.rounding,
        root_ambient: field.light.root_ambient,
        translucency: field.light.translucency,
        // Set by `ground_bytes`, from the layout's edits.
        edit_offset: 0,
        edit_slots: 0,
        edit_probes: 0,
        edit_inv_cell: 0.0,
        mesh_lo: Vec2::ZERO,
        mesh_size: UVec2::ZERO,
        mesh_offset: 0,
        mesh_triangles: 0,
        mesh_inv_cell: 0.0,
        turned: u32::from(layout.is_turned()),
        yaw_turn: layout.yaw(),
        previous: u32::from(layout.previous),
        basis: layout.basis,
        normal_basis: layout.normal_basis(),
    }
}
