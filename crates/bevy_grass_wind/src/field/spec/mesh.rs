//! A field's mesh for a level: one blade's ribbon, whose vertices name their place on it,
//! which the field's shader reads. Every chunk of the field draws it once for each blade
//! the field cull keeps.

use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, PrimitiveTopology};
use bevy::platform::collections::HashMap;
use bevy::prelude::*;

/// Each ribbon's mesh, shared by every chunk drawn through the same joints at the same
/// level: two vertices a joint, each naming its place on the ribbon and its level.
#[derive(Resource, Default)]
pub(crate) struct FieldMeshes(HashMap<(Vec<u32>, u32), Handle<Mesh>>);

impl FieldMeshes {
    pub(crate) fn get(
        &mut self,
        meshes: &mut Assets<Mesh>,
        joints: &[u32],
        level: u32,
    ) -> Handle<Mesh> {
        self.0
            .entry((joints.to_vec(), level))
            .or_insert_with(|| meshes.add(ribbon_mesh(joints, level)))
            .clone()
    }
}

/// One blade's ribbon through `joints` (of the field's, 0 the root): vertex positions
/// are (0, 2 × joint + side, level), which the shader reads (the blade is the instance's).
pub(crate) fn ribbon_mesh(joints: &[u32], level: u32) -> Mesh {
    let vertices = 2 * joints.len();
    let places: Vec<[f32; 3]> = joints
        .iter()
        .flat_map(|&j| (0..2).map(move |side| [0.0, (2 * j + side) as f32, level as f32]))
        .collect();
    let indices: Vec<u32> = (0..joints.len().saturating_sub(1) as u32)
        .flat_map(|j| {
            let v = 2 * j;
            [v, v + 1, v + 2, v + 1, v + 3, v + 2]
        })
        .collect();
    let mut mesh = Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::RENDER_WORLD,
    );
    mesh.insert_attribute(Mesh::ATTRIBUTE_POSITION, places);
    // Present so the material's vertex colours are on; the shader writes them.
    mesh.insert_attribute(Mesh::ATTRIBUTE_COLOR, vec![[1.0f32; 4]; vertices]);
    // Present so the fragment shader has the place on the ribbon; the shader writes it.
    mesh.insert_attribute(Mesh::ATTRIBUTE_UV_0, vec![[0.0f32; 2]; vertices]);
    mesh.insert_indices(Indices::U32(indices));
    mesh
}
