//! A chunk's mesh: ribbons whose vertices name their blade and place, which the field's
//! shader reads.

use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, PrimitiveTopology};
use bevy::platform::collections::HashMap;
use bevy::prelude::*;

/// Each chunk size's mesh, shared by every chunk of that many blades drawn through the
/// same joints at the same level: two vertices a joint, each naming its blade, its place
/// on the ribbon and its level.
#[derive(Resource, Default)]
pub(crate) struct FieldMeshes(HashMap<(u32, Vec<u32>, u32), Handle<Mesh>>);

impl FieldMeshes {
    pub(crate) fn get(
        &mut self,
        meshes: &mut Assets<Mesh>,
        blades: u32,
        joints: &[u32],
        level: u32,
    ) -> Handle<Mesh> {
        self.0
            .entry((blades, joints.to_vec(), level))
            .or_insert_with(|| meshes.add(chunk_mesh(blades, joints, level)))
            .clone()
    }
}

/// A mesh of `blades` ribbons through `joints` (of the field's, 0 the root): vertex
/// positions are (blade, 2 × joint + side, level), which the shader reads.
pub(crate) fn chunk_mesh(blades: u32, joints: &[u32], level: u32) -> Mesh {
    let per_blade = 2 * joints.len() as u32;
    let vertices = (blades * per_blade) as usize;
    let mut places = Vec::with_capacity(vertices);
    for b in 0..blades {
        for &j in joints {
            for side in 0..2 {
                places.push([b as f32, (2 * j + side) as f32, level as f32]);
            }
        }
    }
    let segments = per_blade / 2 - 1;
    let mut indices = Vec::with_capacity((blades * segments * 6) as usize);
    for b in 0..blades {
        let base = b * per_blade;
        for j in 0..segments {
            let v = base + 2 * j;
            indices.extend_from_slice(&[v, v + 1, v + 2, v + 1, v + 3, v + 2]);
        }
    }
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
