//! The fast solver: `f32`, a short polynomial for sine and cosine, and the work that
//! does not depend on the blade done once.
//!
//! Angles are clamped to [−π/2, π/2], so the half angle θ = α/2 lies in [−π/4, π/4]
//! and needs no range reduction: a half-angle polynomial evaluates Taylor polynomials of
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
//! the kernels are also built for AVX2 (and AVX-512) and picked at run time,
//! so an ordinary `cargo build --release` uses AVX2 where the CPU has it, with no build
//! flag. Every variant does the same operations in the same order (no fused
//! multiply-add), so they give the same bits.

mod fast_blade;
mod kernel;
mod lanes;
mod simd;

pub use fast_blade::FastBlade;
pub use kernel::{
    BLOCK, LANES, SEGMENT_ERROR_BOUND, influence_coefficients, segment_step, sin_cos_clamped,
    solve_lanes,
};
pub use lanes::{PoseLanes, SegmentLanes};
#[doc(hidden)]
pub use simd::{Simd, simd};
