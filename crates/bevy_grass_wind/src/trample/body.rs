//! Footprints shaped like the body that makes them: a [`TramplerShape`] beside a
//! [`GrassTrampler`](super::GrassTrampler) gives its footprint a core of that shape
//! (`grass_wind::trample::FootprintShape`), and [`body_footprint`] finds the shape and
//! the radius ρ of a ball, a capsule or a box as a physics engine gives them, turned with
//! the body. The physics features (`avian`, `rapier`) use it for their colliders.

use bevy::prelude::*;
use grass_wind::trample::FootprintShape;

/// The shape of a [`GrassTrampler`](super::GrassTrampler)'s footprint: its core, swept
/// from where the trampler was last tick to where it is, and every ground point within
/// the trampler's radius ρ of it. Without one a trampler's footprint is the model's
/// disc. A shape out of range (a length not finite, under 0 or past 64 m, a yaw not
/// finite) stamps nothing, said once.
#[derive(Component, Reflect, Clone, Copy, Debug, Default, PartialEq)]
#[reflect(Component, Default, Debug)]
pub struct TramplerShape(pub FootprintShape);

/// A body's shape as a physics engine gives it, in the body's own frame (its scale
/// applied), about its position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BodyShape {
    /// A ball.
    Ball {
        /// Its radius.
        radius: f32,
    },
    /// A capsule.
    Capsule {
        /// One end of its segment.
        a: Vec3,
        /// The other end.
        b: Vec3,
        /// Its radius.
        radius: f32,
    },
    /// A box.
    Cuboid {
        /// Half its sides.
        half_size: Vec3,
    },
    /// Any other shape, by the world box it fills.
    Bound {
        /// The box's half size across X and Z.
        half_size: Vec2,
        /// How far the box's lowest point is below the body's position.
        below: f32,
    },
}

/// A body's footprint: the [`TramplerShape`] and the radius ρ its trampler stamps with,
/// and how far its lowest point is below its position (for `max_height`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyFootprint {
    /// The footprint's core.
    pub shape: FootprintShape,
    /// Its radius ρ: the ball's and the capsule's own, a box's `falloff` (or less, for
    /// a thin box).
    pub radius: f32,
    /// How far below the body's position its lowest point is.
    pub below: f32,
}

impl BodyFootprint {
    /// The trampler and its shape that stamp this footprint at `strength`: what a
    /// collider trampler is given when it comes down.
    pub fn trampler(&self, strength: f32) -> (super::GrassTrampler, TramplerShape) {
        (
            super::GrassTrampler {
                radius: self.radius,
                strength,
            },
            TramplerShape(self.shape),
        )
    }

    /// Sets `trampler` and `shape` to this footprint at `strength`, each only where it
    /// differs (so change detection sees real changes). A radius that is not finite or
    /// not above 0 (a shape with no size) leaves the trampler's radius as it was.
    pub fn apply(
        &self,
        strength: f32,
        trampler: &mut Mut<super::GrassTrampler>,
        shape: &mut Mut<TramplerShape>,
    ) {
        let radius = if self.radius.is_finite() && self.radius > 0.0 {
            self.radius
        } else {
            trampler.radius
        };
        let wanted = super::GrassTrampler { radius, strength };
        if **trampler != wanted {
            **trampler = wanted;
        }
        if shape.0 != self.shape {
            shape.0 = self.shape;
        }
    }
}

/// The yaw of a ground direction (X, Z) as [`FootprintShape`] turns: its local X is
/// (cos yaw, −sin yaw).
fn yaw_of(d: Vec2) -> f32 {
    (-d.y).atan2(d.x)
}

/// The footprint of a body of `shape` turned by `rotation`. A ball's is a disc. A
/// capsule's is its axis laid on the ground (a point for a standing one) with its radius.
/// A box standing upright (its local Y within about 5° of +Y) prints its own rectangle,
/// turned with the body; a tilted one the rectangle of its world box. A box's value
/// falls to nothing at its outline over `falloff`, so the grass is trampled up to its
/// edges and not beyond them.
pub fn body_footprint(shape: BodyShape, rotation: Quat, falloff: f32) -> BodyFootprint {
    match shape {
        BodyShape::Ball { radius } => BodyFootprint {
            shape: FootprintShape::Point,
            radius,
            below: radius,
        },
        BodyShape::Capsule { a, b, radius } => {
            let (a, b) = (rotation * a, rotation * b);
            let axis = (b - a).xz() * 0.5;
            let length = axis.length();
            let shape = if length > 0.0 && length.is_finite() {
                FootprintShape::Segment {
                    half_length: length,
                    yaw: yaw_of(axis),
                }
            } else {
                FootprintShape::Point
            };
            BodyFootprint {
                shape,
                radius,
                below: radius - a.y.min(b.y),
            }
        }
        BodyShape::Cuboid { half_size } => {
            let m = Mat3::from_quat(rotation);
            let below = (m.x_axis * half_size.x).y.abs()
                + (m.y_axis * half_size.y).y.abs()
                + (m.z_axis * half_size.z).y.abs();
            let (half, yaw) = if m.y_axis.y > 0.996 || m.y_axis.y < -0.996 {
                (half_size.xz(), yaw_of(m.x_axis.xz()))
            } else {
                let extent = |row: usize| {
                    (0..3)
                        .map(|c| (m.col(c)[row] * half_size[c]).abs())
                        .sum::<f32>()
                };
                (Vec2::new(extent(0), extent(2)), 0.0)
            };
            let (shape, radius) = FootprintShape::of_box(half, yaw, falloff);
            BodyFootprint {
                shape,
                radius,
                below,
            }
        }
        BodyShape::Bound { half_size, below } => BodyFootprint {
            shape: FootprintShape::Point,
            radius: half_size.x.max(half_size.y),
            below,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_turned_box_prints_its_own_rectangle_and_a_lying_capsule_its_axis() {
        let turn = Quat::from_rotation_y(0.4);
        let f = body_footprint(
            BodyShape::Cuboid {
                half_size: Vec3::new(1.0, 0.5, 0.6),
            },
            turn,
            0.25,
        );
        match f.shape {
            FootprintShape::Rect { half_size, yaw } => {
                assert!((half_size - Vec2::new(0.75, 0.35)).length() < 1e-6);
                assert!((yaw - 0.4).abs() < 1e-6, "{yaw}");
            }
            other => panic!("{other:?}"),
        }
        assert!((f.radius - 0.25).abs() < 1e-6 && (f.below - 0.5).abs() < 1e-6);
        // A capsule along its local Y, laid down along world X.
        let lying = Quat::from_rotation_z(std::f32::consts::FRAC_PI_2);
        let f = body_footprint(
            BodyShape::Capsule {
                a: Vec3::new(0.0, -1.0, 0.0),
                b: Vec3::new(0.0, 1.0, 0.0),
                radius: 0.3,
            },
            lying,
            0.25,
        );
        match f.shape {
            FootprintShape::Segment { half_length, yaw } => {
                assert!((half_length - 1.0).abs() < 1e-5);
                assert!(yaw.sin().abs() < 1e-5, "along X: {yaw}");
            }
            other => panic!("{other:?}"),
        }
        assert!((f.below - 0.3).abs() < 1e-5, "{f:?}");
        // Standing, it is a disc.
        let f = body_footprint(
            BodyShape::Capsule {
                a: Vec3::new(0.0, -1.0, 0.0),
                b: Vec3::new(0.0, 1.0, 0.0),
                radius: 0.3,
            },
            Quat::IDENTITY,
            0.25,
        );
        assert_eq!(f.shape, FootprintShape::Point);
        assert!((f.below - 1.3).abs() < 1e-6);
    }
}
