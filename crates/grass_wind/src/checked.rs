//! Range checks applied while settings are read (feature `serde`), so a file with a value
//! out of range fails to load at that value, naming it and its limit, instead of loading
//! settings the model cannot use.

use serde::{Deserialize, Deserializer, de::Error};

use crate::error::{finite, in_range, positive_finite};

fn check<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
    d: D,
    f: impl FnOnce(T) -> Result<T, crate::ModelError>,
) -> Result<T, D::Error> {
    f(T::deserialize(d)?).map_err(D::Error::custom)
}

pub(crate) fn strength<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    check(d, |v| in_range("strength", v, 0.0, 1.0))
}

pub(crate) fn mean<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    check(d, |v| in_range("mean", v, -1.0, 1.0))
}

pub(crate) fn wave_speed<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    check(d, |v: f64| {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(crate::ModelError::new(
                "wave_speed",
                v,
                "must be finite and >= 0",
            ))
        }
    })
}

pub(crate) fn direction<'de, D: Deserializer<'de>>(d: D) -> Result<glam::Vec3, D::Error> {
    check(d, |v: glam::Vec3| {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(crate::ModelError::new("direction", v, "must be finite"))
        }
    })
}

pub(crate) fn radius<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    check(d, |v: f32| {
        positive_finite("radius", f64::from(v)).map(|_| v)
    })
}

pub(crate) fn half_extents<'de, D: Deserializer<'de>>(d: D) -> Result<glam::Vec3, D::Error> {
    check(d, |v: glam::Vec3| {
        if v.is_finite() && v.min_element() > 0.0 {
            Ok(v)
        } else {
            Err(crate::ModelError::new(
                "half_extents",
                v,
                "must be finite and > 0",
            ))
        }
    })
}

pub(crate) fn falloff<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    check(d, |v: f32| {
        finite("falloff", f64::from(v))?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(crate::ModelError::new("falloff", v, "must be >= 0"))
        }
    })
}

pub(crate) fn exponent<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    check(d, |v: f32| positive_finite("p", f64::from(v)).map(|_| v))
}
