//! A field's buffer, as the shaders read it at binding 104: its settings, its grids,
//! its lasting edits' mask.

use bevy::math::{UVec2, Vec2};
use bevy::render::render_resource::ShaderType;

use crate::field::layout::FieldLayout;
use crate::field::material::FieldParams;

/// The field's buffer: its settings as a storage buffer lays them out, then its grids'
/// values (at least one), then its lasting edits' mask as the shader reads it
/// ([`EditMask::gpu_floats`]); and the settings with the mask's place in it.
///
/// [`EditMask::gpu_floats`]: grass_wind::scatter::EditMask::gpu_floats
pub(crate) fn ground_bytes(params: &FieldParams, layout: &FieldLayout) -> (FieldParams, Vec<u8>) {
    let grids = floats_of(layout);
    let (mask, slots, probes) = layout
        .edits
        .as_ref()
        .map_or((Vec::new(), 0, 0), |m| m.gpu_floats());
    let mesh = layout.mesh.as_ref().map_or(Vec::new(), |m| m.gpu_floats());
    let mesh_offset = grids + mask.len();
    let (mesh_size, mesh_lo, mesh_inv_cell, mesh_triangles) =
        layout
            .mesh
            .as_ref()
            .map_or((UVec2::ZERO, Vec2::ZERO, 0.0, 0), |m| {
                let start = mesh_offset + m.gpu_triangle_start();
                (m.grid_size().into(), m.grid_origin(), m.inv_cell(), start)
            });
    let params = FieldParams {
        edit_offset: grids as u32,
        edit_slots: slots,
        edit_probes: probes,
        edit_inv_cell: layout.edits.as_ref().map_or(0.0, |m| m.inv_cell()),
        mesh_lo,
        mesh_size,
        mesh_offset: mesh_offset as u32,
        mesh_triangles: mesh_triangles as u32,
        mesh_inv_cell,
        ..*params
    };
    let mut head = bevy::render::render_resource::encase::StorageBuffer::new(Vec::<u8>::new());
    // A plain struct of numbers always encodes.
    let _ = head.write(&params);
    let mut bytes = head.into_inner();
    // The grids start where WGSL puts `FieldData::ground`: after the settings, padded to
    // their 16-byte alignment.
    bytes.resize(params_len(), 0);
    let floats = layout.heights.iter().chain(&layout.density);
    bytes.extend(
        floats
            .flat_map(|g| g.values())
            .chain(&mask)
            .chain(&mesh)
            .flat_map(|v| v.to_le_bytes()),
    );
    bytes.resize(buffer_len(grids + mask.len() + mesh.len()), 0);
    (params, bytes)
}

fn floats_of(layout: &FieldLayout) -> usize {
    layout
        .heights
        .iter()
        .chain(&layout.density)
        .map(|g| g.values().len())
        .sum()
}

/// The bytes of a field's buffer holding `floats` grid values: the settings, at least one
/// value, rounded up to the settings' 16-byte alignment (WGSL's size of `FieldData`).
pub(crate) fn buffer_len(floats: usize) -> usize {
    (params_len() + floats.max(1) * 4).next_multiple_of(16)
}

/// The bytes of the settings in WGSL's layout: their size rounded up to their 16-byte
/// alignment.
fn params_len() -> usize {
    (<FieldParams as ShaderType>::min_size().get() as usize).next_multiple_of(16)
}
