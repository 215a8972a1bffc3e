//! The blade-and-wind model: grass blades of segments that bend under a smooth,
//! deterministic wind. Pure math on [`glam`], no engine.
//!
//! - [`wind`]: ω(t) ∈ [−1, 1] as layers of smoothed value noise ([`WindNoise`]), and a
//!   per-tick table of its hashes ([`WindTable`]).
//! - [`blade`]: the influence curves ([`Influence`]), a blade's shape ([`BladeShape`])
//!   and the reference solver.
//! - [`world`]: winds placed in a 3-D world ([`WindModel`]): direction, strength, mean,
//!   spatial waves, local regions; several winds add ([`combine`]).
//! - [`pose`]: a blade's joints and segment rotations in the world.
//! - [`check`]: one check per range rule, naming the field and the limit.
//! - [`gpu`]: the winds of a frame packed for a shader that runs the fast solver, and a
//!   field's blade.
//! - [`scatter`]: fields of blades drawn from a seed by an integer hash, blade by blade
//!   and the same on the GPU, in chunks; nothing per blade is stored.
//! - [`trample`]: trampling and cutting, a map of ground cells that remembers what
//!   walked through the grass, and the bend of a trampled blade.
//! - [`batch`]: the fast solver (`f32`, a polynomial sine and cosine with a stated
//!   error bound), held to the reference by tests.
//!
//! The model has no state between frames: a blade's pose is a pure function of the
//! time, its shape and the winds.
//!
//! # Getting started
//!
//! ```
//! use grass_wind::{BladeShape, Influence, WindNoise};
//!
//! // The wind at t = 1.25 s, with the seed's two layers.
//! let omega = WindNoise::default().omega(1.25);
//! assert!((omega - 0.144884739272).abs() < 1e-12);
//!
//! // A blade 1 unit tall in 8 segments: its 9 joints in the bending plane.
//! let blade = BladeShape::new(1.0, 8)?.with_influence(Influence::Linear)?;
//! let joints = blade.reference_joints(omega);
//! assert_eq!(joints[0], glam::DVec2::ZERO);
//! assert!((joints[8].x - 0.127395817).abs() < 1e-9);
//! # Ok::<(), grass_wind::ModelError>(())
//! ```
//!
//! # Feature flags
//!
//! | flag | what it adds |
//! |---|---|
//! | `serde` | `Serialize`/`Deserialize` on the settings types; layers are checked as they load |
//! | `bevy_reflect` | `Reflect` on the settings types, for Bevy's editors and inspectors |

pub mod batch;
pub mod blade;
pub mod check;
#[cfg(feature = "serde")]
mod checked;
pub mod error;
pub mod gpu;
pub mod pose;
pub mod scatter;
pub mod trample;
pub mod wind;
pub mod world;

pub use blade::{BladeShape, Influence};
pub use check::{MAX_SEGMENTS, MIN_STEP, check_segments, check_stiffness};
pub use error::ModelError;
pub use pose::BendPlane;
pub use wind::{
    MAX_TABLE_STEPS, NoiseLayer, TableLayerView, WindNoise, WindTable, hash, noise, wind_value,
};
pub use world::{RegionShape, ResolvedWind, WindModel, WindRegion, WindSet, combine};
