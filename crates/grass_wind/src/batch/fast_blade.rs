//! [`FastBlade`]: one blade's constants for the fast solver, and its pose alone.

use glam::{Vec2, Vec3};

use crate::blade::BladeShape;
use crate::pose::BendPlane;

use super::kernel::{influence_coefficients, segment_step};

/// A blade ready for the fast solver: its shape's per-blade constants, computed once
/// when the blade changes.
#[derive(Debug, Clone, PartialEq)]
pub struct FastBlade {
    /// `(π/2) · Influence(i/N)`, i = 1 … N (shared by blades of the same curve and N).
    coefficients: std::sync::Arc<[f32]>,
    /// The segment length L = H / N.
    length: f32,
    /// The stiffness k.
    stiffness: f32,
}

impl FastBlade {
    /// The constants of `shape`, with its coefficients computed here.
    pub fn new(shape: &BladeShape) -> Self {
        Self::with_coefficients(
            shape,
            influence_coefficients(shape.influence(), shape.segments()).into(),
        )
    }

    /// The constants of `shape`, with coefficients already computed for its curve and N
    /// (see [`influence_coefficients`]).
    pub fn with_coefficients(shape: &BladeShape, coefficients: std::sync::Arc<[f32]>) -> Self {
        debug_assert_eq!(coefficients.len(), shape.segments() as usize);
        Self {
            coefficients,
            length: shape.segment_length(),
            stiffness: shape.stiffness(),
        }
    }

    /// The number of segments N.
    pub fn segments(&self) -> usize {
        self.coefficients.len()
    }

    /// `(π/2) · Influence(i/N)` for i = 1 … N, shared by the blades of one curve and N.
    pub fn coefficients(&self) -> &std::sync::Arc<[f32]> {
        &self.coefficients
    }

    /// The segment length L = H / N.
    pub fn length(&self) -> f32 {
        self.length
    }

    /// The stiffness k.
    pub fn stiffness(&self) -> f32 {
        self.stiffness
    }

    /// The world pose, as [`BladeShape::reference_world_pose_with`] gives it but by the
    /// fast solver: `emit(i, end, step)` for each segment i (0 at the root), with its end
    /// joint and its step `(sin α, cos α)`.
    #[inline]
    pub fn world_pose_with(
        &self,
        root: Vec3,
        plane: &BendPlane,
        mut emit: impl FnMut(usize, Vec3, Vec2),
    ) {
        const LANES: usize = 8;
        let kb = self.stiffness * plane.bend as f32;
        let across = plane.across * self.length;
        let up = plane.up * self.length;
        // Summed from the root, then placed: f32 rounding then grows with the blade's
        // size, not with its distance from the origin.
        let mut local = Vec3::ZERO;
        for (chunk_index, chunk) in self.coefficients.chunks(LANES).enumerate() {
            // The angles' sines and cosines, a chunk of segments at a time (lanes).
            let mut sin = [0.0f32; LANES];
            let mut cos = [0.0f32; LANES];
            for k in 0..chunk.len() {
                (sin[k], cos[k]) = segment_step(chunk[k], kb);
            }
            for k in 0..chunk.len() {
                local += across * sin[k] + up * cos[k];
                emit(
                    chunk_index * LANES + k,
                    root + local,
                    Vec2::new(sin[k], cos[k]),
                );
            }
        }
    }
}
