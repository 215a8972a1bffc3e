//! One blade in its bending plane: the influence curves, the angles and the reference
//! solver, which is the model's formulas written plainly and is the oracle for every
//! faster path.

#[cfg(feature = "bevy_reflect")]
use bevy_reflect::std_traits::ReflectDefault;
use core::f64::consts::FRAC_PI_2;

use glam::DVec2;

pub use crate::check::{MAX_SEGMENTS, check_segments, check_stiffness};
use crate::check::{check_exponent, check_height};
use crate::error::ModelError;

/// How strongly the wind bends a blade at relative height `S` ∈ [0, 1] (0 the root,
/// 1 the tip).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "bevy_reflect", derive(bevy_reflect::Reflect))]
#[cfg_attr(feature = "bevy_reflect", reflect(Debug, PartialEq, Default))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Influence {
    /// `S`: the influence grows evenly from root to tip (the default).
    #[default]
    Linear,
    /// `S^p`: the tip bends much more than the root (`p > 0`).
    Power(
        #[cfg_attr(
            feature = "serde",
            serde(deserialize_with = "crate::checked::exponent")
        )]
        f32,
    ),
    /// `S^p + S`: stronger still (`p > 0`).
    PowerPlusLinear(
        #[cfg_attr(
            feature = "serde",
            serde(deserialize_with = "crate::checked::exponent")
        )]
        f32,
    ),
}

impl Influence {
    /// Influence(S).
    ///
    /// ```
    /// use grass_wind::Influence;
    /// assert_eq!(Influence::Linear.eval(0.5), 0.5);
    /// assert_eq!(Influence::Power(2.0).eval(0.5), 0.25);
    /// assert_eq!(Influence::PowerPlusLinear(2.0).eval(0.5), 0.75);
    /// ```
    #[inline]
    pub fn eval(self, s: f64) -> f64 {
        match self {
            Self::Linear => s,
            Self::Power(p) => s.powf(f64::from(p)),
            Self::PowerPlusLinear(p) => s.powf(f64::from(p)) + s,
        }
    }

    /// Checks the exponent: finite and > 0.
    pub fn validate(&self) -> Result<(), ModelError> {
        match *self {
            Self::Linear => Ok(()),
            Self::Power(p) | Self::PowerPlusLinear(p) => check_exponent(p).map(|_| ()),
        }
    }
}

/// A blade's shape: height H, segment count N, influence curve and stiffness k.
///
/// Built only through checked constructors, so a `BladeShape` is always valid:
/// `H` finite and > 0, `1 ≤ N ≤` [`MAX_SEGMENTS`], the curve's exponent finite and > 0,
/// `k` in (0, 1].
///
/// ```
/// use grass_wind::{BladeShape, Influence};
/// let blade = BladeShape::new(1.0, 8)?.with_influence(Influence::Power(2.0))?;
/// assert_eq!(blade.segment_length(), 0.125);
/// assert!(BladeShape::new(1.0, 0).is_err());
/// # Ok::<(), grass_wind::ModelError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "bevy_reflect", derive(bevy_reflect::Reflect))]
#[cfg_attr(feature = "bevy_reflect", reflect(Debug, PartialEq))]
pub struct BladeShape {
    height: f32,
    segments: u32,
    influence: Influence,
    stiffness: f32,
}

impl BladeShape {
    /// A blade of `height` split into `segments`, linear influence, stiffness 1.
    pub fn new(height: f32, segments: u32) -> Result<Self, ModelError> {
        check_height(height)?;
        check_segments(segments)?;
        Ok(Self {
            height,
            segments,
            influence: Influence::Linear,
            stiffness: 1.0,
        })
    }

    /// All four values at once, each checked.
    pub fn from_parts(
        height: f32,
        segments: u32,
        influence: Influence,
        stiffness: f32,
    ) -> Result<Self, ModelError> {
        Self::new(height, segments)?
            .with_influence(influence)?
            .with_stiffness(stiffness)
    }

    /// The same blade with another influence curve.
    pub fn with_influence(mut self, influence: Influence) -> Result<Self, ModelError> {
        influence.validate()?;
        self.influence = influence;
        Ok(self)
    }

    /// The same blade with stiffness `k` ∈ (0, 1], which scales every angle.
    pub fn with_stiffness(mut self, stiffness: f32) -> Result<Self, ModelError> {
        check_stiffness(stiffness)?;
        self.stiffness = stiffness;
        Ok(self)
    }

    /// The blade's height H, in world units.
    pub fn height(&self) -> f32 {
        self.height
    }

    /// The number of segments N the blade is split into.
    pub fn segments(&self) -> u32 {
        self.segments
    }

    /// The influence curve.
    pub fn influence(&self) -> Influence {
        self.influence
    }

    /// The stiffness k ∈ (0, 1] that scales every angle.
    pub fn stiffness(&self) -> f32 {
        self.stiffness
    }

    /// L = H / N, the length of every segment.
    pub fn segment_length(&self) -> f32 {
        self.height / self.segments as f32
    }

    /// α_i for segment `i` (1 … N) under the bend `b` (the wind as the blade feels it,
    /// in [−1, 1]): `clamp(k · (π/2) · Influence(i/N) · b, −π/2, π/2)`.
    #[inline]
    pub fn angle(&self, i: u32, bend: f64) -> f64 {
        let s = f64::from(i) / f64::from(self.segments);
        (f64::from(self.stiffness) * FRAC_PI_2 * self.influence.eval(s) * bend)
            .clamp(-FRAC_PI_2, FRAC_PI_2)
    }

    /// The N + 1 joints in the bending plane under the bend `b`, by the reference solver
    /// (the formulas, plainly, in `f64`). Joint 0 is the root at (0, 0); x is along the
    /// wind, y up.
    ///
    /// ```
    /// use grass_wind::BladeShape;
    /// let blade = BladeShape::new(2.0, 4)?;
    /// let joints = blade.reference_joints(0.0);
    /// assert_eq!(joints.len(), 5);
    /// assert_eq!(joints[4].y, 2.0);
    /// # Ok::<(), grass_wind::ModelError>(())
    /// ```
    pub fn reference_joints(&self, bend: f64) -> Vec<DVec2> {
        let mut joints = vec![DVec2::ZERO; self.segments as usize + 1];
        self.reference_joints_into(bend, &mut joints);
        joints
    }

    /// [`reference_joints`](Self::reference_joints) into a slice of at least N + 1
    /// joints (the rest is left alone), with no allocation.
    pub fn reference_joints_into(&self, bend: f64, joints: &mut [DVec2]) {
        let length = f64::from(self.height) / f64::from(self.segments);
        let mut joint = DVec2::ZERO;
        joints[0] = joint;
        for i in 1..=self.segments {
            let (sin, cos) = self.angle(i, bend).sin_cos();
            joint += DVec2::new(sin, cos) * length;
            joints[i as usize] = joint;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wind::WindNoise;

    fn assert_joints(got: &[DVec2], want: &[(f64, f64)]) {
        assert_eq!(got.len(), want.len());
        for (g, &(x, y)) in got.iter().zip(want) {
            assert!(
                (g.x - x).abs() < 5e-10 && (g.y - y).abs() < 5e-10,
                "{g} vs ({x}, {y})"
            );
        }
    }

    #[test]
    fn joints_at_1_25_linear() {
        let blade = BladeShape::new(1.0, 8).unwrap();
        let omega = WindNoise::default().omega(1.25);
        assert_joints(
            &blade.reference_joints(omega),
            &[
                (0.0, 0.0),
                (0.003555527, 0.124949423),
                (0.010663703, 0.249747154),
                (0.021318777, 0.374292204),
                (0.035512126, 0.498483785),
                (0.053232264, 0.622221398),
                (0.074464852, 0.745404908),
                (0.099192706, 0.867934632),
                (0.127395817, 0.989711413),
            ],
        );
    }

    #[test]
    fn joints_at_3_7_power_plus_linear() {
        let blade = BladeShape::new(2.0, 5)
            .unwrap()
            .with_influence(Influence::PowerPlusLinear(2.0))
            .unwrap();
        let omega = WindNoise::default().omega(3.7);
        assert_joints(
            &blade.reference_joints(omega),
            &[
                (0.0, 0.0),
                (0.038960989, 0.398098030),
                (0.129230010, 0.787779315),
                (0.281389942, 1.157708166),
                (0.502384028, 1.491117245),
                (0.792918455, 1.766053141),
            ],
        );
    }

    #[test]
    fn joints_at_0_power_reaches_the_clamp() {
        let blade = BladeShape::new(1.0, 4)
            .unwrap()
            .with_influence(Influence::Power(2.0))
            .unwrap();
        let omega = WindNoise::default().omega(0.0);
        assert_eq!(blade.angle(4, omega), -FRAC_PI_2);
        assert_joints(
            &blade.reference_joints(omega),
            &[
                (0.0, 0.0),
                (-0.024504285, 0.248796182),
                (-0.120175143, 0.479766065),
                (-0.313427757, 0.638364386),
                (-0.563427757, 0.638364386),
            ],
        );
    }

    #[test]
    fn bad_shapes_name_their_field() {
        assert_eq!(BladeShape::new(0.0, 8).unwrap_err().field, "height");
        assert_eq!(BladeShape::new(f32::NAN, 8).unwrap_err().field, "height");
        assert_eq!(BladeShape::new(1.0, 0).unwrap_err().field, "segments");
        assert_eq!(
            BladeShape::new(1.0, MAX_SEGMENTS + 1).unwrap_err().field,
            "segments"
        );
        let blade = BladeShape::new(1.0, 8).unwrap();
        assert_eq!(
            blade
                .with_influence(Influence::Power(-1.0))
                .unwrap_err()
                .field,
            "influence.p"
        );
        assert_eq!(blade.with_stiffness(0.0).unwrap_err().field, "stiffness");
        assert_eq!(blade.with_stiffness(1.5).unwrap_err().field, "stiffness");
    }
}
