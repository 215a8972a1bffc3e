//! Range checks applied while settings are read (feature `serde`), so a file with a value
//! out of range fails to load at that value's line, naming it and its limit, instead of
//! loading settings the model cannot use. Each rule is the one in [`crate::check`].

use serde::{Deserialize, Deserializer, de::Error};

use crate::check;

fn checked<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
    d: D,
    f: impl FnOnce(T) -> Result<T, crate::error::ModelError>,
) -> Result<T, D::Error> {
    f(T::deserialize(d)?).map_err(D::Error::custom)
}

pub(crate) fn strength<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    checked(d, check::check_strength)
}

pub(crate) fn mean<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    checked(d, check::check_mean)
}

pub(crate) fn wave_speed<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    checked(d, check::check_wave_speed)
}

/// Finite only: whether it needs a horizontal part depends on the region, checked with
/// the whole wind.
pub(crate) fn direction<'de, D: Deserializer<'de>>(d: D) -> Result<glam::Vec3, D::Error> {
    checked(d, |v| check::check_direction(v, true))
}

pub(crate) fn radius<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    checked(d, check::check_radius)
}

pub(crate) fn half_size<'de, D: Deserializer<'de>>(d: D) -> Result<glam::Vec3, D::Error> {
    checked(d, check::check_half_size)
}

pub(crate) fn falloff<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    checked(d, check::check_falloff)
}

pub(crate) fn exponent<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    checked(d, check::check_exponent)
}
