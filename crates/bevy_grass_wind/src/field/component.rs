//! [`GrassField`]: what a game spawns for a field of GPU-drawn grass.

use std::fmt;
use std::sync::Arc;

use bevy::prelude::*;
use grass_wind::Influence;
use grass_wind::scatter::FieldSpec;

/// A field of grass drawn by the GPU: a rectangle around its entity's position (its
/// translation at the time the field is built; rotation and scale are not used), filled
/// with blades as [`spec`](Self::spec) says. Changing it, or moving the entity, builds the
/// field again.
#[derive(Component, Clone, Debug, PartialEq)]
#[require(Transform, Visibility)]
pub struct GrassField {
    /// The rectangle, the density, the seed, the segments and the ranges blades are
    /// drawn from.
    pub spec: FieldSpec,
    /// The influence curve of every blade (the exponent is drawn per blade from
    /// `spec.exponent`).
    pub curve: FieldCurve,
    /// The colour at the root.
    pub root_color: Color,
    /// The colour at the tip.
    pub tip_color: Color,
    /// How much of the width is left at the tip (0 a point, 1 no taper).
    pub tip_width: f32,
    /// The ground's height at each point, relative to the field's centre; `None` for
    /// flat ground. Blades stand along its normal when `spec.follow_normal` is set.
    pub heights: Option<HeightFn>,
    /// Roughness of the field's material.
    pub roughness: f32,
    /// Whether the blades are lit (false: flat colour, for tests and stylised looks).
    pub lit: bool,
    /// From this distance to the camera chunks fade out (dithered) over
    /// `fade_distance`; `None` draws every chunk in view.
    pub fade_start: Option<f32>,
    /// The distance over which far chunks fade out.
    pub fade_distance: f32,
}

impl Default for GrassField {
    fn default() -> Self {
        Self {
            spec: FieldSpec::default(),
            curve: FieldCurve::Power,
            root_color: Color::srgb(0.12, 0.28, 0.06),
            tip_color: Color::srgb(0.55, 0.75, 0.25),
            tip_width: 0.1,
            heights: None,
            roughness: 0.8,
            lit: true,
            fade_start: None,
            fade_distance: 10.0,
        }
    }
}

/// The influence curve of a field's blades.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FieldCurve {
    /// `S`.
    Linear,
    /// `S^p`.
    #[default]
    Power,
    /// `S^p + S`.
    PowerPlusLinear,
}

impl FieldCurve {
    /// The curve's number in the shader (0, 1, 2).
    pub fn index(self) -> u32 {
        match self {
            FieldCurve::Linear => 0,
            FieldCurve::Power => 1,
            FieldCurve::PowerPlusLinear => 2,
        }
    }

    /// The curve with exponent `p`.
    pub fn with_exponent(self, p: f32) -> Influence {
        match self {
            FieldCurve::Linear => Influence::Linear,
            FieldCurve::Power => Influence::Power(p),
            FieldCurve::PowerPlusLinear => Influence::PowerPlusLinear(p),
        }
    }
}

/// A ground height function: height at a ground position (X, Z) relative to the field's
/// centre.
#[derive(Clone)]
pub struct HeightFn(pub Arc<dyn Fn(Vec2) -> f32 + Send + Sync>);

impl HeightFn {
    /// The height function `f`.
    pub fn new(f: impl Fn(Vec2) -> f32 + Send + Sync + 'static) -> Self {
        Self(Arc::new(f))
    }
}

impl fmt::Debug for HeightFn {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("HeightFn")
    }
}

impl PartialEq for HeightFn {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}
