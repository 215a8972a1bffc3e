//! What the GPU made and drew for every draw of every chunk of a field, as the readback
//! pass wrote it.

use bevy::prelude::*;
use bevy_grass_wind::field::BladeId;
use bevy_grass_wind::grass_wind::gpu::FieldBlade;

/// Joints a blade may have in the output: 32 segments and the root.
pub(crate) const MAX_JOINTS: usize = 33;

/// What the GPU made and drew for every draw of every chunk of a field.
pub(crate) struct Drawn {
    pub(super) per_chunk: u32,
    pub(super) columns: u32,
    /// `MAX_JOINTS` a draw; `w` 1 where the blade exists.
    pub(super) joints: Vec<Vec4>,
    /// The same, under the previous frame's winds.
    pub(super) previous: Vec<Vec4>,
    /// Three a draw, as `READBACK_WGSL` writes them.
    pub(super) made: Vec<Vec4>,
    /// Eight a draw: the width's scale at each of `distances`, near level then far.
    pub(super) scales: Vec<Vec4>,
    /// The distances from the root the scales were taken at.
    pub(crate) distances: [f32; 16],
    /// `MAX_JOINTS` a draw: the colour the shader gives each joint (before lighting).
    pub(super) colors: Vec<Vec4>,
    /// `MAX_JOINTS` a draw: each joint's half edge and its normals' dot.
    pub(super) edges: Vec<Vec4>,
}

impl Drawn {
    fn draw(&self, id: BladeId) -> usize {
        ((id.cell.0 + id.cell.1 * self.columns) * self.per_chunk + id.index) as usize
    }

    /// Draw `k`'s joints relative to its root, as the shader lays them out.
    fn joints_of(joints: &[Vec4], k: usize) -> Option<Vec<Vec3>> {
        let joints = joints.get(k * MAX_JOINTS..(k + 1) * MAX_JOINTS)?;
        (joints[0].w == 1.0).then(|| joints.iter().map(|j| j.xyz()).collect())
    }

    /// Draw `k`'s root, as the shader made it.
    fn root_of(&self, k: usize) -> Vec3 {
        self.made[3 * k].xyz()
    }

    /// The joints the GPU drew blade `id` through, if it drew it: its root plus
    /// [`offsets`](Self::offsets), as the vertex shader adds them.
    pub(crate) fn joints(&self, id: BladeId) -> Option<Vec<Vec3>> {
        let k = self.draw(id);
        let root = self.root_of(k);
        Some(
            Self::joints_of(&self.joints, k)?
                .into_iter()
                .map(|j| root + j)
                .collect(),
        )
    }

    /// The joints the GPU drew blade `id` through relative to its root (the spine before
    /// its f32 world position is added), if it drew it.
    pub(crate) fn offsets(&self, id: BladeId) -> Option<Vec<Vec3>> {
        Self::joints_of(&self.joints, self.draw(id))
    }

    /// Where the GPU says blade `id`'s joints were the frame before (the motion vectors').
    pub(crate) fn previous(&self, id: BladeId) -> Option<Vec<Vec3>> {
        let k = self.draw(id);
        let root = self.root_of(k);
        Some(
            Self::joints_of(&self.previous, k)?
                .into_iter()
                .map(|j| root + j)
                .collect(),
        )
    }

    /// The blade the GPU made for draw `id`, if it exists there.
    pub(crate) fn blade(&self, id: BladeId) -> Option<FieldBlade> {
        let k = self.draw(id);
        let m = self.made.get(3 * k..3 * k + 3)?;
        (m[2].w == 1.0).then(|| FieldBlade {
            root: m[0].xyz(),
            up: m[1].xyz(),
            yaw: 0.0,
            height: m[0].w,
            width: m[1].w,
            stiffness: m[2].x,
            exponent: m[2].y,
            shade: m[2].z,
        })
    }

    /// The scale of blade `id`'s width the shader gives at `level` (0 near, 1 far) seen
    /// from each of [`distances`](Self::distances).
    pub(crate) fn scales(&self, id: BladeId, level: u32) -> [f32; 16] {
        let k = self.draw(id) * 8 + level as usize * 4;
        let mut out = [0.0; 16];
        for (q, v) in self.scales[k..k + 4].iter().enumerate() {
            out[4 * q..4 * q + 4].copy_from_slice(&v.to_array());
        }
        out
    }

    /// The colour the shader gave each joint of blade `id` (its shade included).
    /// Each joint's half edge (xyz) and the dot of its two vertices' normals (w).
    pub(crate) fn edges(&self, id: BladeId) -> &[Vec4] {
        let k = self.draw(id) * MAX_JOINTS;
        &self.edges[k..k + MAX_JOINTS]
    }

    pub(crate) fn colors(&self, id: BladeId) -> &[Vec4] {
        let k = self.draw(id) * MAX_JOINTS;
        &self.colors[k..k + MAX_JOINTS]
    }

    /// Every draw the GPU made a blade for.
    pub(crate) fn ids(&self) -> Vec<BladeId> {
        let draws = self.made.len() / 3;
        (0..draws as u32)
            .map(|k| {
                let chunk = k / self.per_chunk;
                BladeId {
                    cell: (chunk % self.columns, chunk / self.columns),
                    index: k % self.per_chunk,
                }
            })
            .filter(|&id| self.blade(id).is_some())
            .collect()
    }
}
