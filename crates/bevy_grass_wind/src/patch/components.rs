//! What a game spawns to draw blades in patches: [`GrassPatch`], [`InPatch`] and
//! [`BladeLook`]; and [`PatchBlades`], which Bevy keeps.

use bevy::prelude::*;

/// A patch of grass drawn as one mesh: every blade with [`InPatch`] naming it.
///
/// The plugin gives the patch a `Mesh3d` and, unless it has one, a double-sided
/// `StandardMaterial` that takes the blades' vertex colours, lit by Bevy's lights and
/// casting and receiving shadows.
#[derive(Component, Reflect, Clone, Debug, PartialEq)]
#[reflect(Component, Default, Debug)]
#[require(Transform, Visibility)]
pub struct GrassPatch {
    /// Roughness of the default material.
    pub roughness: f32,
}

impl Default for GrassPatch {
    fn default() -> Self {
        Self { roughness: 0.8 }
    }
}

/// Which patch draws a blade: a relationship, whose other side is the patch's
/// [`PatchBlades`]. To move a blade to another patch, insert a new `InPatch`.
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Debug)]
#[require(BladeLook)]
#[relationship(relationship_target = PatchBlades)]
pub struct InPatch(pub Entity);

/// The blades a patch draws, in mesh order: kept by Bevy from their [`InPatch`]es.
/// Despawning a blade takes it out; despawning the patch leaves its blades (without a
/// patch, undrawn).
#[derive(Component, Reflect, Clone, Debug, Default, PartialEq)]
#[reflect(Component, Debug)]
#[relationship_target(relationship = InPatch)]
pub struct PatchBlades(Vec<Entity>);

impl PatchBlades {
    /// The blades, in mesh order.
    pub fn entities(&self) -> &[Entity] {
        &self.0
    }
}

/// How a blade is drawn: its width at the root (it narrows to the tip) and its colours
/// from root to tip.
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default, Debug)]
pub struct BladeLook {
    /// Width at the root, in world units; one that is not finite or is below 0 draws as
    /// 0 (the blade is not seen).
    pub width: f32,
    /// How much of the width is left at the tip (0 a point, 1 no taper), within [0, 1]
    /// (NaN draws as 1).
    pub tip_width: f32,
    /// Colour at the root.
    pub root_color: Color,
    /// Colour at the tip.
    pub tip_color: Color,
}

impl BladeLook {
    /// The width and the tip's share as they are drawn: the width 0 unless finite and
    /// >= 0, the share clamped to [0, 1].
    pub fn drawn(&self) -> (f32, f32) {
        let width = if self.width.is_finite() && self.width > 0.0 {
            self.width
        } else {
            0.0
        };
        let tip = if self.tip_width.is_nan() {
            1.0
        } else {
            self.tip_width.clamp(0.0, 1.0)
        };
        (width, tip)
    }
}

impl Default for BladeLook {
    fn default() -> Self {
        Self {
            width: 0.05,
            tip_width: 0.1,
            root_color: Color::srgb(0.12, 0.28, 0.06),
            tip_color: Color::srgb(0.55, 0.75, 0.25),
        }
    }
}
