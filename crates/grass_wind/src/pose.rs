//! A blade placed in the world: its bending plane, its joints and its segments'
//! rotations in 3-D.
//!
//! Model x is measured along the bend (the winds' horizontal sum, projected onto the
//! plane across the blade's up axis, so a blade on a slope bends in its own frame) and
//! model y along the blade's up axis, from its root.

use glam::{DVec2, Quat, Vec3};

use crate::blade::BladeShape;

/// The plane a blade bends in, and how far it bends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BendPlane {
    /// The blade's up axis (unit): model y.
    pub up: Vec3,
    /// The unit direction, across `up`, that the blade bends toward: model x.
    pub across: Vec3,
    /// The bend b ∈ [0, 1] along `across`.
    pub bend: f64,
}

impl BendPlane {
    /// The plane of a blade turned by `rotation` under the wind vector `wind` (whose
    /// length is at most 1, see [`combine`](crate::combine)).
    ///
    /// The part of `wind` along the blade's up axis is dropped; with no wind left the
    /// blade stands straight and `across` is its own X axis.
    pub fn new(rotation: Quat, wind: Vec3) -> Self {
        let up = (rotation * Vec3::Y).normalize();
        let across_wind = wind - up * wind.dot(up);
        let length = across_wind.length();
        if length > 1e-9 && length.is_finite() {
            Self {
                up,
                across: across_wind / length,
                bend: f64::from(length.min(1.0)),
            }
        } else {
            Self {
                up,
                across: (rotation * Vec3::X).normalize(),
                bend: 0.0,
            }
        }
    }

    /// A point of the bending plane in the world, for a blade rooted at `root`.
    #[inline]
    pub fn to_world(&self, root: Vec3, p: DVec2) -> Vec3 {
        root + self.across * p.x as f32 + self.up * p.y as f32
    }

    /// The axis that segment angles turn about: `up × across`.
    #[inline]
    pub fn axis(&self) -> Vec3 {
        self.up.cross(self.across)
    }

    /// The world rotation of a segment tilted by `angle` from a blade turned by
    /// `rotation`: the segment's local +Y lies along the segment.
    #[inline]
    pub fn segment_rotation(&self, rotation: Quat, angle: f32) -> Quat {
        Quat::from_axis_angle(self.axis(), angle) * rotation
    }
}

impl BladeShape {
    /// The blade's N + 1 world joints and N segment rotations, by the reference solver,
    /// for a blade at `root` turned by `rotation` under the wind vector `wind`.
    ///
    /// `joints` must hold N + 1 entries and `rotations` N; nothing is allocated.
    ///
    /// ```
    /// use glam::{Quat, Vec3};
    /// use grass_wind::BladeShape;
    /// let blade = BladeShape::new(1.0, 4)?;
    /// let (mut joints, mut rotations) = ([Vec3::ZERO; 5], [Quat::IDENTITY; 4]);
    /// blade.reference_world_pose(Vec3::X, Quat::IDENTITY, Vec3::ZERO, &mut joints, &mut rotations);
    /// assert_eq!(joints[4], Vec3::new(1.0, 1.0, 0.0));
    /// # Ok::<(), grass_wind::ModelError>(())
    /// ```
    pub fn reference_world_pose(
        &self,
        root: Vec3,
        rotation: Quat,
        wind: Vec3,
        joints: &mut [Vec3],
        rotations: &mut [Quat],
    ) {
        joints[0] = root;
        self.reference_world_pose_with(root, rotation, wind, |i, end, segment| {
            joints[i + 1] = end;
            rotations[i] = segment;
        });
    }

    /// The reference world pose, handed out one segment at a time: `emit(i, end, rotation)`
    /// for segment `i` (0 at the root) gets the segment's end joint and its rotation.
    /// Returns the bending plane used.
    pub fn reference_world_pose_with(
        &self,
        root: Vec3,
        rotation: Quat,
        wind: Vec3,
        mut emit: impl FnMut(usize, Vec3, Quat),
    ) -> BendPlane {
        let plane = BendPlane::new(rotation, wind);
        let length = f64::from(self.height()) / f64::from(self.segments());
        let mut p = DVec2::ZERO;
        for i in 1..=self.segments() {
            let angle = self.angle(i, plane.bend);
            let (sin, cos) = angle.sin_cos();
            p += DVec2::new(sin, cos) * length;
            emit(
                i as usize - 1,
                plane.to_world(root, p),
                plane.segment_rotation(rotation, angle as f32),
            );
        }
        plane
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_up_points_along_the_segment() {
        let blade = BladeShape::new(2.0, 6).unwrap();
        let rotation = Quat::from_rotation_z(0.3) * Quat::from_rotation_y(1.1);
        let mut joints = [Vec3::ZERO; 7];
        let mut rotations = [Quat::IDENTITY; 6];
        let root = Vec3::new(1.0, 2.0, 3.0);
        blade.reference_world_pose(
            root,
            rotation,
            Vec3::new(0.3, 0.0, -0.5),
            &mut joints,
            &mut rotations,
        );
        for i in 0..6 {
            let seg = joints[i + 1] - joints[i];
            assert!((seg.length() - blade.segment_length()).abs() < 1e-5);
            let local_up = rotations[i] * Vec3::Y;
            assert!((local_up - seg.normalize()).length() < 1e-5, "{i}");
        }
    }
}
