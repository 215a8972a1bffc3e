//! An edit's brush and action.

use glam::Vec2;

use crate::error::ModelError;

/// Where a brush acts, on the ground, relative to the field's center (X, Z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EditShape {
    /// A disc: full strength within `radius − falloff` of `center`, fading linearly to
    /// none at `radius`.
    Circle {
        /// The disc's center.
        center: Vec2,
        /// Its radius, over 0.
        radius: f32,
        /// The width of its fading rim, in [0, radius].
        falloff: f32,
    },
    /// A rectangle of full strength, turned by `yaw` radians (about +Y: from +X towards
    /// −Z, as a Bevy rotation about Y turns it).
    Rect {
        /// Its center.
        center: Vec2,
        /// Half its size along its own X and Z, each over 0.
        half_size: Vec2,
        /// Its turn, in radians.
        yaw: f32,
    },
}

/// What an edit does under its brush.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EditOp {
    /// Clears blades: at strength s a share s of them is gone (all at full strength).
    Clear,
    /// Undoes every edit where the brush has any strength.
    Restore,
    /// Blades keep `keep` ∈ [0, 1) of their height at full strength (1 − s·(1 − keep)
    /// at strength s); a later mow only lowers them.
    Mow {
        /// The share of the height kept.
        keep: f32,
    },
}

impl EditShape {
    /// Checks the brush; the error names the first bad value and its limit.
    pub fn validate(&self) -> Result<(), ModelError> {
        let center = match *self {
            EditShape::Circle {
                center,
                radius,
                falloff,
            } => {
                if !(radius.is_finite() && radius > 0.0) {
                    return Err(ModelError::new(
                        "radius",
                        f64::from(radius),
                        "must be finite and over 0",
                    ));
                }
                if !(falloff.is_finite() && (0.0..=radius).contains(&falloff)) {
                    return Err(ModelError::new(
                        "falloff",
                        f64::from(falloff),
                        "must be finite, in [0, radius]",
                    ));
                }
                center
            }
            EditShape::Rect {
                center,
                half_size,
                yaw,
            } => {
                for (name, v) in [("half_size.x", half_size.x), ("half_size.y", half_size.y)] {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(ModelError::new(
                            name,
                            f64::from(v),
                            "must be finite and over 0",
                        ));
                    }
                }
                if !yaw.is_finite() {
                    return Err(ModelError::new("yaw", f64::from(yaw), "must be finite"));
                }
                center
            }
        };
        for (name, v) in [("center.x", center.x), ("center.z", center.y)] {
            if !v.is_finite() {
                return Err(ModelError::new(name, f64::from(v), "must be finite"));
            }
        }
        Ok(())
    }

    /// Half the side of the square about the center the brush reaches.
    pub(crate) fn reach(&self) -> f32 {
        match *self {
            EditShape::Circle { radius, .. } => radius,
            EditShape::Rect { half_size, .. } => half_size.length(),
        }
    }

    pub(crate) fn center(&self) -> Vec2 {
        match *self {
            EditShape::Circle { center, .. } | EditShape::Rect { center, .. } => center,
        }
    }

    /// The brush's strength at `p`, in [0, 1].
    pub fn strength(&self, p: Vec2) -> f32 {
        match *self {
            EditShape::Circle {
                center,
                radius,
                falloff,
            } => {
                let d = p.distance(center);
                if d >= radius {
                    0.0
                } else if d <= radius - falloff {
                    1.0
                } else {
                    ((radius - d) / falloff).clamp(0.0, 1.0)
                }
            }
            EditShape::Rect {
                center,
                half_size,
                yaw,
            } => {
                // Into the rectangle's own axes: turned back by −yaw about +Y.
                let d = p - center;
                let (s, c) = yaw.sin_cos();
                let local = Vec2::new(c * d.x - s * d.y, s * d.x + c * d.y);
                if local.x.abs() <= half_size.x && local.y.abs() <= half_size.y {
                    1.0
                } else {
                    0.0
                }
            }
        }
    }
}

impl EditOp {
    /// Checks the action; the error names the bad value and its limit.
    pub fn validate(&self) -> Result<(), ModelError> {
        match *self {
            EditOp::Mow { keep } if !(keep.is_finite() && (0.0..1.0).contains(&keep)) => Err(
                ModelError::new("keep", f64::from(keep), "must be in [0, 1)"),
            ),
            _ => Ok(()),
        }
    }
}
