//! The drawn blades' readback, in the render world: for each camera with
//! [`ReadDrawnBlades`](crate::field::ReadDrawnBlades), once a frame after the field cull,
//! a compute pass (`field_read.wgsl`) lays out every blade the cull kept for the
//! camera's main view by the field's own vertex function, and writes it into the
//! camera's readback buffer, which Bevy copies back to the main world. Its GPU time is
//! "grass field readback" in Bevy's render diagnostics. No camera asks: nothing is
//! extracted, bound or dispatched.

use bevy::prelude::*;
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_resource::binding_types::{
    storage_buffer_read_only_sized, storage_buffer_sized,
};
use bevy::render::render_resource::{
    BindGroup, BindGroupLayoutDescriptor, BindGroupLayoutEntries, CachedComputePipelineId,
    ComputePass, PipelineCache, ShaderStages,
};
use bevy::render::renderer::{RenderDevice, RenderQueue};
use bevy::render::storage::{GpuShaderBuffer, ShaderBuffer};
use bevy::render::sync_world::MainEntity;
use bevy::render::{Extract, ExtractSchedule, Render, RenderApp, RenderStartup, RenderSystems};

use super::draws::FieldDraws;
use super::kept::{FieldGpuObjects, KeptBindGroup, KeptBuffer, KeptFor};
use super::queue_field_compute;
use crate::field::build::level_joints;
use crate::field::component::GrassField;
use crate::field::drawn::FieldDrawn;
use crate::field::layout::FieldLayout;
use crate::field::readback::{DrawnReader, HEADER_WORDS};
use crate::field::slots::FieldSlots;
use crate::frame::WindFrame;
use crate::shader::FIELD_READ_SHADER_PATH;

/// The readback's pipeline, made at start-up.
#[derive(Resource)]
pub(crate) struct FieldReadPipeline {
    layout: BindGroupLayoutDescriptor,
    pipeline: CachedComputePipelineId,
}

/// One field, as the readback reads it.
struct ReadField {
    entity: Entity,
    ground: AssetId<ShaderBuffer>,
    slots: AssetId<ShaderBuffer>,
    instances: AssetId<ShaderBuffer>,
    /// The slots the field pass poses this frame.
    entries: Vec<u32>,
    /// The joints each level is drawn through.
    joints: [Vec<u32>; 2],
}

/// What the readback does this frame.
#[derive(Resource, Default)]
pub(crate) struct FieldReads {
    /// Each asking camera's main-world entity, its buffer and its room for records.
    cameras: Vec<(MainEntity, AssetId<ShaderBuffer>, u32)>,
    fields: Vec<ReadField>,
    /// The cull's kept blades ([`FieldDrawn`]).
    drawn: Option<AssetId<ShaderBuffer>>,
    /// The `GrassClock` time of this frame's poses, and of the previous frame's.
    time: f64,
    previous: f64,
    /// Bind groups and dispatch sizes (entries, levels), made in `PrepareBindGroups`.
    ready: Vec<(BindGroup, [u32; 2])>,
    /// Each camera and field's list and bind group, kept while the camera reads.
    kept: KeptFor<(MainEntity, Entity), ReadKept>,
}

/// One camera and field's readback buffers, kept from frame to frame.
#[derive(Default)]
struct ReadKept {
    list: KeptBuffer,
    bind: KeptBindGroup,
}

/// Adds the readback to the render world, where there is one.
pub(crate) fn build(app: &mut App) {
    let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
        return;
    };
    render_app
        .init_resource::<FieldReads>()
        .add_systems(RenderStartup, init_pipeline)
        .add_systems(ExtractSchedule, extract_reads)
        .add_systems(
            Render,
            prepare_reads.in_set(RenderSystems::PrepareBindGroups),
        );
}

fn init_pipeline(
    mut commands: Commands,
    asset_server: Res<AssetServer>,
    pipeline_cache: Res<PipelineCache>,
    adapter: Res<bevy::render::renderer::RenderAdapter>,
    device: Res<RenderDevice>,
) {
    if crate::field::support::unsupported(&adapter, &device).is_some() {
        return;
    }
    let read = || storage_buffer_read_only_sized(false, None);
    let layout = BindGroupLayoutDescriptor::new(
        "grass field readback",
        &BindGroupLayoutEntries::with_indices(
            ShaderStages::COMPUTE,
            (
                (104, read()),
                (107, read()),
                (108, read()),
                (111, read()),
                (115, read()),
                (116, read()),
                (117, storage_buffer_sized(false, None)),
            ),
        ),
    );
    let pipeline = queue_field_compute(
        &pipeline_cache,
        asset_server.load(FIELD_READ_SHADER_PATH),
        "grass field readback".into(),
        &layout,
        ("FIELD_READ", "main"),
    );
    commands.insert_resource(FieldReadPipeline { layout, pipeline });
}

fn extract_reads(
    cameras: Extract<Query<(Entity, &DrawnReader)>>,
    fields: Extract<Query<(Entity, &FieldSlots, &GrassField, &FieldLayout)>>,
    frame: Extract<Option<Res<WindFrame>>>,
    drawn: Extract<Option<Res<FieldDrawn>>>,
    mut reads: ResMut<FieldReads>,
) {
    let time = frame.as_ref().map_or(0.0, |f| f.time());
    reads.previous = if reads.time == 0.0 && reads.previous == 0.0 {
        time
    } else {
        reads.time
    };
    reads.time = time;
    reads.cameras.clear();
    reads.fields.clear();
    reads.drawn = None;
    if cameras.is_empty() {
        return;
    }
    reads.drawn = drawn.as_ref().map(|d| d.buffer.id());
    reads.cameras = cameras
        .iter()
        .map(|(camera, reader)| (MainEntity::from(camera), reader.buffer.id(), reader.words))
        .collect();
    reads.fields = fields
        .iter()
        .filter(|(_, slots, ..)| !slots.draws.is_empty())
        .map(|(entity, slots, field, layout)| ReadField {
            entity,
            ground: slots.ground.id(),
            slots: slots.slots.id(),
            instances: slots.instances.id(),
            entries: slots.draws.iter().take(65_535).map(|d| d[0]).collect(),
            joints: level_joints(field, layout.spec.segments).1,
        })
        .collect();
}

#[allow(clippy::too_many_arguments)]
fn prepare_reads(
    mut reads: ResMut<FieldReads>,
    draws: Res<FieldDraws>,
    pipeline: Option<Res<FieldReadPipeline>>,
    pipeline_cache: Res<PipelineCache>,
    buffers: Res<RenderAssets<GpuShaderBuffer>>,
    (device, queue): (Res<RenderDevice>, Res<RenderQueue>),
    mut made: ResMut<FieldGpuObjects>,
) {
    let reads = &mut *reads;
    reads.ready.clear();
    if reads.cameras.is_empty() {
        reads.kept.sweep();
        return;
    }
    // Each asking camera's header: no record yet, and the frame's times.
    let mut header = [0u32; HEADER_WORDS];
    for (i, time) in [reads.time, reads.previous].into_iter().enumerate() {
        let bits = time.to_bits();
        header[2 + 2 * i] = bits as u32;
        header[3 + 2 * i] = (bits >> 32) as u32;
    }
    let header: Vec<u8> = header.iter().flat_map(|w| w.to_le_bytes()).collect();
    for (_, buffer, _) in &reads.cameras {
        if let Some(buffer) = buffers.get(*buffer) {
            queue.write_buffer(&buffer.buffer, 0, &header);
        }
    }
    let (Some(pipeline), Some(drawn), Some(args)) = (
        pipeline,
        reads.drawn.and_then(|d| buffers.get(d)),
        draws.args(),
    ) else {
        reads.kept.sweep();
        return;
    };
    if pipeline_cache
        .get_compute_pipeline(pipeline.pipeline)
        .is_none()
    {
        reads.kept.sweep();
        return;
    }
    let layout = pipeline_cache.get_bind_group_layout(&pipeline.layout);
    for (camera, out, words) in &reads.cameras {
        let (Some(row), Some(out)) = (draws.camera_row(*camera), buffers.get(*out)) else {
            continue;
        };
        for field in &reads.fields {
            let (Some((stride, base)), Some(ground), Some(slots), Some(instances)) = (
                draws.field_draws(field.entity),
                buffers.get(field.ground),
                buffers.get(field.slots),
                buffers.get(field.instances),
            ) else {
                continue;
            };
            let bits = field.entity.to_bits();
            let [near, far] = &field.joints;
            let mut list = vec![
                row,
                base,
                stride,
                *words,
                bits as u32,
                (bits >> 32) as u32,
                near.len() as u32,
                far.len() as u32,
                field.entries.len() as u32,
            ];
            list.extend(near);
            list.extend(far);
            list.extend(&field.entries);
            let bytes: Vec<u8> = list.iter().flat_map(|w| w.to_le_bytes()).collect();
            let kept = reads.kept.of((*camera, field.entity));
            let list = kept
                .list
                .write(
                    (&device, &queue),
                    "grass field readback list",
                    &bytes,
                    &mut made,
                )
                .clone();
            let entries = [
                (104, &ground.buffer),
                (107, &slots.buffer),
                (108, &instances.buffer),
                (111, &drawn.buffer),
                (115, args),
                (116, &list),
                (117, &out.buffer),
            ];
            let bind_group = kept.bind.get(
                &device,
                "grass field readback",
                &layout,
                &entries,
                &mut made,
            );
            let levels = if far.is_empty() { 1 } else { 2 };
            reads
                .ready
                .push((bind_group, [field.entries.len() as u32, levels]));
        }
    }
    reads.kept.sweep();
}

/// Runs the readback in `pass`, after the cull, where its pipeline is ready.
pub(crate) fn dispatch_reads(
    pass: &mut ComputePass,
    reads: &FieldReads,
    pipeline: Option<&FieldReadPipeline>,
    pipeline_cache: &PipelineCache,
) {
    let Some(compute) = pipeline.and_then(|p| pipeline_cache.get_compute_pipeline(p.pipeline))
    else {
        return;
    };
    pass.set_pipeline(compute);
    for (bind_group, [entries, levels]) in &reads.ready {
        if *entries == 0 {
            continue;
        }
        pass.set_bind_group(0, bind_group, &[]);
        pass.dispatch_workgroups(*entries, *levels, 1);
    }
}

/// Whether the readback has work this frame.
pub(crate) fn has_reads(reads: &FieldReads) -> bool {
    !reads.ready.is_empty()
}
