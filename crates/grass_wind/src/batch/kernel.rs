//! The kernel every layout shares: a segment's step from its coefficient by polynomial,
//! the coefficients of a curve, and the bending-plane solve of many blades.

use core::f32::consts::FRAC_PI_2;

use crate::blade::Influence;

use super::simd::{dispatch, simd};

/// How many blades a [`PoseLanes`](super::PoseLanes) poses together.
pub const LANES: usize = 8;

/// How many segments [`PoseLanes::pose`](super::PoseLanes::pose) hands out at a time.
pub const BLOCK: usize = 16;

/// The most a segment's step (sin α·L, cos α·L) is off, per unit of segment length.
pub const SEGMENT_ERROR_BOUND: f32 = 1e-6;

/// sin θ and cos θ for θ ∈ [−π/4, π/4] (the half of a clamped angle), by polynomial.
#[inline(always)]
fn sin_cos_half(theta: f32) -> (f32, f32) {
    let x2 = theta * theta;
    // Horner forms of the Taylor series, to θ⁹ and θ⁸.
    let sin = theta
        * (1.0
            + x2 * (-1.0 / 6.0
                + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0 + x2 * (1.0 / 362_880.0)))));
    let cos = 1.0 + x2 * (-0.5 + x2 * (1.0 / 24.0 + x2 * (-1.0 / 720.0 + x2 * (1.0 / 40_320.0))));
    (sin, cos)
}

/// sin α and cos α for α ∈ [−π/2, π/2], from the half angle's polynomial; cos α ≥ 0.
#[inline(always)]
pub fn sin_cos_clamped(alpha: f32) -> (f32, f32) {
    let (s, c) = sin_cos_half(0.5 * alpha);
    (2.0 * s * c, (1.0 - 2.0 * s * s).max(0.0))
}

/// A segment's step (sin α, cos α) for its coefficient `c` (see
/// [`influence_coefficients`]) on a blade of k · b = `kb`: α = c · kb clamped to
/// [−π/2, π/2]. The one place every layout computes it, so they agree to the bit.
#[inline(always)]
pub fn segment_step(c: f32, kb: f32) -> (f32, f32) {
    sin_cos_clamped((c * kb).clamp(-FRAC_PI_2, FRAC_PI_2))
}

/// `(π/2) · Influence(i/N)` for i = 1 … N: the part of every angle that depends only on
/// the curve and N, computed once (in `f64`, then rounded).
pub fn influence_coefficients(influence: Influence, segments: u32) -> Vec<f32> {
    (1..=segments)
        .map(|i| {
            let s = f64::from(i) / f64::from(segments);
            (core::f64::consts::FRAC_PI_2 * influence.eval(s)) as f32
        })
        .collect()
}

/// The joints of many blades of the same N and curve, blades in lanes.
///
/// - `coefficients`: [`influence_coefficients`] for the curve and N (its length is N);
/// - `bends[b]`: blade b's k · b (stiffness times bend);
/// - `lengths[b]`: blade b's segment length L;
/// - `xs`, `ys`: N · blades values each, joint i (1 … N) of blade b at
///   `(i − 1) · blades + b`, in the bending plane (joint 0 is the root, (0, 0)).
///
/// # Panics
/// If the slices' lengths do not fit together as above.
///
/// ```
/// use grass_wind::batch::{influence_coefficients, solve_lanes};
/// use grass_wind::{BladeShape, Influence};
/// let c = influence_coefficients(Influence::Linear, 4);
/// let (bends, lengths) = ([0.5, -0.25], [0.25, 0.5]);
/// let (mut xs, mut ys) = (vec![0.0; 8], vec![0.0; 8]);
/// solve_lanes(&c, &bends, &lengths, &mut xs, &mut ys);
/// let want = BladeShape::new(1.0, 4)?.reference_joints(0.5);
/// assert!((xs[3 * 2] - want[4].x as f32).abs() < 1e-6); // tip of blade 0
/// # Ok::<(), grass_wind::ModelError>(())
/// ```
pub fn solve_lanes(
    coefficients: &[f32],
    bends: &[f32],
    lengths: &[f32],
    xs: &mut [f32],
    ys: &mut [f32],
) {
    let blades = bends.len();
    assert_eq!(lengths.len(), blades, "one length per blade");
    assert_eq!(xs.len(), coefficients.len() * blades, "N · blades x values");
    assert_eq!(ys.len(), xs.len(), "as many y values as x values");
    if blades == 0 {
        return;
    }
    dispatch!(
        simd(),
        solve_lanes_kernel(coefficients, bends, lengths, xs, ys)
    );
}

#[inline(always)]
fn solve_lanes_kernel(
    coefficients: &[f32],
    bends: &[f32],
    lengths: &[f32],
    xs: &mut [f32],
    ys: &mut [f32],
) {
    let blades = bends.len();
    // Row 0 starts at the root; row i from row i − 1. Zipped slices of equal length let
    // the compiler drop bounds checks and run the lanes in SIMD registers.
    let row = |c: f32, prev: Option<(&[f32], &[f32])>, xs: &mut [f32], ys: &mut [f32]| {
        let lanes = xs
            .iter_mut()
            .zip(ys.iter_mut())
            .zip(bends.iter().zip(lengths));
        match prev {
            None => {
                for ((x, y), (&kb, &l)) in lanes {
                    let (sin, cos) = segment_step(c, kb);
                    *x = sin * l;
                    *y = cos * l;
                }
            }
            Some((px, py)) => {
                for (((x, y), (&kb, &l)), (&x0, &y0)) in lanes.zip(px.iter().zip(py)) {
                    let (sin, cos) = segment_step(c, kb);
                    *x = x0 + sin * l;
                    *y = y0 + cos * l;
                }
            }
        }
    };
    for (i, &c) in coefficients.iter().enumerate() {
        let (done_x, rest_x) = xs.split_at_mut(i * blades);
        let (done_y, rest_y) = ys.split_at_mut(i * blades);
        let prev = (i > 0).then(|| (&done_x[(i - 1) * blades..], &done_y[(i - 1) * blades..]));
        row(c, prev, &mut rest_x[..blades], &mut rest_y[..blades]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polynomial_is_within_the_bound_over_the_whole_range() {
        let steps = 200_000;
        let mut worst = 0.0f64;
        for k in 0..=steps {
            let alpha = -FRAC_PI_2 + core::f32::consts::PI * k as f32 / steps as f32;
            let (s, c) = sin_cos_clamped(alpha);
            let exact = f64::from(alpha).sin_cos();
            worst = worst
                .max((f64::from(s) - exact.0).abs())
                .max((f64::from(c) - exact.1).abs());
            assert!(c >= 0.0);
        }
        assert!(worst <= f64::from(SEGMENT_ERROR_BOUND), "worst {worst}");
    }

    #[test]
    fn the_half_angle_is_the_angle() {
        for k in 0..=1000 {
            let theta =
                -core::f32::consts::FRAC_PI_4 + core::f32::consts::FRAC_PI_2 * k as f32 / 1000.0;
            let (s, c) = sin_cos_half(theta);
            // A unit vector, at the angle θ: sine and cosine each within 1e-7 of f64's,
            // so the angle they make is θ.
            assert!((s * s + c * c - 1.0).abs() < 1e-6);
            let (es, ec) = f64::from(theta).sin_cos();
            assert!((f64::from(s) - es).abs() < 1e-7, "sin {theta}: {s} vs {es}");
            assert!((f64::from(c) - ec).abs() < 1e-7, "cos {theta}: {c} vs {ec}");
            let angle = f64::from(s).atan2(f64::from(c));
            assert!((angle - f64::from(theta)).abs() < 2e-7, "{theta}: {angle}");
        }
    }
}
