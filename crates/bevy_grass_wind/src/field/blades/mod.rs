//! The blades made on the CPU: a built field's layout (what its blades are made from,
//! and each blade as the GPU makes it), and building a field and its chunks.

pub(super) mod baked;
pub(super) mod buffer;
pub(super) mod build;
pub(super) mod layout;
pub(super) mod params;
