//! What the fields drew each frame, counted from the cull's own indirect draws: for each
//! frame, while the main world holds a [`FieldFrameStats`], the render world copies the
//! draws back and sums, over the chunk items each kind of pass drew, their vertex counts
//! times their instance counts (the vertex invocations no driver can blur), the blades
//! the cull kept for the cameras, and those the field pass posed. The sums reach the main world a few frames
//! later, as the copies are mapped.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use bevy::core_pipeline::core_3d::Opaque3d;
use bevy::pbr::Shadow;
use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use bevy::render::camera::ExtractedCamera;
use bevy::render::render_phase::{BinnedPhaseItem, BinnedRenderPhase, ViewBinnedRenderPhases};
use bevy::render::render_resource::{Buffer, BufferDescriptor, BufferUsages, MapMode, PollType};
use bevy::render::renderer::{RenderDevice, RenderQueue};
use bevy::render::sync_world::MainEntity;
use bevy::render::view::{ExtractedView, RetainedViewEntity};
use bevy::render::{Extract, ExtractSchedule, RenderApp};

use super::draws::{ARGS_BYTES, FieldDraws};
use super::kept::FieldGpuObjects;
use crate::field::drawn::POSED_WORD;

/// The fields' draws summed over the frames counted, in the main world: insert it (as
/// `FieldFrameStats::default()`) to have the render world count each frame, and read it
/// as the copies arrive (a few frames after the frames they count). A mean a frame is a
/// difference of two readings over the difference of their `frames`.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FieldFrameStats {
    /// The frames counted so far.
    pub frames: u64,
    /// The blades the cull kept for the cameras (their main views' draws), summed.
    pub kept: u64,
    /// The blades the field pass posed by the model (those kept by any camera, each once
    /// however many keep it), summed, from the cull's own counter.
    pub posed: u64,
    /// The field's vertex invocations in the cameras' main opaque passes: each drawn
    /// chunk item's vertices (its ribbon's, from the index count of its indirect draw)
    /// times its instance count, as the cull's indirect draws hold them, summed.
    pub main_vertices: u64,
    /// The same, summed over every shadow view.
    pub shadow_vertices: u64,
}

/// A copy of one frame's draws on its way back, with the draws each kind of pass drew.
struct InFlight {
    buffer: Buffer,
    size: u64,
    mapped: Arc<AtomicBool>,
    main: Vec<u64>,
    shadow: Vec<u64>,
    kept: Vec<u64>,
}

/// The render world's side: the copies on their way, the buffers free for the next
/// ones, and the sums the main world takes.
#[derive(Resource, Default)]
pub(crate) struct FrameStatsReadback {
    on: bool,
    flight: Vec<InFlight>,
    free: Vec<Buffer>,
    sums: Arc<Mutex<FieldFrameStats>>,
}

/// The sums the render world made, shared with the main world.
#[derive(Resource, Clone, Default)]
struct FrameStatsSums(Arc<Mutex<FieldFrameStats>>);

/// Adds the counting, where there is a render world.
pub(crate) fn build(app: &mut App) {
    let sums = FrameStatsSums::default();
    app.insert_resource(sums.clone())
        .add_systems(PreUpdate, take_frame_stats);
    let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
        return;
    };
    render_app
        .insert_resource(FrameStatsReadback {
            sums: sums.0,
            ..default()
        })
        .add_systems(ExtractSchedule, extract_frame_stats);
}

fn extract_frame_stats(
    wanted: Extract<Option<Res<FieldFrameStats>>>,
    mut readback: ResMut<FrameStatsReadback>,
) {
    readback.on = wanted.is_some();
}

/// Copies the sums so far into the main world's [`FieldFrameStats`].
fn take_frame_stats(sums: Res<FrameStatsSums>, stats: Option<ResMut<FieldFrameStats>>) {
    let (Some(mut stats), Ok(sums)) = (stats, sums.0.lock()) else {
        return;
    };
    if *stats != *sums {
        *stats = *sums;
    }
}

/// The chunk items of `phase`.
fn items_of<P: BinnedPhaseItem>(phase: &BinnedRenderPhase<P>) -> impl Iterator<Item = MainEntity> {
    let batched = phase
        .batchable_meshes
        .values()
        .flat_map(|bin| bin.entities().keys().copied());
    let single = phase
        .unbatchable_meshes
        .values()
        .flat_map(|bin| bin.entities.keys().copied());
    batched.chain(single)
}

/// After the cull: copies the frame's draws back, with where the draws each kind of pass
/// drew are in them; then sums the copies that have arrived. A system of the render
/// graph's first set, after the field's passes.
#[allow(clippy::too_many_arguments)]
pub(super) fn copy_frame_stats(
    mut readback: ResMut<FrameStatsReadback>,
    draws: Res<FieldDraws>,
    views: Query<(Entity, &ExtractedView, Has<ExtractedCamera>)>,
    main: Option<Res<ViewBinnedRenderPhases<Opaque3d>>>,
    shadows: Option<Res<ViewBinnedRenderPhases<Shadow>>>,
    (device, queue): (Res<RenderDevice>, Res<RenderQueue>),
    mut made: ResMut<FieldGpuObjects>,
) {
    let readback = &mut *readback;
    sum_arrived(readback, &device);
    let Some(args) = draws.args() else {
        return;
    };
    if !readback.on {
        return;
    }
    let of: HashMap<RetainedViewEntity, (Entity, bool)> = views
        .iter()
        .map(|(e, v, camera)| (v.retained_view_entity, (e, camera)))
        .collect();
    let offsets = |items: Vec<(Entity, MainEntity)>| -> Vec<u64> {
        items
            .into_iter()
            .filter_map(|(view, chunk)| draws.offset(view, chunk))
            .collect()
    };
    let mut main_items = Vec::new();
    for (id, phase) in main.iter().flat_map(|p| p.iter()) {
        if let Some(&(view, true)) = of.get(id) {
            main_items.extend(items_of(phase).map(|chunk| (view, chunk)));
        }
    }
    let mut shadow_items = Vec::new();
    for (id, phase) in shadows.iter().flat_map(|p| p.iter()) {
        if let Some(&(view, false)) = of.get(id) {
            shadow_items.extend(items_of(phase).map(|chunk| (view, chunk)));
        }
    }
    // The blades kept for each camera: its row's draws of every slot's two levels.
    let mut kept = Vec::new();
    for row in draws.cameras.values() {
        let start = u64::from(*row) * u64::from(draws.stride);
        for draw in 0..u64::from(draws.stride) {
            if draw % u64::from(super::draws::SLOT_DRAWS) < 2 {
                kept.push((start + draw) * ARGS_BYTES);
            }
        }
    }
    // The draws, then the cull's count of the blades it marked to be posed.
    let size = args.size();
    let whole = size + 4;
    let buffer = match readback.free.iter().position(|b| b.size() >= whole) {
        Some(i) => readback.free.swap_remove(i),
        None => {
            made.buffers += 1;
            device.create_buffer(&BufferDescriptor {
                label: Some("grass field draws readback"),
                size: whole.next_power_of_two(),
                usage: BufferUsages::MAP_READ | BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        }
    };
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(args, 0, &buffer, 0, size);
    if let Some(counts) = &draws.counts {
        encoder.copy_buffer_to_buffer(counts, 4 * POSED_WORD as u64, &buffer, size, 4);
    }
    queue.submit([encoder.finish()]);
    let mapped = Arc::new(AtomicBool::new(false));
    let flag = mapped.clone();
    buffer.slice(..whole).map_async(MapMode::Read, move |r| {
        flag.store(r.is_ok(), Ordering::Release)
    });
    readback.flight.push(InFlight {
        buffer,
        size: whole,
        mapped,
        main: offsets(main_items),
        shadow: offsets(shadow_items),
        kept,
    });
}

/// The vertices of a blade's ribbon drawn with `indices` indices: six indices a segment,
/// two vertices a joint (none for no index).
fn ribbon_vertices(indices: u64) -> u64 {
    if indices == 0 {
        0
    } else {
        2 * (indices / 6 + 1)
    }
}

/// Sums the copies that have arrived into the shared sums, and frees their buffers.
fn sum_arrived(readback: &mut FrameStatsReadback, device: &RenderDevice) {
    if readback.flight.is_empty() {
        return;
    }
    let _ = device.poll(PollType::Poll);
    let mut left = Vec::new();
    for copy in readback.flight.drain(..) {
        if !copy.mapped.load(Ordering::Acquire) {
            left.push(copy);
            continue;
        }
        {
            let bytes = copy.buffer.slice(..copy.size).get_mapped_range();
            let word = |at: u64| -> u64 {
                let at = at as usize;
                bytes.get(at..at + 4).map_or(0, |w| {
                    u64::from(u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
                })
            };
            // A draw's vertices: its mesh's (one blade's ribbon, two vertices a joint and
            // six indices a segment: from its index count, word 0) times its instances
            // (word 1).
            let vertices = |offsets: &[u64]| -> u64 {
                offsets
                    .iter()
                    .map(|&at| ribbon_vertices(word(at)) * word(at + 4))
                    .sum()
            };
            let instances =
                |offsets: &[u64]| -> u64 { offsets.iter().map(|&at| word(at + 4)).sum() };
            if let Ok(mut sums) = readback.sums.lock() {
                sums.frames += 1;
                sums.main_vertices += vertices(&copy.main);
                sums.shadow_vertices += vertices(&copy.shadow);
                sums.kept += instances(&copy.kept);
                sums.posed += word(copy.size - 4);
            }
        }
        copy.buffer.unmap();
        readback.free.push(copy.buffer);
    }
    readback.flight = left;
}

#[cfg(test)]
mod tests {
    use super::ribbon_vertices;

    #[test]
    fn a_ribbon_of_n_segments_is_two_vertices_a_joint() {
        // 6 segments: 36 indices over 14 vertices; 3 segments: 18 over 8; 1: 6 over 4.
        assert_eq!([36, 18, 6, 0].map(ribbon_vertices), [14, 8, 4, 0]);
    }
}
