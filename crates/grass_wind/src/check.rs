//! One check per range rule of the model, used by every entry point: the constructors
//! and `validate` methods, the settings read from files (feature `serde`), the plugin,
//! the panel and the command-line tool.
//!
//! Each check names the field as the API spells it (`height`, `influence.p`,
//! `region.radius`, …), so the same bad value gives the same message wherever it was
//! typed. A check returns the value when it passes.

use glam::Vec3;

use crate::error::ModelError;

/// The most segments a blade may have.
pub const MAX_SEGMENTS: u32 = 1024;

/// The smallest layer step Δt accepted, in seconds.
///
/// Below it `t / Δt` loses the fractional part that `u` is made of long before the
/// times a game reaches.
pub const MIN_STEP: f64 = 1e-4;

pub(crate) fn positive_finite(field: &str, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ModelError::new(field, value, "must be finite and > 0"))
    }
}

fn finite(field: &str, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ModelError::new(field, value, "must be finite"))
    }
}

fn in_range(field: &str, value: f64, lo: f64, hi: f64) -> Result<f64, ModelError> {
    if (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(ModelError::new(
            field,
            value,
            format!("must be in [{lo}, {hi}]"),
        ))
    }
}

/// A blade's height H: finite and > 0.
pub fn check_height(height: f32) -> Result<f32, ModelError> {
    positive_finite("height", f64::from(height)).map(|_| height)
}

/// A segment count N: 1 ≤ N ≤ [`MAX_SEGMENTS`].
pub fn check_segments(segments: u32) -> Result<u32, ModelError> {
    if (1..=MAX_SEGMENTS).contains(&segments) {
        Ok(segments)
    } else {
        Err(ModelError::new(
            "segments",
            segments,
            format!("must be in 1..={MAX_SEGMENTS}"),
        ))
    }
}

/// A blade's stiffness k: in (0, 1].
pub fn check_stiffness(stiffness: f32) -> Result<f32, ModelError> {
    if stiffness > 0.0 && stiffness <= 1.0 {
        Ok(stiffness)
    } else {
        Err(ModelError::new("stiffness", stiffness, "must be in (0, 1]"))
    }
}

/// The exponent p of a `Power` or `PowerPlusLinear` influence curve: finite and > 0.
pub fn check_exponent(p: f32) -> Result<f32, ModelError> {
    positive_finite("influence.p", f64::from(p)).map(|_| p)
}

/// A noise layer's weight: finite (any sign).
pub fn check_weight(weight: f64) -> Result<f64, ModelError> {
    finite("weight", weight)
}

/// A noise layer's step Δt: finite and ≥ [`MIN_STEP`] seconds.
pub fn check_step(step: f64) -> Result<f64, ModelError> {
    if step.is_finite() && step >= MIN_STEP {
        Ok(step)
    } else {
        Err(ModelError::new(
            "step",
            step,
            format!("must be finite and >= {MIN_STEP} s"),
        ))
    }
}

/// A wind's strength s: in [0, 1].
pub fn check_strength(strength: f64) -> Result<f64, ModelError> {
    in_range("strength", strength, 0.0, 1.0)
}

/// A wind's steady part m: in [−1, 1].
pub fn check_mean(mean: f64) -> Result<f64, ModelError> {
    in_range("mean", mean, -1.0, 1.0)
}

/// A wind's wave speed c: finite and ≥ 0 (0 turns waves off).
pub fn check_wave_speed(wave_speed: f64) -> Result<f64, ModelError> {
    if wave_speed.is_finite() && wave_speed >= 0.0 {
        Ok(wave_speed)
    } else {
        Err(ModelError::new(
            "wave_speed",
            wave_speed,
            "must be finite and >= 0",
        ))
    }
}

/// A wind's direction: finite, and (unless the wind is radial, which ignores it) with a
/// horizontal (X, Z) part that is not zero.
pub fn check_direction(direction: Vec3, radial: bool) -> Result<Vec3, ModelError> {
    if !direction.is_finite() {
        return Err(ModelError::new("direction", direction, "must be finite"));
    }
    let horizontal = Vec3::new(direction.x, 0.0, direction.z);
    if radial || horizontal.length_squared() > 1e-12 {
        Ok(direction)
    } else {
        Err(ModelError::new(
            "direction",
            direction,
            "must be finite with a non-zero horizontal (X, Z) part",
        ))
    }
}

/// A spherical region's radius: finite and > 0.
pub fn check_radius(radius: f32) -> Result<f32, ModelError> {
    positive_finite("region.radius", f64::from(radius)).map(|_| radius)
}

/// A box region's half extents: each finite and > 0.
pub fn check_half_size(half_size: Vec3) -> Result<Vec3, ModelError> {
    if half_size.is_finite() && half_size.min_element() > 0.0 {
        Ok(half_size)
    } else {
        Err(ModelError::new(
            "region.half_size",
            half_size,
            "must be finite and > 0",
        ))
    }
}

/// A region's falloff band: finite and ≥ 0 (0 a hard edge).
pub fn check_falloff(falloff: f32) -> Result<f32, ModelError> {
    if falloff.is_finite() && falloff >= 0.0 {
        Ok(falloff)
    } else {
        Err(ModelError::new(
            "region.falloff",
            falloff,
            "must be finite and >= 0",
        ))
    }
}

/// A wind's position (the center of its region): finite.
pub fn check_position(position: Vec3) -> Result<Vec3, ModelError> {
    if position.is_finite() {
        Ok(position)
    } else {
        Err(ModelError::new("position", position, "must be finite"))
    }
}

/// A time in seconds: finite.
pub fn check_time(time: f64) -> Result<f64, ModelError> {
    finite("time", time)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_check_names_its_field_and_limit() {
        let cases: [(Result<(), ModelError>, &str); 8] = [
            (check_height(0.0).map(drop), "height = 0 is invalid"),
            (check_segments(0).map(drop), "segments = 0 is invalid"),
            (check_stiffness(1.5).map(drop), "stiffness = 1.5 is invalid"),
            (
                check_exponent(-1.0).map(drop),
                "influence.p = -1 is invalid",
            ),
            (check_strength(2.0).map(drop), "strength = 2 is invalid"),
            (check_mean(f64::NAN).map(drop), "mean = NaN is invalid"),
            (check_radius(0.0).map(drop), "region.radius = 0 is invalid"),
            (check_step(0.0).map(drop), "step = 0 is invalid"),
        ];
        for (result, start) in cases {
            let message = result.expect_err(start).to_string();
            assert!(message.starts_with(start), "{message}");
        }
        assert!(check_direction(Vec3::Y, true).is_ok());
        assert!(check_direction(Vec3::Y, false).is_err());
        assert_eq!(check_height(0.5), Ok(0.5));
    }
}
