//! How a field's blades look beyond their shapes from the seed: colour patches, twist,
//! flowers and seed heads among them, and how they take the light; and the colour and
//! ribbon the shader gives each point of a blade, said on the CPU. Every part is off by
//! default and costs nothing then; each is drawn per blade from the seed, so the CPU
//! knows what the GPU drew.

use bevy::prelude::*;
use grass_wind::ModelError;
use grass_wind::scatter::{BladeId, channel, seed};

use super::component::GrassField;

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
}

impl Default for FieldHues {
    fn default() -> Self {
        Self {
            color: Color::srgb(0.7, 0.72, 0.25),
            size: 9.0,
            amount: 0.5,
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

/// What a blade of a field is ([`GrassField::blade_plant`]).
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

fn share(name: &str, v: f32) -> Result<(), ModelError> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(ModelError::new(name, v, "must be in [0, 1]"))
    }
}

impl GrassField {
    /// Checks the look: the twist, the colour patches, the plants and the light. The
    /// error names the first bad value and its limit.
    pub fn validate_look(&self) -> Result<(), ModelError> {
        if !(self.twist.is_finite() && (0.0..=core::f32::consts::PI).contains(&self.twist)) {
            return Err(ModelError::new("twist", self.twist, "must be in [0, π]"));
        }
        if let Some(hues) = &self.hues {
            if !(hues.size.is_finite() && hues.size > 0.0) {
                return Err(ModelError::new(
                    "hues.size",
                    hues.size,
                    "must be finite and > 0",
                ));
            }
            share("hues.amount", hues.amount)?;
        }
        let plants = &self.plants;
        share("plants.flowers", plants.flowers)?;
        share("plants.seed_heads", plants.seed_heads)?;
        if plants.flowers + plants.seed_heads > 1.0 {
            return Err(ModelError::new(
                "plants.seed_heads",
                plants.seed_heads,
                format!(
                    "must be at most 1 - plants.flowers ({})",
                    1.0 - plants.flowers
                ),
            ));
        }
        if !(0.0..=0.5).contains(&plants.flower_size) {
            return Err(ModelError::new(
                "plants.flower_size",
                plants.flower_size,
                "must be in [0, 0.5]",
            ));
        }
        let light = &self.light;
        if !(0.0..=1.2).contains(&light.rounding) {
            return Err(ModelError::new(
                "light.rounding",
                light.rounding,
                "must be in [0, 1.2]",
            ));
        }
        share("light.translucency", light.translucency)?;
        share("light.root_ambient", light.root_ambient)
    }

    /// What blade `id` is: its own draw from the seed against the plants' shares (grass
    /// where the look does not [`validate`](Self::validate_look)).
    pub fn blade_plant(&self, id: BladeId) -> FieldPlant {
        if self.validate_look().is_err() {
            return FieldPlant::Grass;
        }
        let u = seed::unit(seed::draw(self.spec.blade_key(id), PLANT_CHANNEL));
        let plants = &self.plants;
        if u < plants.flowers {
            FieldPlant::Flower
        } else if u < plants.flowers + plants.seed_heads {
            FieldPlant::SeedHead
        } else {
            FieldPlant::Grass
        }
    }

    /// How far blade `id`'s ribbon turns about its spine from root to tip, in radians:
    /// its own draw in [−`twist`, `twist`); a point at `s` of the length turns `s` of it.
    /// None where the look does not [`validate`](Self::validate_look).
    pub fn blade_twist(&self, id: BladeId) -> f32 {
        if self.validate_look().is_err() {
            return 0.0;
        }
        let u = seed::unit(seed::draw(self.spec.blade_key(id), TWIST_CHANNEL));
        self.twist * (2.0 * u - 1.0)
    }

    /// Half the width the shader gives blade `id`'s ribbon at `s` of its length, for a
    /// root width `width` drawn in full: a blade of grass tapers to `tip_width` of it; a
    /// flower's stem is [`STEM_WIDTH`] of it and its head, over its last segment,
    /// `plants.flower_size`; a seed head's stem is the same and its ear swells to
    /// [`EAR_WIDTH`] past [`EAR_START`].
    pub fn ribbon_half_width(&self, id: BladeId, width: f32, s: f32) -> f32 {
        let n = self.spec.segments as f32;
        match self.blade_plant(id) {
            FieldPlant::Grass => width * 0.5 * (1.0 - s * (1.0 - self.tip_width)),
            FieldPlant::Flower if s * n > n - 1.5 => self.plants.flower_size * 0.5,
            FieldPlant::SeedHead if s > EAR_START => {
                let t = (s - EAR_START) / (1.0 - EAR_START);
                let swell = (core::f32::consts::PI * t).sin();
                width * 0.5 * (STEM_WIDTH + (EAR_WIDTH - STEM_WIDTH) * swell)
            }
            FieldPlant::Flower | FieldPlant::SeedHead => width * 0.5 * STEM_WIDTH,
        }
    }

    /// The colour (linear RGBA) the field's shader gives the point at `s` of blade `id`'s
    /// length (0 the root, 1 the tip), before the blade's shade and the lighting: the
    /// root and tip colours blended, the tip turned by the colour patches at the blade's
    /// place; a dead blade's dry colour (0.7 of it at the root); a living blade's last
    /// `dryness.tips` of its length going over to the dry colour; a flower's head in its
    /// colour, turned by the colour patches as a tip is; a seed head's ear in its colour. A look or dryness that does not validate is
    /// drawn as none.
    pub fn blade_color(&self, id: BladeId, s: f32) -> Vec4 {
        let root = self.root_color.to_linear().to_vec4();
        let mut tip = self.tip_color.to_linear().to_vec4();
        let key = self.spec.blade_key(id);
        if self.validate_look().is_ok() {
            let plant = self.blade_plant(id);
            if plant == FieldPlant::SeedHead && s > EAR_START {
                return self.plants.seed_color.to_linear().to_vec4();
            }
            let (hue, turn) = match (self.hues, self.spec.blade_place(id)) {
                (Some(hues), Some(p)) => {
                    let field = seed::field_key(self.spec.seed);
                    let n = grass_wind::scatter::noise(seed::hash(field ^ HUE_SALT), p / hues.size);
                    (hues.color.to_linear().to_vec4(), hues.amount * n)
                }
                _ => (Vec4::ZERO, 0.0),
            };
            let n = self.spec.segments as f32;
            if plant == FieldPlant::Flower && s * n > n - 1.5 {
                return mix(self.plants.flower_color.to_linear().to_vec4(), hue, turn);
            }
            tip = mix(tip, hue, turn);
        }
        let green = mix(root, tip, s);
        let dry = self.dryness;
        if dry.validate().is_err() {
            return green;
        }
        let color = dry.color.to_linear().to_vec4();
        if dry.dead > 0.0 && seed::unit(seed::draw(key, channel::DRY)) < dry.dead {
            return mix(color * Vec4::new(0.7, 0.7, 0.7, 1.0), color, s);
        }
        if dry.tips > 0.0 && s > 1.0 - dry.tips {
            return mix(green, color, (s - (1.0 - dry.tips)) / dry.tips);
        }
        green
    }
}

/// WGSL's `mix`.
fn mix(a: Vec4, b: Vec4, t: f32) -> Vec4 {
    a * (1.0 - t) + b * t
}
