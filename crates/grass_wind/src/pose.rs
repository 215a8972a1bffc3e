//! A blade placed in the world: its bending plane, its joints and its segments'
//! rotations in 3-D.
//!
//! Model x is measured along the bend (the winds' horizontal sum, projected onto the
//! plane across the blade's up axis, so a blade on a slope bends in its own frame) and
//! model y along the blade's up axis, from its root.

use core::f64::consts::FRAC_PI_2;

use glam::{DVec2, DVec3, Quat, Vec2, Vec3};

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
    /// length is at most 1, see [`combine`](crate::world::combine)).
    ///
    /// The part of `wind` along the blade's up axis is dropped; with no wind left the
    /// blade stands straight and `across` is its own X axis.
    pub fn new(rotation: Quat, wind: Vec3) -> Self {
        let (up, x_axis) = Self::axes(rotation);
        Self::from_axes(up, x_axis, wind)
    }

    /// A blade's unit up axis and X axis from its rotation: what [`from_axes`](Self::from_axes)
    /// takes, worth keeping while the blade does not turn.
    #[inline]
    pub fn axes(rotation: Quat) -> (Vec3, Vec3) {
        (
            (rotation * Vec3::Y).normalize(),
            (rotation * Vec3::X).normalize(),
        )
    }

    /// [`new`](Self::new) from the blade's unit up axis and unit X axis (see
    /// [`axes`](Self::axes)).
    #[inline]
    pub fn from_axes(up: Vec3, x_axis: Vec3, wind: Vec3) -> Self {
        let across_wind = wind - up * wind.dot(up);
        let length_squared = across_wind.length_squared();
        if length_squared > 1e-18 && length_squared.is_finite() {
            let length = length_squared.sqrt();
            Self {
                up,
                across: across_wind / length,
                bend: f64::from(length.min(1.0)),
            }
        } else {
            Self {
                up,
                across: x_axis,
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

    /// The world direction of a segment whose step is `(sin α, cos α)`.
    #[inline]
    pub fn direction(&self, step: Vec2) -> Vec3 {
        self.across * step.x + self.up * step.y
    }

    /// The world rotation of a segment whose step is `(sin α, cos α)` (α ∈ [−π/2, π/2]),
    /// on a blade turned by `rotation`: the segment's local +Y lies along the segment.
    ///
    /// The half angle comes from the step itself (cos α ≥ 0, so cos(α/2) ≥ √½), so no
    /// further sine is needed.
    #[inline]
    pub fn segment_rotation(&self, rotation: Quat, step: Vec2) -> Quat {
        let half_cos = ((1.0 + step.y.max(0.0)) * 0.5).sqrt();
        let half_sin = step.x / (2.0 * half_cos);
        let axis = self.axis() * half_sin;
        Quat::from_xyzw(axis.x, axis.y, axis.z, half_cos).normalize() * rotation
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
        let plane = BendPlane::new(rotation, wind);
        self.reference_world_pose_with(root, &plane, |i, end, step| {
            joints[i + 1] = end;
            rotations[i] = plane.segment_rotation(rotation, step);
        });
    }

    /// The reference world pose in `plane` (see [`BendPlane::new`]), handed out one
    /// segment at a time: `emit(i, end, step)` for segment `i` (0 at the root) gets the
    /// segment's end joint and its step `(sin α, cos α)` (for
    /// [`BendPlane::segment_rotation`]). Angles, sines and the chain are `f64`.
    pub fn reference_world_pose_with(
        &self,
        root: Vec3,
        plane: &BendPlane,
        mut emit: impl FnMut(usize, Vec3, Vec2),
    ) {
        let length = f64::from(self.height()) / f64::from(self.segments());
        let mut p = DVec2::ZERO;
        for i in 1..=self.segments() {
            let (sin, cos) = self.angle(i, plane.bend).sin_cos();
            p += DVec2::new(sin, cos) * length;
            emit(
                i as usize - 1,
                plane.to_world(root, p),
                Vec2::new(sin as f32, cos as f32),
            );
        }
    }
}

/// A blade's joints under the wind and a trample, docs/model.md's β⃗_i, in `f64`: segment i
/// bends by (π/2) · [(1 − a) · k · Influence(S_i) · min(‖w⃗⊥‖, 1) · ŵ⊥ + a · λ · â⊥], at
/// α_i = min(‖β⃗_i‖, π/2) toward β⃗_i's direction, with segments of length H · h / N.
///
/// `up` is the blade's unit up axis, `wind` the wind vector it feels, `trample` a⃗ at
/// its root, `share` the height share h and `flatten` λ. `emit(i, joint, direction)`
/// gets segment `i`'s end joint and its unit direction.
#[allow(clippy::too_many_arguments)]
pub fn trampled_joints(
    shape: &BladeShape,
    root: Vec3,
    up: Vec3,
    wind: Vec3,
    trample: Vec3,
    share: f32,
    flatten: f32,
    mut emit: impl FnMut(usize, Vec3, Vec3),
) {
    let up = up.as_dvec3();
    let across = |v: DVec3| v - up * v.dot(up);
    let (w, a) = (across(wind.as_dvec3()), across(trample.as_dvec3()));
    let unit = |v: DVec3| {
        let l = v.length();
        if l > 0.0 {
            (v / l, l)
        } else {
            (DVec3::ZERO, 0.0)
        }
    };
    let (w_dir, w_len) = unit(w);
    let (a_dir, _) = unit(a);
    // docs/model.md: a = min(‖a⃗‖, 1), the trample's own length, before the projection.
    let (b, a) = (w_len.min(1.0), trample.as_dvec3().length().min(1.0));
    let n = shape.segments();
    let length = f64::from(shape.height()) * f64::from(share) / f64::from(n);
    let k = f64::from(shape.stiffness());
    let lambda = f64::from(flatten);
    let mut joint = root.as_dvec3();
    for i in 1..=n {
        let s = f64::from(i) / f64::from(n);
        let beta = (w_dir * ((1.0 - a) * k * shape.influence().eval(s) * b) + a_dir * (a * lambda))
            * FRAC_PI_2;
        let (g, magnitude) = unit(beta);
        let alpha = magnitude.min(FRAC_PI_2);
        let direction = g * alpha.sin() + up * alpha.cos();
        joint += direction * length;
        emit(i as usize - 1, joint.as_vec3(), direction.as_vec3());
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
