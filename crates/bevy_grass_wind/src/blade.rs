//! [`Blade`]: what a game spawns for a blade of grass.

use bevy::prelude::*;
use grass_wind::{BladeShape, Influence, ModelError};

use crate::pose::BladePose;

/// A blade of grass rooted at its entity's position, standing along its entity's up axis
/// (the `GlobalTransform`'s Y).
///
/// Its fields may be changed at any time; the pose follows on the next tick. A blade
/// whose values are out of range is reported once with `warn!` and left standing
/// straight (see [`Blade::shape`] for the limits).
///
/// Height is in world units: the entity's scale does not stretch the blade.
#[derive(Component, Reflect, Clone, Debug, PartialEq)]
#[reflect(Component, Default, Debug, PartialEq)]
#[require(BladePose, Transform)]
pub struct Blade {
    /// The blade's height H in world units, finite and > 0.
    pub height: f32,
    /// Its number of segments N, from 1 to [`grass_wind::MAX_SEGMENTS`].
    pub segments: u32,
    /// How strongly the wind bends it at each height.
    pub influence: Influence,
    /// The stiffness k ∈ (0, 1], which scales every angle (1 bends as the model does; lower is stiffer).
    pub stiffness: f32,
}

impl Default for Blade {
    fn default() -> Self {
        Self::new(1.0, 8)
    }
}

impl Blade {
    /// A blade of `height` in `segments`, with linear influence and stiffness 1.
    pub fn new(height: f32, segments: u32) -> Self {
        Self {
            height,
            segments,
            influence: Influence::Linear,
            stiffness: 1.0,
        }
    }

    /// The same blade with another influence curve.
    pub fn with_influence(mut self, influence: Influence) -> Self {
        self.influence = influence;
        self
    }

    /// The same blade with stiffness `k`.
    pub fn with_stiffness(mut self, stiffness: f32) -> Self {
        self.stiffness = stiffness;
        self
    }

    /// The blade's values, checked: the error names the field, the value and the limit.
    pub fn shape(&self) -> Result<BladeShape, ModelError> {
        BladeShape::from_parts(self.height, self.segments, self.influence, self.stiffness)
    }
}

impl Blade {
    /// The blade's height and segments alone, if those are usable: the shape a blade
    /// with another bad value stands straight in.
    pub(crate) fn straight_shape(&self) -> Option<BladeShape> {
        BladeShape::new(self.height, self.segments).ok()
    }
}
