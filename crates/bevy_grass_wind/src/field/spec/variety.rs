//! How a field's blades look beyond their shapes from the seed: colour patches, twist,
//! flowers and seed heads among them, and how they take the light. Every part is off by
//! default and costs nothing then; each is drawn per blade from the seed, so the CPU
//! knows what the GPU drew (`GrassField::blade_color`, `ribbon_half_width`,
//! `blade_twist`).

use bevy::prelude::*;

/// The draw that turns a blade (`GrassField::blade_twist`), the same in
/// `field_common.wgsl`.
pub const TWIST_CHANNEL: u32 = 12;
/// The draw that makes a blade a flower or a seed head (`GrassField::blade_plant`).
pub const PLANT_CHANNEL: u32 = 13;
/// The salt of the colour patches' noise, the same in `field_common.wgsl`.
pub const HUE_SALT: u32 = 0x3C6E_F372;
/// Where a seed head's ear starts, in shares of the blade's length.
pub const EAR_START: f32 = 0.6;
/// A seed head's ear at its widest, in root widths.
pub const EAR_WIDTH: f32 = 1.8;
/// A flower's or seed head's stem, in root widths.
pub const STEM_WIDTH: f32 = 0.5;

/// Colour patches: a low-frequency noise across the field (its own, from the seed)
/// turns blades' tips towards [`color`](Self::color), up to [`amount`](Self::amount)
/// of the way, so stretches of the field are yellower or bluer than others.
#[derive(Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Debug, Default)]
pub struct FieldHues {
    /// The colour the patches turn tips towards.
    pub color: Color,
    /// The patches' size, in units (finite, over 0).
    pub size: f32,
    /// The most a tip turns, in [0, 1].
    pub amount: f32,
    /// How much of that turn a blade of grass takes, in [0, 1]: 1 all of it, 0 none (only
    /// flower heads turn: drifts of differently coloured flowers in an even green).
    pub grass: f32,
}

impl Default for FieldHues {
    fn default() -> Self {
        Self {
            color: Color::srgb(0.7, 0.72, 0.25),
            size: 9.0,
            amount: 0.5,
            grass: 1.0,
        }
    }
}

/// Flowers and seed heads among a field's blades: each blade's own draw from the seed
/// makes it one of them, [`flowers`](Self::flowers) and
/// [`seed_heads`](Self::seed_heads) of the blades. They stand on the blade's spine, so
/// the same wind bends them at their blade's tip: a flower is a thin stem with a head
/// at its tip, as long as it is wide (at most a segment: its last joint but one is
/// drawn that far below the tip, along the tip's direction); a seed head is a thin stem
/// with an ear over the top 2/5 of it.
#[derive(Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Debug, Default)]
pub struct FieldPlants {
    /// The share of blades that are flowers, in [0, 1].
    pub flowers: f32,
    /// A flower's head colour.
    pub flower_color: Color,
    /// A flower head's width, in units, in [0, 0.5].
    pub flower_size: f32,
    /// The share of blades that are seed heads, in [0, 1]; with the flowers', at most 1.
    pub seed_heads: f32,
    /// A seed head's ear colour.
    pub seed_color: Color,
}

impl Default for FieldPlants {
    fn default() -> Self {
        Self {
            flowers: 0.0,
            flower_color: Color::srgb(0.95, 0.85, 0.25),
            flower_size: 0.05,
            seed_heads: 0.0,
            seed_color: Color::srgb(0.78, 0.7, 0.45),
        }
    }
}

/// What a blade of a field is ([`GrassField::blade_plant`](crate::field::GrassField::blade_plant)).
#[derive(Reflect, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FieldPlant {
    /// A blade of grass.
    Grass,
    /// A flower.
    Flower,
    /// A seed head.
    SeedHead,
}

/// How a field's blades take the light, within the standard material's lighting.
#[derive(Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Debug, Default)]
pub struct FieldLight {
    /// How far the normal turns out towards each edge of a blade, in radians in
    /// [0, 1.2]: a blade shades as a leaf curved across its width (0: flat).
    pub rounding: f32,
    /// The share of the sun's light let through a blade, in [0, 1]: lit from behind, a
    /// blade glows. It is a Lambert lobe on the blade's far side for each directional
    /// light, as the standard material's diffuse transmission is, but only its diffuse
    /// term and only for directional lights, added in the field's fragment shader (the
    /// standard material's lights every fragment a second time: on the software driver
    /// it cost 40% of a meadow's frame).
    pub translucency: f32,
    /// The ambient light a blade's root gets, as a share of its tip's, in [0, 1], rising
    /// evenly up the blade (1: none held back): the grass's own shade near the ground.
    pub root_ambient: f32,
}

impl Default for FieldLight {
    fn default() -> Self {
        Self {
            rounding: 0.0,
            translucency: 0.0,
            root_ambient: 1.0,
        }
    }
}
