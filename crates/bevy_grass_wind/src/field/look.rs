//! The colour a field's shader gives each point of a blade, said on the CPU.

use bevy::prelude::*;
use grass_wind::scatter::{BladeId, channel, seed};

use super::component::GrassField;

/// WGSL's `mix`.
fn mix(a: Vec4, b: Vec4, t: f32) -> Vec4 {
    a * (1.0 - t) + b * t
}

impl GrassField {
    /// The colour (linear RGBA) the field's shader gives the point at `s` of blade `id`'s
    /// length (0 the root, 1 the tip), before the blade's shade and the lighting: the
    /// root and tip colours blended; a dead blade's dry colour (0.7 of it at the root);
    /// a living blade's last `dryness.tips` of its length going over to the dry colour.
    /// Dryness that does not [`validate`](super::FieldDryness::validate) is none.
    pub fn blade_color(&self, id: BladeId, s: f32) -> Vec4 {
        let root = self.root_color.to_linear().to_vec4();
        let tip = self.tip_color.to_linear().to_vec4();
        let green = mix(root, tip, s);
        let dry = self.dryness;
        if dry.validate().is_err() {
            return green;
        }
        let color = dry.color.to_linear().to_vec4();
        let key = self.spec.blade_key(id);
        if dry.dead > 0.0 && seed::unit(seed::draw(key, channel::DRY)) < dry.dead {
            return mix(color * Vec4::new(0.7, 0.7, 0.7, 1.0), color, s);
        }
        if dry.tips > 0.0 && s > 1.0 - dry.tips {
            return mix(green, color, (s - (1.0 - dry.tips)) / dry.tips);
        }
        green
    }
}
