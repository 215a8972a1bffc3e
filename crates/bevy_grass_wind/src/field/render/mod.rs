//! The fields' render world, in a room of its own: everything here runs in Bevy's render
//! sub-app and meets the main world only at extraction.
//!
//! - `records`: the trample map's changed cells, written into the GPU buffer in place;
//! - `pass`: the field pass, a compute pass that poses every blade of every chunk in
//!   view once a frame, from each chunk's local origin;
//! - `cull`: the field cull, a compute pass that keeps each camera's blades, compacted,
//!   with one indirect draw a chunk;
//! - `draw`: the render commands that draw a chunk from the cull's indirect draws;
//! - `read`: the drawn blades' readback, for the cameras with `ReadDrawnBlades`;
//! - `rows`: the cameras the cull keeps blades for, and the shadow maps that draw them.

mod cull;
mod draw;
mod draws;
mod pass;
mod read;
mod records;
mod rows;

use bevy::prelude::*;

pub use draw::{DrawField, DrawFieldChunk, DrawFieldDepthOnly, DrawFieldPrepass};
pub use draws::FieldDraws;

/// Adds the render-world systems of the fields, where there is a render world: the
/// trample records' writes, the field pass, the field cull and the draws.
pub(crate) fn build(app: &mut App) {
    records::build(app);
    pass::build(app);
    cull::build(app);
    draw::build(app);
    read::build(app);
}
