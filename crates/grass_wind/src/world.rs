//! Winds in a 3-D world: direction, strength, mean, spatial waves and local regions.
//!
//! The ground plane is X–Z and up is +Y, as in Bevy. A wind's value at a point is a
//! horizontal vector `d · s · clamp(m + ω(t'), −1, 1) · falloff`, with `t' = t − (r·d)/c`
//! when the wind has a wave speed `c > 0`. Several winds add as vectors; the sum's length
//! is clamped to 1 ([`combine`]).

#[cfg(feature = "bevy_reflect")]
use bevy_reflect::std_traits::ReflectDefault;
use glam::{DVec3, Vec3};

use crate::check::{
    check_direction, check_falloff, check_half_size, check_position, check_radius, check_wave_speed,
};
use crate::error::ModelError;
use crate::wind::{WindNoise, WindTable, validate_mean_strength, wind_value};

/// The shape of a local wind's region, centerd on the wind's position.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "bevy_reflect", derive(bevy_reflect::Reflect))]
#[cfg_attr(feature = "bevy_reflect", reflect(Debug, PartialEq))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum RegionShape {
    /// A ball of this radius.
    Sphere {
        /// Radius, > 0.
        #[cfg_attr(feature = "serde", serde(deserialize_with = "crate::checked::radius"))]
        radius: f32,
    },
    /// An axis-aligned box of these half extents.
    Box {
        /// Half the size along each axis, each > 0.
        #[cfg_attr(
            feature = "serde",
            serde(deserialize_with = "crate::checked::half_size")
        )]
        half_size: Vec3,
    },
}

/// Where a local wind blows: a shape around the wind's position and a falloff.
///
/// The wind is at full strength deeper than `falloff` inside the shape and fades
/// linearly to 0 at its surface; `falloff = 0` gives a hard edge.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "bevy_reflect", derive(bevy_reflect::Reflect))]
#[cfg_attr(feature = "bevy_reflect", reflect(Debug, PartialEq))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct WindRegion {
    /// The region's shape.
    pub shape: RegionShape,
    /// The width of the band, inside the surface, over which the wind fades to 0 (≥ 0).
    #[cfg_attr(
        feature = "serde",
        serde(default, deserialize_with = "crate::checked::falloff")
    )]
    pub falloff: f32,
    /// Blow away from the center (a blast, a rotor's downwash, a walker parting the
    /// grass) instead of along the wind's direction.
    #[cfg_attr(feature = "serde", serde(default))]
    pub radial: bool,
}

impl WindRegion {
    /// A ball of `radius` with a falloff band of `falloff`.
    pub fn sphere(radius: f32, falloff: f32) -> Self {
        Self {
            shape: RegionShape::Sphere { radius },
            falloff,
            radial: false,
        }
    }

    /// A box `size` wide (X), high (Y) and deep (Z), with a falloff band of `falloff`
    /// (its [`RegionShape::Box`] keeps half of `size`).
    pub fn cuboid(size: Vec3, falloff: f32) -> Self {
        Self {
            shape: RegionShape::Box {
                half_size: size / 2.0,
            },
            falloff,
            radial: false,
        }
    }

    /// The same region, blowing away from its center where `radial`
    /// ([`radial`](Self::radial)).
    pub fn with_radial(mut self, radial: bool) -> Self {
        self.radial = radial;
        self
    }

    /// The wind's weight at `offset` from the center: 1 well inside, 0 outside.
    pub fn weight(&self, offset: Vec3) -> f32 {
        let depth = match self.shape {
            RegionShape::Sphere { radius } => radius - offset.length(),
            RegionShape::Box { half_size } => (half_size - offset.abs()).min_element(),
        };
        if depth < 0.0 {
            0.0
        } else if self.falloff > 0.0 {
            (depth / self.falloff).min(1.0)
        } else {
            1.0
        }
    }

    /// Checks sizes (> 0, finite) and falloff (≥ 0, finite).
    pub fn validate(&self) -> Result<(), ModelError> {
        match self.shape {
            RegionShape::Sphere { radius } => check_radius(radius).map(drop)?,
            RegionShape::Box { half_size } => check_half_size(half_size).map(drop)?,
        }
        check_falloff(self.falloff)?;
        Ok(())
    }
}

/// One wind: the model's ω(t) placed in the world.
///
/// The default is the model exactly: direction +X, strength 1, mean 0, the seed's two
/// layers, no spatial wave, no region (it blows everywhere).
///
/// ```
/// use glam::Vec3;
/// use grass_wind::WindModel;
/// let wind = WindModel::default();
/// let v = wind.vector_at(Vec3::ZERO, Vec3::new(3.0, 0.0, 1.0), 1.25);
/// assert!((f64::from(v.x) - wind.noise.omega(1.25)).abs() < 1e-7);
/// assert_eq!((v.y, v.z), (0.0, 0.0));
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "bevy_reflect", derive(bevy_reflect::Reflect))]
#[cfg_attr(feature = "bevy_reflect", reflect(Debug, PartialEq, Default))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct WindModel {
    /// The direction the wind blows toward, in the ground plane: its Y is ignored and the
    /// rest normalised. Must not be zero (unless the region is radial).
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::checked::direction")
    )]
    pub direction: Vec3,
    /// s ∈ [0, 1], which scales the wind's value.
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::checked::strength")
    )]
    pub strength: f64,
    /// The steady part m ∈ [−1, 1] added to ω before the clamp; 0 is the seed.
    #[cfg_attr(feature = "serde", serde(deserialize_with = "crate::checked::mean"))]
    pub mean: f64,
    /// The gusts: ω(t) as layers of noise.
    pub noise: WindNoise,
    /// c ≥ 0 (world units per second): with c > 0 a blade at ground position r feels
    /// ω(t − (r·d)/c), so gusts travel across the field. 0 turns waves off.
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::checked::wave_speed")
    )]
    pub wave_speed: f64,
    /// A local wind's region; `None` for a global wind that blows everywhere.
    pub region: Option<WindRegion>,
}

impl Default for WindModel {
    fn default() -> Self {
        Self {
            direction: Vec3::X,
            strength: 1.0,
            mean: 0.0,
            noise: WindNoise::default(),
            wave_speed: 0.0,
            region: None,
        }
    }
}

/// A wind's parameters resolved for one tick: what every blade's query needs, with the
/// checks and normalisation done once. It holds no layers: ω comes from the wind's
/// [`WindNoise`] or a [`WindTable`] of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResolvedWind {
    /// The wind's position (the center of its region).
    pub origin: Vec3,
    /// The unit horizontal direction (zero for a radial wind).
    pub direction: Vec3,
    /// The same direction normalized in `f64`, which felt times use: far from the world
    /// origin (r·d)/c needs more digits than an `f32` direction keeps (at 16 km, 1e-9 of
    /// the distance is 1.6e-5 m).
    pub direction_f64: DVec3,
    /// The strength s.
    pub strength: f64,
    /// The steady part m.
    pub mean: f64,
    /// The wave speed c.
    pub wave_speed: f64,
    /// The region, for a local wind.
    pub region: Option<WindRegion>,
}

impl WindModel {
    /// The same wind blowing toward `direction` (horizontal).
    pub fn with_direction(mut self, direction: Vec3) -> Self {
        self.direction = direction;
        self
    }

    /// The same wind with strength `s`.
    pub fn with_strength(mut self, strength: f64) -> Self {
        self.strength = strength;
        self
    }

    /// The same wind with a steady part `m`.
    pub fn with_mean(mut self, mean: f64) -> Self {
        self.mean = mean;
        self
    }

    /// The same wind with these layers of noise.
    pub fn with_noise(mut self, noise: WindNoise) -> Self {
        self.noise = noise;
        self
    }

    /// The same wind with spatial waves of speed `c`.
    pub fn with_wave_speed(mut self, wave_speed: f64) -> Self {
        self.wave_speed = wave_speed;
        self
    }

    /// The same wind confined to `region`.
    pub fn with_region(mut self, region: WindRegion) -> Self {
        self.region = Some(region);
        self
    }

    /// Whether this wind blows away from its center.
    pub fn is_radial(&self) -> bool {
        self.region.is_some_and(|r| r.radial)
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ModelError> {
        validate_mean_strength(self.mean, self.strength)?;
        self.noise.validate()?;
        check_wave_speed(self.wave_speed)?;
        if let Some(region) = &self.region {
            region.validate()?;
        }
        if !self.is_radial() {
            // A radial wind blows away from its center: its direction is unused.
            check_direction(self.direction, false)?;
        }
        Ok(())
    }

    /// The wind, checked, at `origin`, ready for many queries.
    pub fn resolve(&self, origin: Vec3) -> Result<ResolvedWind, ModelError> {
        self.validate()?;
        check_position(origin)?;
        let (direction, direction_f64) = if self.is_radial() {
            (Vec3::ZERO, DVec3::ZERO)
        } else {
            (
                horizontal(self.direction).normalize(),
                horizontal(self.direction).as_dvec3().normalize(),
            )
        };
        Ok(ResolvedWind {
            origin,
            direction,
            direction_f64,
            strength: self.strength,
            mean: self.mean,
            wave_speed: self.wave_speed,
            region: self.region,
        })
    }

    /// The horizontal wind vector at `position` at time `t`, for a wind placed at
    /// `origin` (which matters only for a region). Zero if the wind is invalid.
    pub fn vector_at(&self, origin: Vec3, position: Vec3, t: f64) -> Vec3 {
        match self.resolve(origin) {
            Ok(wind) => wind.vector(position, t, |t| self.noise.omega(t)),
            Err(_) => Vec3::ZERO,
        }
    }
}

impl ResolvedWind {
    /// Whether this wind blows away from its center.
    pub fn is_radial(&self) -> bool {
        self.region.is_some_and(|r| r.radial)
    }

    /// The time a point at `position` feels: t − (r·d)/c with waves, t without.
    /// A radial wind's waves run outward from its center.
    #[inline]
    pub fn felt_time(&self, position: Vec3, t: f64) -> f64 {
        let c = self.wave_speed;
        if c <= 0.0 {
            t
        } else if self.is_radial() {
            t - f64::from(horizontal(position - self.origin).length()) / c
        } else {
            t - position.as_dvec3().dot(self.direction_f64) / c
        }
    }

    /// The horizontal wind vector at `position` and time `t`, with ω given by `omega`
    /// (the wind's own [`WindNoise::omega`], or a [`WindTable`] of it).
    #[inline]
    pub fn vector(&self, position: Vec3, t: f64, omega: impl Fn(f64) -> f64) -> Vec3 {
        let (direction, weight) = match &self.region {
            None => (self.direction, 1.0),
            Some(region) => {
                let offset = position - self.origin;
                let weight = region.weight(offset);
                if weight == 0.0 {
                    return Vec3::ZERO;
                }
                let direction = if region.radial {
                    horizontal(offset).normalize_or_zero()
                } else {
                    self.direction
                };
                (direction, weight)
            }
        };
        let value = wind_value(omega(self.felt_time(position, t)), self.mean, self.strength);
        direction * (value as f32 * weight)
    }

    /// [`vector`](Self::vector) with ω read from a table of this wind.
    #[inline]
    pub fn vector_with_table(&self, position: Vec3, t: f64, table: &WindTable) -> Vec3 {
        self.vector(position, t, |t| table.omega(t))
    }

    /// The range of felt times over points whose ground positions lie within
    /// `[min, max]` (a box), so a [`WindTable`] can cover a whole field.
    pub fn felt_time_range(&self, min: Vec3, max: Vec3, t: f64) -> (f64, f64) {
        let corners = [
            Vec3::new(min.x, 0.0, min.z),
            Vec3::new(min.x, 0.0, max.z),
            Vec3::new(max.x, 0.0, min.z),
            Vec3::new(max.x, 0.0, max.z),
        ];
        if self.is_radial() && self.wave_speed > 0.0 {
            let far = corners
                .iter()
                .map(|c| horizontal(*c - self.origin).length())
                .fold(0.0f32, f32::max);
            return (t - f64::from(far) / self.wave_speed, t);
        }
        corners
            .iter()
            .map(|c| self.felt_time(*c, t))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            })
    }
}

/// The winds of one tick, each resolved and with its table: what a blade needs to find
/// the wind it feels. Reused from tick to tick, so rebuilding it allocates nothing once
/// it has grown to the number of winds.
///
/// ```
/// use glam::Vec3;
/// use grass_wind::{WindModel, WindSet};
/// let mut winds = WindSet::default();
/// winds.clear();
/// winds.push(&WindModel::default(), Vec3::ZERO, (0.0, 2.0))?;
/// let v = winds.vector_at(Vec3::new(4.0, 0.0, 4.0), 1.25);
/// assert!((f64::from(v.x) - 0.144884739272).abs() < 1e-7);
/// # Ok::<(), grass_wind::ModelError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct WindSet {
    winds: Vec<(ResolvedWind, WindTable)>,
    len: usize,
}

impl WindSet {
    /// Empties the set, keeping its allocations.
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Adds `model` placed at `origin`, its table covering felt times in `times`.
    /// A wind that does not validate is not added and its error returned.
    pub fn push(
        &mut self,
        model: &WindModel,
        origin: Vec3,
        times: (f64, f64),
    ) -> Result<(), ModelError> {
        let resolved = model.resolve(origin)?;
        if self.len == self.winds.len() {
            self.winds.push((resolved, WindTable::default()));
        }
        let (slot, table) = &mut self.winds[self.len];
        *slot = resolved;
        table.rebuild(&model.noise, times.0, times.1);
        self.len += 1;
        Ok(())
    }

    /// The winds in the set.
    pub fn iter(&self) -> impl Iterator<Item = &(ResolvedWind, WindTable)> {
        self.winds[..self.len].iter()
    }

    /// The number of winds in the set.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the set holds no wind.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Whether every wind blows the same everywhere (no region, no spatial wave), so one
    /// [`vector_at`](Self::vector_at) serves every blade.
    pub fn is_uniform(&self) -> bool {
        self.iter()
            .all(|(w, _)| w.region.is_none() && w.wave_speed <= 0.0)
    }

    /// Whether the winds change with time (some wind has layers and a strength above 0);
    /// when not, poses need no update while nothing else changes.
    pub fn depends_on_time(&self) -> bool {
        self.iter()
            .any(|(w, table)| w.strength > 0.0 && table.layer_count() > 0)
    }

    /// The bend a blade at `position` feels at time `t`: every wind's vector added, the
    /// sum's length clamped to 1 ([`combine`]).
    #[inline]
    pub fn vector_at(&self, position: Vec3, t: f64) -> Vec3 {
        combine(
            self.iter()
                .map(|(wind, table)| wind.vector_with_table(position, t, table)),
        )
    }
}

/// The ground-plane part of a vector (Y set to 0).
#[inline]
pub fn horizontal(v: Vec3) -> Vec3 {
    Vec3::new(v.x, 0.0, v.z)
}

/// The bend a blade feels from several winds: their horizontal vectors added, the sum's
/// length clamped to 1.
///
/// ```
/// use glam::Vec3;
/// let sum = grass_wind::combine([Vec3::X * 0.8, Vec3::Z * 0.6, Vec3::X * 0.8]);
/// assert!((sum.length() - 1.0).abs() < 1e-6);
/// ```
pub fn combine(vectors: impl IntoIterator<Item = Vec3>) -> Vec3 {
    vectors
        .into_iter()
        .fold(Vec3::ZERO, |a, b| a + b)
        .clamp_length_max(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_the_seed_along_x() {
        let wind = WindModel::default();
        for t in [0.0, 0.4, 1.25, 3.7, -2.3] {
            let v = wind.vector_at(Vec3::ZERO, Vec3::new(5.0, 0.0, -7.0), t);
            assert!((f64::from(v.x) - wind.noise.omega(t)).abs() < 1e-7);
            assert_eq!(v.z, 0.0);
        }
    }

    #[test]
    fn waves_delay_by_distance_over_speed() {
        let wind = WindModel::default().with_wave_speed(4.0);
        let r = Vec3::new(2.0, 0.0, 9.0);
        let v = wind.vector_at(Vec3::ZERO, r, 3.0);
        assert!((f64::from(v.x) - wind.noise.omega(3.0 - 0.5)).abs() < 1e-7);
    }

    #[test]
    fn sphere_falloff_is_linear_in_the_band() {
        let region = WindRegion::sphere(10.0, 4.0);
        assert_eq!(region.weight(Vec3::ZERO), 1.0);
        assert_eq!(region.weight(Vec3::X * 8.0), 0.5);
        assert_eq!(region.weight(Vec3::X * 10.5), 0.0);
        let hard = WindRegion::cuboid(Vec3::splat(2.0), 0.0);
        assert_eq!(hard.weight(Vec3::new(0.9, 0.9, -0.9)), 1.0);
        assert_eq!(hard.weight(Vec3::new(1.1, 0.0, 0.0)), 0.0);
    }

    #[test]
    fn radial_wind_blows_outward() {
        let wind = WindModel::default()
            .with_noise(WindNoise::none())
            .with_mean(1.0)
            .with_region(WindRegion::sphere(5.0, 0.0).with_radial(true));
        let v = wind.vector_at(Vec3::new(1.0, 0.0, 1.0), Vec3::new(1.0, 0.0, 3.0), 0.0);
        assert!((v - Vec3::Z).length() < 1e-6, "{v}");
    }

    #[test]
    fn zero_direction_is_invalid() {
        let wind = WindModel::default().with_direction(Vec3::Y);
        assert_eq!(wind.validate().unwrap_err().field, "direction");
        assert_eq!(wind.vector_at(Vec3::ZERO, Vec3::ZERO, 1.0), Vec3::ZERO);
    }
}
