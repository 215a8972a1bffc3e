//! The fast solver: `f32`, a short polynomial for sine and cosine, and the work that
//! does not depend on the blade done once.
//!
//! Angles are clamped to [−π/2, π/2], so the half angle θ = α/2 lies in [−π/4, π/4]
//! and needs no range reduction: [`sin_cos_half`] evaluates Taylor polynomials of
//! degree 9 (sine) and 8 (cosine) there, whose truncation error is below 2·10⁻⁹, and
//! sin α = 2·sin θ·cos θ, cos α = 1 − 2·sin²θ follow from them. The rotation of a
//! segment needs the half angle itself, so one polynomial serves both.
//!
//! **Error bound**: each segment's step (sin α·L, cos α·L) is within
//! [`SEGMENT_ERROR_BOUND`]` · L` of the exact one (f32 rounding included; measured
//! against `f64` over the whole range by this module's tests), and a joint's error is at
//! most the sum of its segments' errors. The reference solver in [`crate::blade`] is the
//! oracle these tests hold the fast one to.
//!
//! Three layouts share the kernel:
//! - [`PoseLanes`]: up to [`LANES`] blades of the same curve and N in the world, posed
//!   together (structure of arrays: the bending planes, then the same segment of every
//!   lane at once). This is what the plugin runs, [`LANES`] entities at a time;
//! - [`solve_lanes`]: the same in the bending plane, for arrays a game keeps itself;
//! - [`FastBlade::world_pose_with`]: one blade at a time (for a blade with no
//!   neighbours of its curve and N); it gives the same bits as a lane of [`PoseLanes`].
//!
//! # SIMD
//! The lane loops are plain `f32` arithmetic that the compiler vectorises. On x86-64
//! the kernels are also built for AVX2 (and AVX-512) and picked at run time ([`simd`]),
//! so an ordinary `cargo build --release` uses AVX2 where the CPU has it, with no build
//! flag. Every variant does the same operations in the same order (no fused
//! multiply-add), so they give the same bits.

use core::f32::consts::FRAC_PI_2;

use glam::{Vec2, Vec3};

use crate::blade::{BladeShape, Influence};
use crate::pose::BendPlane;

/// How many blades a [`PoseLanes`] poses together.
pub const LANES: usize = 8;

/// How many segments [`PoseLanes::pose`] hands out at a time.
pub const BLOCK: usize = 16;

/// The SIMD instruction set the kernels run with on this CPU.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Simd {
    /// What the build targets (SSE2 on x86-64, NEON on aarch64).
    Baseline,
    /// x86-64 AVX2: eight lanes a register.
    Avx2,
    /// x86-64 AVX-512F.
    Avx512,
}

impl Simd {
    /// Whether this CPU has the instruction set.
    pub fn is_available(self) -> bool {
        match self {
            Simd::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }
}

/// The instruction set the kernels use here, detected once: AVX2 where the CPU has it.
///
/// [`LANES`] `f32` lanes fill one 256-bit register, so AVX-512 has nothing more to
/// offer them (the `model` bench measures it a few per cent slower than AVX2); it stays
/// selectable through [`PoseLanes::pose_with_simd`] for that comparison.
pub fn simd() -> Simd {
    use std::sync::OnceLock;
    static DETECTED: OnceLock<Simd> = OnceLock::new();
    *DETECTED.get_or_init(|| {
        if Simd::Avx2.is_available() {
            Simd::Avx2
        } else {
            Simd::Baseline
        }
    })
}

/// Runs `$body` (an expression of the kernel, inlined) built for the detected
/// instruction set.
macro_rules! dispatch {
    ($simd:expr, $body:expr) => {{
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2")]
            fn avx2<R>(f: impl FnOnce() -> R) -> R {
                f()
            }
            #[target_feature(enable = "avx512f")]
            fn avx512<R>(f: impl FnOnce() -> R) -> R {
                f()
            }
            match $simd {
                // SAFETY: the callers pass only what `simd()` found on this CPU or what
                // `Simd::is_available` confirmed.
                #[allow(unsafe_code)]
                Simd::Avx512 => unsafe { avx512(|| $body) },
                #[allow(unsafe_code)]
                Simd::Avx2 => unsafe { avx2(|| $body) },
                Simd::Baseline => $body,
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = $simd;
            $body
        }
    }};
}

/// The most a segment's step (sin α·L, cos α·L) is off, per unit of segment length.
pub const SEGMENT_ERROR_BOUND: f32 = 1e-6;

/// sin θ and cos θ for θ ∈ [−π/4, π/4] (the half of a clamped angle), by polynomial.
#[inline(always)]
pub fn sin_cos_half(theta: f32) -> (f32, f32) {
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

/// A blade ready for the fast solver: its shape's per-blade constants, computed once
/// when the blade changes.
#[derive(Debug, Clone, PartialEq)]
pub struct FastBlade {
    /// `(π/2) · Influence(i/N)`, i = 1 … N (shared by blades of the same curve and N).
    pub coefficients: std::sync::Arc<[f32]>,
    /// L.
    pub length: f32,
    /// k.
    pub stiffness: f32,
}

impl FastBlade {
    /// The constants of `shape`, with its coefficients computed here.
    pub fn new(shape: &BladeShape) -> Self {
        Self::with_coefficients(
            shape,
            influence_coefficients(shape.influence(), shape.segments()).into(),
        )
    }

    /// The constants of `shape`, with coefficients already computed for its curve and N
    /// (see [`influence_coefficients`]).
    pub fn with_coefficients(shape: &BladeShape, coefficients: std::sync::Arc<[f32]>) -> Self {
        debug_assert_eq!(coefficients.len(), shape.segments() as usize);
        Self {
            coefficients,
            length: shape.segment_length(),
            stiffness: shape.stiffness(),
        }
    }

    /// N.
    pub fn segments(&self) -> usize {
        self.coefficients.len()
    }

    /// The world pose, as [`BladeShape::reference_world_pose_with`] gives it but by the
    /// fast solver: `emit(i, end, step)` for each segment i (0 at the root), with its end
    /// joint and its step `(sin α, cos α)`.
    #[inline]
    pub fn world_pose_with(
        &self,
        root: Vec3,
        plane: &BendPlane,
        mut emit: impl FnMut(usize, Vec3, Vec2),
    ) {
        const LANES: usize = 8;
        let kb = self.stiffness * plane.bend as f32;
        let across = plane.across * self.length;
        let up = plane.up * self.length;
        // Summed from the root, then placed: f32 rounding then grows with the blade's
        // size, not with its distance from the origin.
        let mut local = Vec3::ZERO;
        for (chunk_index, chunk) in self.coefficients.chunks(LANES).enumerate() {
            // The angles' sines and cosines, a chunk of segments at a time (lanes).
            let mut sin = [0.0f32; LANES];
            let mut cos = [0.0f32; LANES];
            for k in 0..chunk.len() {
                (sin[k], cos[k]) = segment_step(chunk[k], kb);
            }
            for k in 0..chunk.len() {
                local += across * sin[k] + up * cos[k];
                emit(
                    chunk_index * LANES + k,
                    root + local,
                    Vec2::new(sin[k], cos[k]),
                );
            }
        }
    }
}

/// One segment of every lane of a [`PoseLanes`]: its end joint (world space) and its
/// step `(sin α, cos α)`, lane by lane.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SegmentLanes {
    /// The end joints' x, y and z.
    pub end: [[f32; LANES]; 3],
    /// sin α.
    pub sin: [f32; LANES],
    /// cos α.
    pub cos: [f32; LANES],
}

impl SegmentLanes {
    /// Lane `lane`'s end joint.
    #[inline(always)]
    pub fn end(&self, lane: usize) -> Vec3 {
        Vec3::new(self.end[0][lane], self.end[1][lane], self.end[2][lane])
    }

    /// Lane `lane`'s step `(sin α, cos α)`.
    #[inline(always)]
    pub fn step(&self, lane: usize) -> Vec2 {
        Vec2::new(self.sin[lane], self.cos[lane])
    }
}

/// One lane's inputs.
#[derive(Debug, Clone, Copy, Default)]
struct LaneBlade {
    root: Vec3,
    up: Vec3,
    x_axis: Vec3,
    wind: Vec3,
    length: f32,
    stiffness: f32,
}

/// Up to [`LANES`] blades of the same curve and N, gathered to be posed together in the
/// world: each lane is a blade's root, axes, wind and constants, as
/// [`FastBlade::world_pose_with`] takes them for one.
///
/// ```
/// use glam::{Quat, Vec3};
/// use grass_wind::batch::{FastBlade, PoseLanes};
/// use grass_wind::{BendPlane, BladeShape};
///
/// let short = FastBlade::new(&BladeShape::new(0.5, 4)?);
/// let tall = FastBlade::new(&BladeShape::new(2.0, 4)?);
/// let (up, x_axis) = BendPlane::axes(Quat::IDENTITY);
/// let mut lanes = PoseLanes::new();
/// lanes.push(&short, Vec3::ZERO, up, x_axis, Vec3::X * 0.5);
/// lanes.push(&tall, Vec3::new(3.0, 0.0, 0.0), up, x_axis, Vec3::Z * 0.5);
/// let mut tips = [Vec3::ZERO; 2];
/// lanes.pose(&short.coefficients, |first, block| {
///     assert_eq!((first, block.len()), (0, 4));
///     tips = [block[3].end(0), block[3].end(1)];
/// });
/// assert!(tips[0].x > 0.0 && tips[1].z > 0.0);
/// # Ok::<(), grass_wind::ModelError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct PoseLanes {
    count: usize,
    /// Each lane's inputs, a record a lane: `push` writes them whole and the kernel
    /// reads them a number at a time into its registers (a wide load of narrow
    /// stores just made would wait for them).
    blades: [LaneBlade; LANES],
    /// Where [`pose`](Self::pose) writes a block, kept so it is not cleared each time.
    block: [SegmentLanes; BLOCK],
}

impl PoseLanes {
    /// No lanes yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// The lanes filled.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether no lane is filled.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Whether every lane is filled.
    pub fn is_full(&self) -> bool {
        self.count == LANES
    }

    /// Empties every lane (lanes past [`len`](Self::len) keep old values, which
    /// [`pose`](Self::pose) computes but nobody reads).
    pub fn clear(&mut self) {
        self.count = 0;
    }

    /// Adds a blade at `root` with unit axes `up` and `x_axis` (see [`BendPlane::axes`])
    /// under the wind vector `wind`, and returns its lane; `None` when every lane is
    /// filled. The blade must have the curve and N of the coefficients
    /// [`pose`](Self::pose) is given.
    pub fn push(
        &mut self,
        blade: &FastBlade,
        root: Vec3,
        up: Vec3,
        x_axis: Vec3,
        wind: Vec3,
    ) -> Option<usize> {
        let lane = self.count;
        if lane == LANES {
            return None;
        }
        // Field by field: a record built on the stack and copied whole would be read
        // back wider than it was written.
        let l = &mut self.blades[lane];
        l.root = root;
        l.up = up;
        l.x_axis = x_axis;
        l.wind = wind;
        l.length = blade.length;
        l.stiffness = blade.stiffness;
        self.count += 1;
        Some(lane)
    }

    /// Poses every lane: `emit(first, block)` for each block of up to [`BLOCK`]
    /// segments, `block[k]` being segment `first + k` (0 at the root) of every lane
    /// (lanes past [`len`](Self::len) hold nothing of use).
    ///
    /// `coefficients` are [`influence_coefficients`] of the lanes' curve and N. A lane
    /// gets the same bits as [`FastBlade::world_pose_with`] gives its blade alone.
    #[inline]
    pub fn pose(&mut self, coefficients: &[f32], emit: impl FnMut(usize, &[SegmentLanes])) {
        self.pose_with_simd(simd(), coefficients, emit);
    }

    /// [`pose`](Self::pose) with a chosen instruction set, for comparing them; one this
    /// CPU lacks falls back to [`Simd::Baseline`].
    pub fn pose_with_simd(
        &mut self,
        simd: Simd,
        coefficients: &[f32],
        mut emit: impl FnMut(usize, &[SegmentLanes]),
    ) {
        let simd = if simd.is_available() {
            simd
        } else {
            Simd::Baseline
        };
        dispatch!(simd, self.pose_kernel(coefficients, &mut emit));
    }

    // Index loops over the lanes: the form the compiler turns into SIMD registers.
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn pose_kernel(&mut self, coefficients: &[f32], emit: &mut impl FnMut(usize, &[SegmentLanes])) {
        let lanes = &self.blades;
        let gather =
            |f: fn(&LaneBlade) -> f32| -> [f32; LANES] { core::array::from_fn(|b| f(&lanes[b])) };
        let (ux, uy, uz) = (gather(|l| l.up.x), gather(|l| l.up.y), gather(|l| l.up.z));
        let (wx, wy, wz) = (
            gather(|l| l.wind.x),
            gather(|l| l.wind.y),
            gather(|l| l.wind.z),
        );
        let (xx, xy, xz) = (
            gather(|l| l.x_axis.x),
            gather(|l| l.x_axis.y),
            gather(|l| l.x_axis.z),
        );
        let root = [
            gather(|l| l.root.x),
            gather(|l| l.root.y),
            gather(|l| l.root.z),
        ];
        let (lengths, stiffnesses) = (gather(|l| l.length), gather(|l| l.stiffness));
        let up = [ux, uy, uz];
        // The bending planes, as `BendPlane::from_axes` makes them, lane by lane.
        let mut across = [[0.0f32; LANES]; 3];
        let mut kb = [0.0f32; LANES];
        for b in 0..LANES {
            let d = wx[b] * ux[b] + wy[b] * uy[b] + wz[b] * uz[b];
            let (ax, ay, az) = (wx[b] - ux[b] * d, wy[b] - uy[b] * d, wz[b] - uz[b] * d);
            let length_squared = ax * ax + ay * ay + az * az;
            let bends = length_squared > 1e-18 && length_squared <= f32::MAX;
            let length = length_squared.sqrt();
            // Selects, not branches, so the lanes stay in registers.
            across[0][b] = if bends { ax / length } else { xx[b] };
            across[1][b] = if bends { ay / length } else { xy[b] };
            across[2][b] = if bends { az / length } else { xz[b] };
            kb[b] = if bends {
                stiffnesses[b] * length.min(1.0)
            } else {
                0.0
            };
        }
        let mut across_l = [[0.0f32; LANES]; 3];
        let mut up_l = [[0.0f32; LANES]; 3];
        for axis in 0..3 {
            for b in 0..LANES {
                across_l[axis][b] = across[axis][b] * lengths[b];
                up_l[axis][b] = up[axis][b] * lengths[b];
            }
        }
        // Summed from the root, then placed, as the single-blade kernel does.
        let mut local = [[0.0f32; LANES]; 3];
        let block = &mut self.block;
        for (k, chunk) in coefficients.chunks(BLOCK).enumerate() {
            for (segment, &c) in block.iter_mut().zip(chunk) {
                for b in 0..LANES {
                    (segment.sin[b], segment.cos[b]) = segment_step(c, kb[b]);
                }
                for axis in 0..3 {
                    for b in 0..LANES {
                        local[axis][b] +=
                            across_l[axis][b] * segment.sin[b] + up_l[axis][b] * segment.cos[b];
                        segment.end[axis][b] = root[axis][b] + local[axis][b];
                    }
                }
            }
            emit(k * BLOCK, &block[..chunk.len()]);
        }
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
    fn half_angle_rotation_is_a_unit_quaternion() {
        for k in 0..=100 {
            let theta =
                -core::f32::consts::FRAC_PI_4 + core::f32::consts::FRAC_PI_2 * k as f32 / 100.0;
            let (s, c) = sin_cos_half(theta);
            assert!((s * s + c * c - 1.0).abs() < 1e-6);
        }
    }
}
