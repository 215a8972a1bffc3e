//! What every module imports: the library's helpers, the oracle, and the helpers that
//! feed the oracle.

pub use grass_wind_oracle as oracle;
pub use grass_wind_oracle::*;
pub use grass_wind_tests::*;

use bevy::prelude::Vec3;

/// A point as the oracle takes it, in f64.
pub fn oracle_point(p: Vec3) -> V3 {
    [f64::from(p.x), f64::from(p.y), f64::from(p.z)]
}

/// An oracle point back in f32.
pub fn from_oracle(p: V3) -> Vec3 {
    Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

/// The influence curve `influence` in f64, for the oracle's joints.
pub fn influence_curve(influence: bevy_grass_wind::Influence) -> Box<dyn Fn(f64) -> f64> {
    use bevy_grass_wind::Influence;
    match influence {
        Influence::Linear => Box::new(|s| s),
        Influence::Power(p) => {
            let p = f64::from(p);
            Box::new(move |s: f64| s.powf(p))
        }
        Influence::PowerPlusLinear(p) => {
            let p = f64::from(p);
            Box::new(move |s: f64| s.powf(p) + s)
        }
    }
}
