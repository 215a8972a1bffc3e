//! Render-world code of the fields: the trample records that changed are taken from the
//! main world at extraction and written into the GPU buffer in place, record runs at a
//! time, so a tick uploads only what changed.

use std::collections::BTreeMap;

use bevy::prelude::*;
use bevy::render::render_asset::RenderAssets;
use bevy::render::renderer::RenderQueue;
use bevy::render::storage::{GpuShaderBuffer, ShaderBuffer};
use bevy::render::{ExtractSchedule, MainWorld, Render, RenderApp, RenderSystems};
use grass_wind::trample::gpu::{RECORD_BYTES, Record, VIEW_BYTES};

use crate::field::trample::FieldTrample;

/// The view and the records waiting to be written, by record index (the last write of
/// each wins).
#[derive(Resource, Default)]
struct TrampleWrites {
    buffer: AssetId<ShaderBuffer>,
    generation: u64,
    /// A new generation's buffer is to be cleared before its first writes: Bevy reuses
    /// a buffer of the same byte size as it was (with the old windows' records), while
    /// the main world's copy starts from untouched grass.
    clear: bool,
    view: Option<Vec<u8>>,
    records: BTreeMap<u32, Record>,
}

/// Adds the render-world systems, where there is a render world.
pub(crate) fn build(app: &mut App) {
    let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
        return;
    };
    render_app
        .init_resource::<TrampleWrites>()
        .add_systems(ExtractSchedule, extract_trample_writes)
        .add_systems(
            Render,
            write_trample_records.in_set(RenderSystems::PrepareResources),
        );
}

fn extract_trample_writes(mut main: ResMut<MainWorld>, mut pending: ResMut<TrampleWrites>) {
    let Some(mut trample) = main.get_resource_mut::<FieldTrample>() else {
        return;
    };
    let trample = trample.bypass_change_detection();
    if trample.generation != pending.generation {
        // A new buffer: what was meant for the old one is moot, and what the old one
        // held is cleared.
        pending.records.clear();
        pending.generation = trample.generation;
        pending.clear = true;
    }
    pending.buffer = trample.buffer.id();
    if std::mem::take(&mut trample.view_changed) {
        pending.view = Some(trample.view_bytes().to_vec());
    }
    pending.records.extend(trample.take_writes());
}

fn write_trample_records(
    mut pending: ResMut<TrampleWrites>,
    buffers: Res<RenderAssets<GpuShaderBuffer>>,
    queue: Res<RenderQueue>,
) {
    if pending.records.is_empty() && pending.view.is_none() && !pending.clear {
        return;
    }
    let Some(gpu) = buffers.get(pending.buffer) else {
        // Not made yet: the writes wait.
        return;
    };
    let size = gpu.buffer.size();
    if std::mem::take(&mut pending.clear) {
        // Written in order: the zeros land before the view and the records.
        queue.write_buffer(&gpu.buffer, 0, &vec![0; size as usize]);
    }
    if let Some(view) = pending.view.take()
        && view.len() as u64 <= size
    {
        queue.write_buffer(&gpu.buffer, 0, &view);
    }
    let records = std::mem::take(&mut pending.records);
    let mut run: Vec<u8> = Vec::new();
    let mut start = 0u32;
    let mut next = None;
    let flush = |start: u32, run: &mut Vec<u8>| {
        let offset = (VIEW_BYTES + start as usize * RECORD_BYTES) as u64;
        if !run.is_empty() && offset + run.len() as u64 <= size {
            queue.write_buffer(&gpu.buffer, offset, run);
        }
        run.clear();
    };
    for (slot, record) in records {
        if next != Some(slot) {
            flush(start, &mut run);
            start = slot;
        }
        run.extend(record.iter().flat_map(|w| w.to_le_bytes()));
        next = Some(slot + 1);
    }
    flush(start, &mut run);
}
