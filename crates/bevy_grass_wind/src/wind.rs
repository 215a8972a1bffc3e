//! [`Wind`]: what a game spawns for a wind, global or local.

use bevy::prelude::*;
use grass_wind::WindModel;

/// A wind: the model's ω(t) placed in the world ([`WindModel`], whose fields it derefs
/// to). `Wind::default()` is the model exactly: direction +X, strength 1, the seed's two
/// layers, no spatial wave, blowing everywhere.
///
/// With a [`region`](WindModel::region) it is a local wind centerd on its entity's
/// position (a fan, a blast, a rotor's downwash); without one its position is unused.
/// Several winds add as vectors. With no `Wind` at all, blades stand straight.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_grass_wind::{Wind, WindRegion};
///
/// let mut gust = Wind::default();
/// gust.direction = Vec3::Z;
/// gust.strength = 0.5;
/// gust.wave_speed = 6.0;
/// let fan = Wind::steady(0.8).with_region(WindRegion::sphere(3.0, 1.0));
/// assert!(fan.region.is_some());
/// ```
#[derive(Component, Reflect, Clone, Debug, Default, PartialEq, Deref, DerefMut)]
#[reflect(Component, Default, Debug, PartialEq)]
#[require(Transform)]
pub struct Wind(pub WindModel);

impl Wind {
    /// A wind of these settings.
    pub fn new(model: WindModel) -> Self {
        Self(model)
    }

    /// A steady wind of `mean` ∈ [−1, 1] with no gusts: a fan, a blast.
    pub fn steady(mean: f64) -> Self {
        Self(
            WindModel::default()
                .with_noise(grass_wind::WindNoise::none())
                .with_mean(mean),
        )
    }

    /// The same wind confined to `region` (around the entity's position).
    pub fn with_region(self, region: grass_wind::WindRegion) -> Self {
        Self(self.0.with_region(region))
    }

    /// The same wind blowing toward `direction` (horizontal).
    pub fn with_direction(self, direction: Vec3) -> Self {
        Self(self.0.with_direction(direction))
    }

    /// The same wind with strength `s` ∈ [0, 1].
    pub fn with_strength(self, strength: f64) -> Self {
        Self(self.0.with_strength(strength))
    }

    /// The same wind with spatial waves of speed `c` (world units per second).
    pub fn with_wave_speed(self, wave_speed: f64) -> Self {
        Self(self.0.with_wave_speed(wave_speed))
    }

    /// The same wind with the steady part `m` ∈ [−1, 1].
    pub fn with_mean(self, mean: f64) -> Self {
        Self(self.0.with_mean(mean))
    }

    /// The same wind with these gusts.
    pub fn with_noise(self, noise: grass_wind::WindNoise) -> Self {
        Self(self.0.with_noise(noise))
    }
}

impl From<WindModel> for Wind {
    fn from(model: WindModel) -> Self {
        Self(model)
    }
}
