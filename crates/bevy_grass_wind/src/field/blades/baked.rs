//! A field's assets baked into what its blades are made from, the same for the CPU and
//! the shader: its images into grids, its [`MeshGround`] into the [`GroundTriangles`] its
//! blades stand on.

use bevy::math::Affine3A;
use bevy::mesh::{Indices, PrimitiveTopology, VertexAttributeValues};
use bevy::prelude::*;
use grass_wind::scatter::{Grid, GroundTriangles, MAX_GROUND_TRIANGLES};

use crate::field::component::MeshGround;

/// `ground`'s triangles placed in the world by `placed` (the placing entity and its
/// transform, if it has one; none for world positions), then into the field's own frame
/// by `to_field`: `Ok(None)` while the mesh is not loaded, or why it cannot be ground.
pub(crate) fn bake_mesh_ground(
    meshes: &Assets<Mesh>,
    ground: &MeshGround,
    placed: Option<(Entity, Option<Ref<GlobalTransform>>)>,
    to_field: Affine3A,
) -> Result<Option<GroundTriangles>, String> {
    let placed = match placed {
        Some((entity, None)) => {
            return Err(format!(
                "the entity that places it, {entity}, has no GlobalTransform"
            ));
        }
        Some((_, Some(t))) => Some(*t),
        None => None,
    };
    let Some(mesh) = meshes.get(&ground.mesh) else {
        return Ok(None);
    };
    let name = match ground.mesh.path() {
        Some(path) => format!("mesh {path}"),
        None => format!("mesh {}", ground.mesh.id()),
    };
    if mesh.primitive_topology() != PrimitiveTopology::TriangleList {
        return Err(format!(
            "{name} is a {:?}, not a triangle list",
            mesh.primitive_topology()
        ));
    }
    let positions = match mesh.try_attribute(Mesh::ATTRIBUTE_POSITION) {
        Ok(VertexAttributeValues::Float32x3(p)) => p,
        Ok(other) => {
            return Err(format!(
                "{name}'s positions are {:?}, not Float32x3",
                bevy::mesh::VertexFormat::from(other)
            ));
        }
        Err(e) => {
            return Err(format!(
                "{name} has no positions in the main world ({e}; make it with \
                 RenderAssetUsages::MAIN_WORLD)"
            ));
        }
    };
    let indices: Vec<u32> = match mesh.try_indices_option() {
        Ok(Some(Indices::U16(i))) => i.iter().map(|&i| u32::from(i)).collect(),
        Ok(Some(Indices::U32(i))) => i.clone(),
        Ok(None) => (0..positions.len() as u32).collect(),
        Err(e) => return Err(format!("{name}'s indices: {e}")),
    };
    if indices.len() / 3 > MAX_GROUND_TRIANGLES {
        return Err(format!(
            "{name} has {} triangles, more than {MAX_GROUND_TRIANGLES}",
            indices.len() / 3
        ));
    }
    // The mesh's own frame to the world, then to the field's.
    let to_field = to_field * placed.map_or(Affine3A::IDENTITY, |t| t.affine());
    let corners: Vec<Vec3> = positions
        .iter()
        .map(|&p| to_field.transform_point3(Vec3::from(p)))
        .collect();
    let mut triangles = Vec::with_capacity(indices.len() / 3);
    for (n, t) in indices.chunks_exact(3).enumerate() {
        let corner = |i: u32| {
            corners.get(i as usize).copied().ok_or_else(|| {
                format!(
                    "{name}'s triangle {n} names vertex {i}, past its {} vertices",
                    corners.len()
                )
            })
        };
        triangles.push([corner(t[0])?, corner(t[1])?, corner(t[2])?]);
    }
    GroundTriangles::new(&triangles)
        .map(Some)
        .map_err(|e| format!("{name}: {e}"))
}

/// The most samples (pixels) a field's heightmap or density map may have: 4096 × 4096,
/// 64 MiB as the floats the GPU reads. A larger image is refused before a pixel is read
/// (the field is built without it, and this is said once).
pub const MAX_IMAGE_SAMPLES: u64 = 1 << 24;

/// A field's images read into grids, or why one could not be.
pub(crate) fn image_grid(
    images: &Assets<Image>,
    handle: &Handle<Image>,
) -> Result<Option<Grid>, String> {
    let Some(image) = images.get(handle) else {
        return Ok(None);
    };
    let size = image.size();
    let samples = u64::from(size.x) * u64::from(size.y);
    if samples > MAX_IMAGE_SAMPLES {
        return Err(format!(
            "image {:?} is {} × {} = {samples} samples, past MAX_IMAGE_SAMPLES ({MAX_IMAGE_SAMPLES})",
            handle.path(),
            size.x,
            size.y
        ));
    }
    if image.data.is_none() {
        return Err(format!(
            "image {:?} keeps no pixels in the main world (load it with \
             RenderAssetUsages::MAIN_WORLD)",
            handle.path()
        ));
    }
    let srgb = image.texture_descriptor.format.is_srgb();
    let mut values = Vec::with_capacity(samples as usize);
    for y in 0..size.y {
        for x in 0..size.x {
            let color = image
                .get_color_at(x, y)
                .map_err(|e| format!("image {:?}: {e}", handle.path()))?;
            // The stored value, whatever the colour space.
            values.push(if srgb {
                color.to_srgba().red
            } else {
                color.to_linear().red
            });
        }
    }
    Grid::new(size.x, size.y, values)
        .map(Some)
        .map_err(|e| format!("image {:?}: {e}", handle.path()))
}
