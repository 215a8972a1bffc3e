//! A field's look, checked, and the colour, ribbon and turn the shader gives each point
//! of a blade, said on the CPU (the parts of the look are [`variety`](crate::field::variety)'s).

use bevy::prelude::*;
use grass_wind::ModelError;
use grass_wind::scatter::{BladeId, channel, seed};

use crate::field::component::GrassField;
use crate::field::variety::{
    EAR_START, EAR_WIDTH, FieldPlant, HUE_SALT, PLANT_CHANNEL, STEM_WIDTH, TWIST_CHANNEL,
};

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
            share("hues.grass", hues.grass)?;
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
        self.drawn_plant(self.spec.blade_key(id))
    }

    /// What the blade keyed `key` is by its draw, the look not checked.
    fn drawn_plant(&self, key: u32) -> FieldPlant {
        let u = seed::unit(seed::draw(key, PLANT_CHANNEL));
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
    /// place (`hues.grass` of their turn); a dead blade's dry colour (0.7 of it at the root); a living blade's last
    /// `dryness.tips` of its length going over to the dry colour; a flower's head in its
    /// colour, turned by the colour patches as a tip is; a seed head's ear in its colour. A look or dryness that does not validate is
    /// drawn as none.
    pub fn blade_color(&self, id: BladeId, s: f32) -> Vec4 {
        let root = self.root_color.to_linear().to_vec4();
        let mut tip = self.tip_color.to_linear().to_vec4();
        let key = self.spec.blade_key(id);
        if self.validate_look().is_ok() {
            let plant = self.drawn_plant(key);
            if plant == FieldPlant::SeedHead && s > EAR_START {
                return self.plants.seed_color.to_linear().to_vec4();
            }
            let (hue, turn, grass) = match (self.hues, self.spec.blade_place(id)) {
                (Some(hues), Some(p)) => {
                    let field = seed::field_key(self.spec.seed);
                    let n = grass_wind::scatter::noise(seed::hash(field ^ HUE_SALT), p / hues.size);
                    (
                        hues.color.to_linear().to_vec4(),
                        hues.amount * n,
                        hues.grass,
                    )
                }
                _ => (Vec4::ZERO, 0.0, 0.0),
            };
            let n = self.spec.segments as f32;
            if plant == FieldPlant::Flower && s * n > n - 1.5 {
                return mix(self.plants.flower_color.to_linear().to_vec4(), hue, turn);
            }
            tip = mix(tip, hue, turn * grass);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::{FieldHues, FieldLight, FieldPlants};

    #[test]
    fn a_bad_look_is_refused_by_name_and_drawn_plain() {
        let good = GrassField::default();
        good.validate_look().expect("the default look");
        let bad = [
            (
                GrassField {
                    twist: f32::NAN,
                    ..good.clone()
                },
                "twist",
            ),
            (
                GrassField {
                    twist: 4.0,
                    ..good.clone()
                },
                "twist",
            ),
            (
                GrassField {
                    hues: Some(FieldHues {
                        size: 0.0,
                        ..FieldHues::default()
                    }),
                    ..good.clone()
                },
                "hues.size",
            ),
            (
                GrassField {
                    hues: Some(FieldHues {
                        amount: 1.5,
                        ..FieldHues::default()
                    }),
                    ..good.clone()
                },
                "hues.amount",
            ),
            (
                GrassField {
                    hues: Some(FieldHues {
                        grass: -0.5,
                        ..FieldHues::default()
                    }),
                    ..good.clone()
                },
                "hues.grass",
            ),
            (
                GrassField {
                    plants: FieldPlants {
                        flowers: 0.7,
                        seed_heads: 0.5,
                        ..FieldPlants::default()
                    },
                    ..good.clone()
                },
                "plants.seed_heads",
            ),
            (
                GrassField {
                    plants: FieldPlants {
                        flower_size: -0.1,
                        ..FieldPlants::default()
                    },
                    ..good.clone()
                },
                "plants.flower_size",
            ),
            (
                GrassField {
                    light: FieldLight {
                        rounding: 2.0,
                        ..FieldLight::default()
                    },
                    ..good.clone()
                },
                "light.rounding",
            ),
            (
                GrassField {
                    light: FieldLight {
                        translucency: f32::NAN,
                        ..FieldLight::default()
                    },
                    ..good.clone()
                },
                "light.translucency",
            ),
        ];
        let id = BladeId {
            cell: (0, 0),
            index: 3,
        };
        for (field, name) in bad {
            assert_eq!(field.validate_look().expect_err("refused").field, name);
            // Refused, the blade is plain grass, untwisted.
            assert_eq!(field.blade_plant(id), FieldPlant::Grass);
            assert_eq!(field.blade_twist(id), 0.0);
        }
    }

    #[test]
    fn plants_take_their_shares_and_their_shapes() {
        let field = GrassField {
            plants: FieldPlants {
                flowers: 0.2,
                seed_heads: 0.3,
                flower_size: 0.06,
                ..FieldPlants::default()
            },
            twist: 1.0,
            ..GrassField::default()
        };
        let n = field.spec.blades_per_chunk();
        let mut counts = [0u32; 3];
        let (mut lo, mut hi) = (0.0f32, 0.0f32);
        for index in 0..n {
            let id = BladeId {
                cell: (1, 2),
                index,
            };
            counts[field.blade_plant(id) as usize] += 1;
            let t = field.blade_twist(id);
            assert!((-1.0..1.0).contains(&t), "{t}");
            (lo, hi) = (lo.min(t), hi.max(t));
        }
        let share = |c: u32| c as f32 / n as f32;
        assert!((share(counts[1]) - 0.2).abs() < 0.03, "{counts:?}");
        assert!((share(counts[2]) - 0.3).abs() < 0.03, "{counts:?}");
        assert!(lo < -0.9 && hi > 0.9, "twists span {lo}..{hi}");
        // The shapes, from their definitions: a blade of grass tapers from w/2 to
        // tip_width of it; a flower's head is its size across its last segment; a seed
        // head's ear is widest, 0.9 w, at 0.8 of the length.
        let w = 0.04;
        let of = |plant: FieldPlant| {
            (0..n)
                .map(|index| BladeId {
                    cell: (1, 2),
                    index,
                })
                .find(|id| field.blade_plant(*id) == plant)
                .expect("one of each")
        };
        let grass = of(FieldPlant::Grass);
        assert_eq!(field.ribbon_half_width(grass, w, 0.0), 0.02);
        assert!((field.ribbon_half_width(grass, w, 1.0) - 0.02 * field.tip_width).abs() < 1e-7);
        let flower = of(FieldPlant::Flower);
        let segments = field.spec.segments as f32;
        assert_eq!(field.ribbon_half_width(flower, w, 1.0), 0.03);
        assert_eq!(
            field.ribbon_half_width(flower, w, (segments - 1.0) / segments),
            0.03
        );
        assert_eq!(field.ribbon_half_width(flower, w, 0.5), 0.01);
        let ear = of(FieldPlant::SeedHead);
        assert!((field.ribbon_half_width(ear, w, 0.8) - 0.036).abs() < 1e-6);
        assert_eq!(field.ribbon_half_width(ear, w, 0.3), 0.01);
    }
}
