//! The fields' render world, in a room of its own: everything here runs in Bevy's render
//! sub-app and meets the main world only at extraction.
//!
//! - `records`: the trample map's changed cells, written into the GPU buffer in place;
//! - `pass`: the field pass, a compute pass that lays out every blade of every chunk in
//!   view once a frame and, after the cull, poses the kept ones, from each chunk's local
//!   origin;
//! - `cull`: the field cull, a compute pass that keeps each camera's blades, compacted,
//!   with one indirect draw a chunk (`cull_work`: what it works on, as extracted);
//! - `phase`: the field's own phase items, queued into each view's phases with
//!   pipelines specialised from Bevy's mesh and prepass keys;
//! - `items`: what the phase items are made from: the chunks drawn this frame and
//!   their pipelines;
//! - `draw`: the render commands that draw a chunk from the cull's indirect draws;
//! - `read`: the drawn blades' readback, for the cameras with `ReadDrawnBlades`;
//! - `kept`: the buffers and bind groups those passes keep from frame to frame;
//! - `stats`: what the fields drew each frame, from the cull's draws, on request;
//! - `rows`: the cameras the cull keeps blades for, and the shadow maps that draw them.

mod cull;
mod cull_work;
mod draw;
mod draws;
mod items;
mod kept;
mod pass;
mod phase;
mod read;
mod records;
mod rows;
mod stats;

use bevy::prelude::*;
use bevy::render::render_resource::{
    BindGroupLayoutDescriptor, CachedComputePipelineId, ComputePipelineDescriptor, PipelineCache,
};
use bevy::shader::ShaderDefVal;

pub use cull::FieldCullUndercount;
pub use draw::{DrawField, DrawFieldChunk, DrawFieldPrepass, SetFieldMaterialBindGroup};
pub use draws::{FieldDraws, SLOT_DRAWS};
pub use items::{FieldItems, FieldMainPipeline};
pub use kept::FieldGpuObjects;
pub use stats::FieldFrameStats;

/// Queues the compute pipeline `label` of the fields' render world: `entry` of the
/// shader `shader`, its one bind group laid out as `layout` (bound at 0, as the field's
/// bindings and the winds' are), with the shader def `def` set.
fn queue_field_compute(
    cache: &PipelineCache,
    shader: Handle<Shader>,
    label: String,
    layout: &BindGroupLayoutDescriptor,
    (def, entry): (&'static str, &'static str),
) -> CachedComputePipelineId {
    queue_field_compute_with(cache, shader, label, layout, (&[def], entry))
}

/// [`queue_field_compute`] with each of `defs` set.
fn queue_field_compute_with(
    cache: &PipelineCache,
    shader: Handle<Shader>,
    label: String,
    layout: &BindGroupLayoutDescriptor,
    (defs, entry): (&[&'static str], &'static str),
) -> CachedComputePipelineId {
    let mut shader_defs = vec![
        ShaderDefVal::UInt("MATERIAL_BIND_GROUP".into(), 0),
        ShaderDefVal::UInt("GRASS_WIND_GROUP".into(), 0),
    ];
    shader_defs.extend(defs.iter().map(|&def| def.into()));
    cache.queue_compute_pipeline(ComputePipelineDescriptor {
        label: Some(label.into()),
        layout: vec![layout.clone()],
        shader,
        shader_defs,
        entry_point: Some(entry.into()),
        ..default()
    })
}

/// Adds the render-world systems of the fields, where there is a render world: the
/// trample records' writes, the field pass, the field cull and the draws.
pub(crate) fn build(app: &mut App) {
    records::build(app);
    pass::build(app);
    cull::build(app);
    draw::build(app);
    phase::build(app);
    read::build(app);
    stats::build(app);
}
