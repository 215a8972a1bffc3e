//! Each patch's mesh: made when the patch arrives, and rewritten in place from its
//! blades' poses when any of them changed.

use bevy::asset::RenderAssetUsages;
use bevy::camera::visibility::NoFrustumCulling;
use bevy::mesh::{Indices, PrimitiveTopology, VertexAttributeValues};
use bevy::prelude::*;

use crate::blade::Blade;
use crate::pose::BladePose;

use super::components::{BladeLook, GrassPatch, InPatch, PatchBlades};

/// The mesh a patch is drawn with, and what it was last written for.
#[derive(Component)]
pub(super) struct PatchMesh {
    mesh: Handle<Mesh>,
    /// Each member's segments, in mesh order, that the indices were built for.
    layout: Vec<u32>,
    /// A member's pose or look changed since the mesh was last written.
    dirty: bool,
    /// A member's look changed: the colours are written again too.
    looks_dirty: bool,
    /// The vertices of the layout.
    vertices: u32,
}

/// Gives a new patch its mesh and, unless it has one, its material.
pub(super) fn create_patch_mesh(
    add: On<Add, GrassPatch>,
    patches: Query<(&GrassPatch, Has<MeshMaterial3d<StandardMaterial>>)>,
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    let entity = add.entity;
    let Ok((patch, has_material)) = patches.get(entity) else {
        return;
    };
    let mut mesh = Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    );
    mesh.insert_attribute(Mesh::ATTRIBUTE_POSITION, Vec::<[f32; 3]>::new());
    mesh.insert_attribute(Mesh::ATTRIBUTE_NORMAL, Vec::<[f32; 3]>::new());
    mesh.insert_attribute(Mesh::ATTRIBUTE_COLOR, Vec::<[f32; 4]>::new());
    mesh.insert_indices(Indices::U32(Vec::new()));
    let handle = meshes.add(mesh);
    let mut e = commands.entity(entity);
    e.insert((
        Mesh3d(handle.clone()),
        NoFrustumCulling,
        PatchMesh {
            mesh: handle,
            layout: Vec::new(),
            dirty: true,
            looks_dirty: true,
            vertices: 0,
        },
    ));
    if !has_material {
        e.insert(MeshMaterial3d(materials.add(StandardMaterial {
            base_color: Color::WHITE,
            perceptual_roughness: patch.roughness,
            double_sided: true,
            cull_mode: None,
            ..default()
        })));
    }
}

/// Blades whose pose or look changed this tick, by patch.
pub(super) type ChangedMembers<'w, 's, C> =
    Query<'w, 's, &'static InPatch, (With<Blade>, Changed<C>)>;

/// Patches, with the blades they draw (none: no `PatchBlades`).
pub(super) type Patches<'w, 's> = Query<
    'w,
    's,
    (
        Ref<'static, GlobalTransform>,
        Option<Ref<'static, PatchBlades>>,
        &'static mut PatchMesh,
    ),
>;

/// Rewrites each patch's mesh from its blades' poses, in place, when any pose changed:
/// one pass over the members, positions and normals every time, colours only when a
/// look or the layout changed.
pub(super) fn write_patch_meshes(
    mut patches: Patches,
    changed_poses: ChangedMembers<BladePose>,
    changed_looks: ChangedMembers<BladeLook>,
    blades: Query<(&BladePose, &BladeLook), With<Blade>>,
    mut meshes: ResMut<Assets<Mesh>>,
) {
    // Mark the patches of changed blades; neighbours are nearly always in the same
    // patch, so a lookup is made only when the patch differs from the last one.
    mark_patches(changed_poses, false, &mut patches);
    mark_patches(changed_looks, true, &mut patches);
    for (patch_transform, members, mut patch) in &mut patches {
        let members = members.as_ref();
        // Bevy keeps the member list; a patch whose last blade left loses it.
        let membership_changed = members.map_or(!patch.layout.is_empty(), Ref::is_changed);
        if membership_changed {
            patch.dirty = true;
            patch.looks_dirty = true;
        }
        if !(patch.dirty || patch_transform.is_changed()) {
            continue;
        }
        let members = members.map_or(&[][..], |m| m.entities());
        let Some(mut mesh) = meshes.get_mut(&patch.mesh) else {
            continue;
        };
        let patch = &mut *patch;
        patch.dirty = false;
        let frame = PatchFrame::new(patch_transform.affine().inverse());
        let mut positions = take_f32x3(&mut mesh, Mesh::ATTRIBUTE_POSITION);
        let mut normals = take_f32x3(&mut mesh, Mesh::ATTRIBUTE_NORMAL);
        let mut colors = patch
            .looks_dirty
            .then(|| take_f32x4(&mut mesh, Mesh::ATTRIBUTE_COLOR));
        // The layout is assumed and checked as the ribbons are written; when a blade's
        // segments changed, it is made again (and the colours with it) and written once
        // more (the second pass cannot find a mismatch: nothing moves in between).
        let mut layout_changed = membership_changed || patch.layout.len() != members.len();
        for _ in 0..2 {
            if layout_changed {
                patch.make_layout(members, |e| {
                    blades
                        .get(e)
                        .map_or(0, |(pose, _)| pose.segment_count() as u32)
                });
                mesh.insert_indices(Indices::U32(patch.indices()));
                if colors.is_none() {
                    colors = Some(take_f32x4(&mut mesh, Mesh::ATTRIBUTE_COLOR));
                }
            }
            let vertices = patch.vertices as usize;
            positions.resize(vertices, [0.0; 3]);
            normals.resize(vertices, [0.0; 3]);
            if let Some(colors) = &mut colors {
                colors.resize(vertices, [0.0; 4]);
            }
            let out = Ribbons {
                positions: &mut positions,
                normals: &mut normals,
                colors: colors.as_deref_mut(),
            };
            if write_ribbons(members, &patch.layout, &blades, &frame, out) {
                break;
            }
            layout_changed = true;
        }
        mesh.insert_attribute(Mesh::ATTRIBUTE_POSITION, positions);
        mesh.insert_attribute(Mesh::ATTRIBUTE_NORMAL, normals);
        if let Some(colors) = colors {
            mesh.insert_attribute(Mesh::ATTRIBUTE_COLOR, colors);
            patch.looks_dirty = false;
        }
    }
}

impl PatchMesh {
    /// The layout from each member's segment count.
    fn make_layout(&mut self, members: &[Entity], segments_of: impl Fn(Entity) -> u32) {
        self.layout.clear();
        self.layout.extend(members.iter().map(|&e| segments_of(e)));
        self.vertices = self.layout.iter().map(|&n| ribbon_vertices(n) as u32).sum();
    }

    /// Two triangles a segment, for the layout.
    fn indices(&self) -> Vec<u32> {
        let mut indices = Vec::with_capacity(self.vertices as usize * 3);
        let mut base = 0u32;
        for &n in &self.layout {
            for j in 0..n {
                let v = base + 2 * j;
                indices.extend_from_slice(&[v, v + 1, v + 2, v + 1, v + 3, v + 2]);
            }
            base += ribbon_vertices(n) as u32;
        }
        indices
    }
}

/// A ribbon's vertices for `n` segments: two a joint.
fn ribbon_vertices(n: u32) -> usize {
    if n > 0 { 2 * (n as usize + 1) } else { 0 }
}

/// Where the ribbons of some blades go: their vertices' positions and normals, and
/// colours when those are written.
struct Ribbons<'a> {
    positions: &'a mut [[f32; 3]],
    normals: &'a mut [[f32; 3]],
    colors: Option<&'a mut [[f32; 4]]>,
}

impl<'a> Ribbons<'a> {
    /// Splits off the first `vertices` vertices.
    fn split_off(self, vertices: usize) -> (Ribbons<'a>, Ribbons<'a>) {
        let (p, rest_p) = self.positions.split_at_mut(vertices);
        let (n, rest_n) = self.normals.split_at_mut(vertices);
        let (c, rest_c) = match self.colors {
            Some(c) => {
                let (c, rest) = c.split_at_mut(vertices);
                (Some(c), Some(rest))
            }
            None => (None, None),
        };
        (
            Ribbons {
                positions: p,
                normals: n,
                colors: c,
            },
            Ribbons {
                positions: rest_p,
                normals: rest_n,
                colors: rest_c,
            },
        )
    }
}

/// Writes the ribbons of `members` (laid out as `layout`, the output sized for it), in
/// parallel over runs of members. Returns false if a blade's segments no longer match
/// the layout.
fn write_ribbons(
    members: &[Entity],
    layout: &[u32],
    blades: &Query<(&BladePose, &BladeLook), With<Blade>>,
    frame: &PatchFrame,
    out: Ribbons,
) -> bool {
    /// Blades a task takes.
    const RUN: usize = 2048;
    let write = |members: &[Entity], layout: &[u32], mut out: Ribbons| {
        for (&e, &n) in members.iter().zip(layout) {
            let (mine, rest) = out.split_off(ribbon_vertices(n));
            out = rest;
            match blades.get(e) {
                Ok((pose, look)) if pose.segment_count() as u32 == n => {
                    ribbon(pose, look, frame, mine);
                }
                Err(_) if n == 0 => {}
                _ => return false,
            }
        }
        true
    };
    let pool = bevy::tasks::ComputeTaskPool::get();
    if pool.thread_num() <= 1 || members.len() <= RUN {
        return write(members, layout, out);
    }
    let all_matched = std::sync::atomic::AtomicBool::new(true);
    pool.scope(|scope| {
        let mut out = out;
        for (members, layout) in members.chunks(RUN).zip(layout.chunks(RUN)) {
            let vertices = layout.iter().map(|&n| ribbon_vertices(n)).sum();
            let (mine, rest) = out.split_off(vertices);
            out = rest;
            let (write, all_matched) = (&write, &all_matched);
            scope.spawn(async move {
                if !write(members, layout, mine) {
                    all_matched.store(false, std::sync::atomic::Ordering::Relaxed);
                }
            });
        }
    });
    all_matched.into_inner()
}

/// Marks the patches of `in_patches` dirty (and their looks, with `looks`).
fn mark_patches<'a>(
    in_patches: impl IntoIterator<Item = &'a InPatch>,
    looks: bool,
    patches: &mut Patches,
) {
    let mut last = None;
    for in_patch in in_patches {
        if last == Some(in_patch.0) {
            continue;
        }
        last = Some(in_patch.0);
        if let Ok((_, _, mut patch)) = patches.get_mut(in_patch.0) {
            patch.dirty = true;
            patch.looks_dirty |= looks;
        }
    }
}

fn take_f32x3(mesh: &mut Mesh, attribute: bevy::mesh::MeshVertexAttribute) -> Vec<[f32; 3]> {
    match mesh.attribute_mut(attribute) {
        Some(VertexAttributeValues::Float32x3(v)) => std::mem::take(v),
        _ => Vec::new(),
    }
}

fn take_f32x4(mesh: &mut Mesh, attribute: bevy::mesh::MeshVertexAttribute) -> Vec<[f32; 4]> {
    match mesh.attribute_mut(attribute) {
        Some(VertexAttributeValues::Float32x4(v)) => std::mem::take(v),
        _ => Vec::new(),
    }
}

/// World to a patch's mesh frame, with what makes it cheap when it is the identity or
/// keeps lengths.
struct PatchFrame {
    to_local: bevy::math::Affine3A,
    identity: bool,
    /// No scale or shear: normals stay unit.
    rigid: bool,
}

impl PatchFrame {
    fn new(to_local: bevy::math::Affine3A) -> Self {
        let m = to_local.matrix3;
        let rigid = (m.transpose() * m).abs_diff_eq(bevy::math::Mat3A::IDENTITY, 1e-5);
        Self {
            identity: to_local == bevy::math::Affine3A::IDENTITY,
            rigid,
            to_local,
        }
    }
}

/// One blade's ribbon: two vertices per joint, narrowing to the tip, its width across
/// the blade's own X axis (so blades turned differently show different faces); its
/// colours too when `out` has room for them. `out` holds exactly its vertices.
fn ribbon(pose: &BladePose, look: &BladeLook, frame: &PatchFrame, out: Ribbons) {
    let joints = pose.joints();
    let n = joints.len().saturating_sub(1);
    if n == 0 {
        return;
    }
    let side_axis = pose.x_axis();
    let (width, tip_width) = look.drawn();
    let taper = width * 0.5;
    let vertices = out
        .positions
        .chunks_exact_mut(2)
        .zip(out.normals.chunks_exact_mut(2));
    for (j, (&p, (pair, normal_pair))) in joints.iter().zip(vertices).enumerate() {
        let along = if j == 0 {
            joints[1] - joints[0]
        } else if j == n {
            joints[n] - joints[n - 1]
        } else {
            joints[j + 1] - joints[j - 1]
        }
        .normalize_or(Vec3::Y);
        let side = (side_axis - along * side_axis.dot(along)).normalize_or(Vec3::Z);
        let s = j as f32 / n as f32;
        let half = taper * (1.0 - s * (1.0 - tip_width));
        // Unit and at right angles, so their cross product is unit too.
        let normal = side.cross(along);
        let (p, side, normal) = if frame.identity {
            (p, side, normal)
        } else {
            let normal = frame.to_local.transform_vector3(normal);
            (
                frame.to_local.transform_point3(p),
                frame.to_local.transform_vector3(side),
                if frame.rigid {
                    normal
                } else {
                    normal.normalize_or(Vec3::Y)
                },
            )
        };
        pair[0] = (p - side * half).to_array();
        pair[1] = (p + side * half).to_array();
        normal_pair[0] = normal.to_array();
        normal_pair[1] = normal.to_array();
    }
    if let Some(colors) = out.colors {
        let (root_color, tip_color) = (
            look.root_color.to_linear().to_f32_array(),
            look.tip_color.to_linear().to_f32_array(),
        );
        for (j, pair) in colors.chunks_exact_mut(2).enumerate() {
            let s = j as f32 / n as f32;
            let c: [f32; 4] =
                std::array::from_fn(|k| root_color[k] + (tip_color[k] - root_color[k]) * s);
            pair[0] = c;
            pair[1] = c;
        }
    }
}
