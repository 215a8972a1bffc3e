//! [`Scatter`]: an area filled with blades, deterministically from a seed.

use std::ops::{Range, RangeInclusive};

use bevy::prelude::*;
use grass_wind::Influence;

use crate::blade::Blade;

use super::components::{BladeLook, InPatch};

/// Fills an area with blades, deterministically from a seed: a patch of grass in a line.
///
/// Blades stand at random points of a rectangle (in the X–Z plane, around a center),
/// turned by a random yaw, with height, segments, stiffness and colour drawn from the
/// given ranges.
#[derive(Debug, Clone, PartialEq)]
pub struct Scatter {
    /// How many blades.
    pub count: usize,
    /// Half the rectangle's size along X and Z.
    pub half_size: Vec2,
    /// The seed: the same seed gives the same blades.
    pub seed: u64,
    /// The range blade heights are drawn from, in world units.
    pub height: Range<f32>,
    /// The range segment counts are drawn from (both ends included).
    pub segments: RangeInclusive<u32>,
    /// The range stiffnesses are drawn from, within (0, 1].
    pub stiffness: Range<f32>,
    /// The influence curve of every blade.
    pub influence: Influence,
    /// The look every blade starts from.
    pub look: BladeLook,
    /// How far colours vary from blade to blade (0 none, 1 a lot).
    pub color_variation: f32,
}

impl Default for Scatter {
    fn default() -> Self {
        Self {
            count: 1000,
            half_size: Vec2::splat(5.0),
            seed: 1,
            height: 0.4..0.9,
            segments: 5..=8,
            stiffness: 0.6..1.0,
            influence: Influence::Linear,
            look: BladeLook::default(),
            color_variation: 0.3,
        }
    }
}

impl Scatter {
    /// The blades, as (blade, transform, look), around `center`.
    pub fn blades(&self, center: Vec3) -> impl Iterator<Item = (Blade, Transform, BladeLook)> + '_ {
        let mut state = self.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut next = move || {
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 40) as f32 / (1u64 << 24) as f32
        };
        (0..self.count).map(move |_| {
            let mut pick = |r: &Range<f32>| r.start + (r.end - r.start) * next();
            let x = pick(&(-self.half_size.x..self.half_size.x));
            let z = pick(&(-self.half_size.y..self.half_size.y));
            let yaw = pick(&(0.0..std::f32::consts::TAU));
            let height = pick(&self.height);
            let stiffness = pick(&self.stiffness).clamp(0.01, 1.0);
            let (lo, hi) = (*self.segments.start(), *self.segments.end());
            let segments = lo + ((hi.saturating_sub(lo) + 1) as f32 * next()) as u32;
            let shade = 1.0 + self.color_variation * (next() - 0.5);
            let warm = self.color_variation * (next() - 0.5) * 0.5;
            let tint = |c: Color| {
                let c = c.to_linear();
                Color::linear_rgb(
                    c.red * shade * (1.0 + warm),
                    c.green * shade,
                    c.blue * shade * (1.0 - warm),
                )
            };
            let look = BladeLook {
                root_color: tint(self.look.root_color),
                tip_color: tint(self.look.tip_color),
                ..self.look
            };
            (
                Blade::new(height, segments.min(hi.max(lo)))
                    .with_influence(self.influence)
                    .with_stiffness(stiffness),
                Transform::from_translation(center + Vec3::new(x, 0.0, z))
                    .with_rotation(Quat::from_rotation_y(yaw)),
                look,
            )
        })
    }

    /// Spawns the blades around `center` into `patch`, returning them.
    pub fn spawn(&self, commands: &mut Commands, patch: Entity, center: Vec3) -> Vec<Entity> {
        self.blades(center)
            .map(|(blade, transform, look)| {
                commands
                    .spawn((blade, transform, look, InPatch(patch)))
                    .id()
            })
            .collect()
    }
}
