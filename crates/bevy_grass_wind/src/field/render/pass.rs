//! The field pass, in the render world: once a frame, before any view is drawn, a compute
//! pass lays out the head (root, height, up) of each blade of every chunk in view
//! ([`FieldSlots`]) into the field's instances; the field cull keeps, for each camera,
//! the blades it draws, and marks them; then the pass poses the marked blades by the
//! model (the winds, the waves, the regions, the trample map), once a blade however many
//! cameras keep it. A blade no camera keeps is not posed
//! ([`FieldPassSettings::pose_unkept`](crate::field::FieldPassSettings::pose_unkept)
//! poses every one). Every pass that draws the blade (main, prepass, each shadow view)
//! then only lays out its ribbon. Its GPU time is in Bevy's render diagnostics as "grass field
//! pass" where the adapter has timestamp queries. On an adapter with no compute shaders
//! (WebGL2) the field plugin says so once at start-up and spawns no chunk (the resource
//! `FieldsUnsupported`); CPU blades still draw.

use bevy::prelude::*;
use bevy::render::diagnostic::{DiagnosticsRecorder, RecordDiagnostics, begin_diagnostics_frame};
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_resource::binding_types::{
    storage_buffer_read_only_sized, storage_buffer_sized, uniform_buffer_sized,
};
use bevy::render::render_resource::{
    BindGroup, BindGroupLayoutDescriptor, BindGroupLayoutEntries, BufferUsages,
    CachedComputePipelineId, CommandEncoder, ComputePassDescriptor, ComputePipeline, PipelineCache,
    ShaderStages,
};
use bevy::render::renderer::{
    RenderAdapter, RenderDevice, RenderGraph, RenderGraphSystems, RenderQueue,
};
use bevy::render::storage::{GpuShaderBuffer, ShaderBuffer};
use bevy::render::{Extract, ExtractSchedule, Render, RenderApp, RenderStartup, RenderSystems};

use super::cull::{FieldCullPipeline, dispatch_cull};
use super::draws::FieldDraws;
use super::kept::{FieldGpuObjects, KeptBindGroup, KeptBuffer, KeptFor};
use super::queue_field_compute;
use super::read::{FieldReadPipeline, FieldReads, dispatch_reads, has_reads};
use crate::field::layout::FieldLayout;
use crate::field::slots::{FieldPassSettings, FieldSlots};
use crate::field::support::binding_limit;
use crate::field::trample::FieldTrample;
use crate::field::winds::FieldWinds;
use crate::shader::FIELD_PASS_SHADER_PATH;

/// The blades a workgroup of the field pass poses.
const WORKGROUP: u32 = 64;

/// The most chunks one field's pass poses a frame (a dispatch's rows).
const MAX_ENTRIES: usize = 65_535;

/// The pipelines of the field pass, made at start-up: `main` (every blade laid out and
/// posed), `head` (before the cull) and `pose` (after it, the kept blades).
#[derive(Resource)]
struct FieldPassPipeline {
    layout: BindGroupLayoutDescriptor,
    pipelines: [CachedComputePipelineId; 3],
}

/// One field's work this frame, as extracted.
struct FieldWork {
    entity: Entity,
    ground: AssetId<ShaderBuffer>,
    instances: AssetId<ShaderBuffer>,
    marks: AssetId<ShaderBuffer>,
    /// Slot, chunk number, blades, blades there the frame before.
    draws: Vec<[u32; 4]>,
    /// The layers the pass binds for these chunks: the frame's, then each chunk's from
    /// its local origin ([`FieldWinds::local_layer_bytes`]).
    layers: Vec<u8>,
}

/// What the field pass does this frame: the shared buffers, each field's work, and the
/// frame's number (from 1).
#[derive(Resource, Default)]
struct FieldPasses {
    /// The winds, their hashes and their count (bindings 100, 102 and 103), of the same
    /// tick as the layers.
    winds: Option<[Vec<u8>; 3]>,
    /// The trample map (binding 106).
    trample: Option<AssetId<ShaderBuffer>>,
    /// How many layers the frame's winds have.
    layers: u32,
    fields: Vec<FieldWork>,
    frame: u32,
    /// Every blade posed, kept or not ([`FieldPassSettings::pose_unkept`]).
    pose_unkept: bool,
    /// Bind groups and dispatch sizes, made in `PrepareBindGroups`.
    ready: Vec<(BindGroup, [u32; 2])>,
    /// The winds, their hashes and their count, written in place each frame.
    shared: [KeptBuffer; 3],
    /// Each field's list and layers, and its bind group, kept while it is posed.
    kept: KeptFor<Entity, PassKept>,
}

/// One field's field-pass buffers, kept from frame to frame.
#[derive(Default)]
struct PassKept {
    list: KeptBuffer,
    layers: KeptBuffer,
    bind: KeptBindGroup,
}

/// Adds the field pass to the render world, where there is one.
pub(crate) fn build(app: &mut App) {
    let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
        return;
    };
    render_app
        .init_resource::<FieldPasses>()
        .add_systems(RenderStartup, init_pipeline)
        .add_systems(ExtractSchedule, extract_passes)
        .add_systems(
            Render,
            prepare_passes.in_set(RenderSystems::PrepareBindGroups),
        )
        .add_systems(
            RenderGraph,
            (
                run_passes
                    .in_set(RenderGraphSystems::Begin)
                    // Within the diagnostics' frame, where they are recorded.
                    .after(begin_diagnostics_frame),
                super::stats::copy_frame_stats
                    .in_set(RenderGraphSystems::Begin)
                    .after(run_passes),
            ),
        );
}

fn init_pipeline(
    mut commands: Commands,
    asset_server: Res<AssetServer>,
    pipeline_cache: Res<PipelineCache>,
    adapter: Res<RenderAdapter>,
    device: Res<RenderDevice>,
) {
    if crate::field::support::unsupported(&adapter, &device).is_some() {
        // Said once by the field plugin, which spawns no chunk then.
        return;
    }
    let read = || storage_buffer_read_only_sized(false, None);
    let layout = BindGroupLayoutDescriptor::new(
        "grass field pass",
        &BindGroupLayoutEntries::with_indices(
            ShaderStages::COMPUTE,
            (
                (100, read()),
                (101, read()),
                (102, read()),
                // The count is a uniform: with the marks, the pass binds WebGPU's
                // default of 8 storage buffers a stage.
                (103, uniform_buffer_sized(false, None)),
                (104, read()),
                (106, read()),
                (108, storage_buffer_sized(false, None)),
                (109, read()),
                (118, storage_buffer_sized(false, None)),
            ),
        ),
    );
    let shader = asset_server.load(FIELD_PASS_SHADER_PATH);
    let pipelines = ["main", "head", "pose"].map(|step| {
        queue_field_compute(
            &pipeline_cache,
            shader.clone(),
            format!("grass field pass ({step})"),
            &layout,
            ("FIELD_PASS", step),
        )
    });
    commands.insert_resource(FieldPassPipeline { layout, pipelines });
}

fn extract_passes(
    fields: Extract<Query<(Entity, &FieldSlots, &FieldLayout)>>,
    winds: Extract<Option<Res<FieldWinds>>>,
    trample: Extract<Option<Res<FieldTrample>>>,
    settings: Extract<Option<Res<FieldPassSettings>>>,
    mut passes: ResMut<FieldPasses>,
    device: Res<RenderDevice>,
    mut reported: Local<bool>,
) {
    passes.frame = passes.frame.wrapping_add(1).max(1);
    passes.pose_unkept = settings.as_ref().is_some_and(|s| s.pose_unkept);
    passes.trample = trample.as_ref().map(|t| t.buffer.id());
    let Some(winds) = winds.as_deref() else {
        passes.winds = None;
        passes.fields.clear();
        return;
    };
    passes.winds = Some(winds.frame_bytes().clone());
    passes.layers = winds.layer_count();
    // The layers bound are the frame's and each chunk's own: 32 bytes a layer, held to
    // the device's storage binding limit (the chunks past it are not posed; said once).
    let limit = binding_limit(Some(&device));
    let layer_bytes = 32 * u64::from(passes.layers.max(1));
    let fit = usize::try_from((limit / layer_bytes).saturating_sub(1)).unwrap_or(usize::MAX);
    let most = MAX_ENTRIES.min(fit);
    passes.fields = fields
        .iter()
        .filter(|(_, slots, _)| !slots.draws.is_empty())
        .map(|(entity, slots, layout)| {
            if slots.draws.len() > most && !*reported {
                *reported = true;
                warn!(
                    "GrassField on {entity}: {} chunks to pose with {} wind layers take {} \
                     bytes of layers, past the adapter's storage binding limit of {limit} \
                     bytes: {} are posed",
                    slots.draws.len(),
                    passes.layers,
                    layer_bytes * (slots.draws.len() as u64 + 1),
                    most
                );
            }
            let draws: Vec<[u32; 4]> = slots.draws.iter().take(most).copied().collect();
            FieldWork {
                entity,
                ground: slots.ground.id(),
                instances: slots.instances.id(),
                marks: slots.marks.id(),
                layers: winds.local_layer_bytes(layout, draws.iter().map(|d| d[1])),
                draws,
            }
        })
        .collect();
}

fn prepare_passes(
    mut passes: ResMut<FieldPasses>,
    pipeline: Option<Res<FieldPassPipeline>>,
    pipeline_cache: Res<PipelineCache>,
    buffers: Res<RenderAssets<GpuShaderBuffer>>,
    (device, queue): (Res<RenderDevice>, Res<RenderQueue>),
    mut made: ResMut<FieldGpuObjects>,
) {
    let passes = &mut *passes;
    passes.ready.clear();
    let (Some(pipeline), Some(winds), Some(trample)) = (
        pipeline,
        passes.winds.as_ref(),
        passes.trample.and_then(|id| buffers.get(id)),
    ) else {
        passes.kept.sweep();
        return;
    };
    if passes.fields.is_empty() {
        passes.kept.sweep();
        return;
    }
    let gpu = (&*device, &*queue);
    // The frame's winds, hashes and count, once for every field, written in place; a
    // binding is never empty (a wind is 80 bytes, the count 16).
    let padded = |bytes: &[u8], least: usize| {
        let mut contents = bytes.to_vec();
        contents.resize(contents.len().max(least), 0);
        contents
    };
    let labels = [
        ("grass field pass winds", 80),
        ("grass field pass hashes", 16),
        ("grass field pass wind count", 16),
    ];
    let usages = [
        BufferUsages::STORAGE,
        BufferUsages::STORAGE,
        BufferUsages::UNIFORM,
    ];
    let mut shared = Vec::with_capacity(3);
    for (((kept, (label, least)), bytes), usage) in
        passes.shared.iter_mut().zip(labels).zip(winds).zip(usages)
    {
        shared.push(
            kept.write_as(gpu, (label, usage), &padded(bytes, least), &mut made)
                .clone(),
        );
    }
    let layout = pipeline_cache.get_bind_group_layout(&pipeline.layout);
    for work in &passes.fields {
        let (Some(ground), Some(instances), Some(marks)) = (
            buffers.get(work.ground),
            buffers.get(work.instances),
            buffers.get(work.marks),
        ) else {
            continue;
        };
        let count = work.draws.len();
        let mut list = Vec::with_capacity(16 + count * 16);
        for word in [passes.frame, count as u32, passes.layers, 0] {
            list.extend(word.to_le_bytes());
        }
        let mut widest = 0;
        for draw in &work.draws[..count] {
            widest = widest.max(draw[2]);
            for word in *draw {
                list.extend(word.to_le_bytes());
            }
        }
        let kept = passes.kept.of(work.entity);
        let list = kept
            .list
            .write(gpu, "grass field pass list", &list, &mut made)
            .clone();
        let layers = kept
            .layers
            .write(
                gpu,
                "grass field pass layers",
                &padded(&work.layers, 32),
                &mut made,
            )
            .clone();
        let entries = [
            (100, &shared[0]),
            (101, &layers),
            (102, &shared[1]),
            (103, &shared[2]),
            (104, &ground.buffer),
            (106, &trample.buffer),
            (108, &instances.buffer),
            (109, &list),
            (118, &marks.buffer),
        ];
        let bind_group = kept
            .bind
            .get(&device, "grass field pass", &layout, &entries, &mut made);
        passes
            .ready
            .push((bind_group, [widest.div_ceil(WORKGROUP), count as u32]));
    }
    passes.kept.sweep();
}

#[allow(clippy::too_many_arguments)]
fn run_passes(
    passes: Res<FieldPasses>,
    pipeline: Option<Res<FieldPassPipeline>>,
    cull: Option<Res<FieldCullPipeline>>,
    draws: Res<FieldDraws>,
    reads: (Res<FieldReads>, Option<Res<FieldReadPipeline>>),
    pipeline_cache: Res<PipelineCache>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
    diagnostics: Option<Res<DiagnosticsRecorder>>,
) {
    if passes.ready.is_empty() {
        return;
    }
    let Some(pipeline) = pipeline else {
        return;
    };
    let [Some(main), Some(head), Some(pose)] = pipeline
        .pipelines
        .map(|p| pipeline_cache.get_compute_pipeline(p))
    else {
        return;
    };
    // Every blade posed before the cull, or the heads before it and the kept blades
    // after it.
    let (before, after) = if passes.pose_unkept {
        (main, None)
    } else {
        (head, Some(pose))
    };
    let mut encoder = device.create_command_encoder(&Default::default());
    let span = diagnostics
        .as_ref()
        .map(|d| d.time_span(&mut encoder, "grass field pass"));
    dispatch_pass(&mut encoder, &passes.ready, before);
    if let Some(span) = span {
        span.end(&mut encoder);
    }
    let span = diagnostics
        .as_ref()
        .map(|d| d.time_span(&mut encoder, "grass field cull"));
    {
        let mut pass = encoder.begin_compute_pass(&ComputePassDescriptor {
            label: Some("grass field cull"),
            timestamp_writes: None,
        });
        dispatch_cull(&mut pass, &draws, cull.as_deref(), &pipeline_cache);
    }
    if let Some(span) = span {
        span.end(&mut encoder);
    }
    if let Some(pose) = after {
        let span = diagnostics
            .as_ref()
            .map(|d| d.time_span(&mut encoder, "grass field pose"));
        dispatch_pass(&mut encoder, &passes.ready, pose);
        if let Some(span) = span {
            span.end(&mut encoder);
        }
    }
    let (reads, read_pipeline) = reads;
    if has_reads(&reads) {
        let span = diagnostics
            .as_ref()
            .map(|d| d.time_span(&mut encoder, "grass field readback"));
        {
            let mut pass = encoder.begin_compute_pass(&ComputePassDescriptor {
                label: Some("grass field readback"),
                timestamp_writes: None,
            });
            dispatch_reads(&mut pass, &reads, read_pipeline.as_deref(), &pipeline_cache);
        }
        if let Some(span) = span {
            span.end(&mut encoder);
        }
    }
    queue.submit([encoder.finish()]);
}

/// One step of the field pass over every field's chunks, in a compute pass of its own.
fn dispatch_pass(
    encoder: &mut CommandEncoder,
    ready: &[(BindGroup, [u32; 2])],
    pipeline: &ComputePipeline,
) {
    let mut pass = encoder.begin_compute_pass(&ComputePassDescriptor {
        label: Some("grass field pass"),
        timestamp_writes: None,
    });
    pass.set_pipeline(pipeline);
    for (bind_group, [x, y]) in ready {
        if *x == 0 || *y == 0 {
            continue;
        }
        pass.set_bind_group(0, bind_group, &[]);
        pass.dispatch_workgroups(*x, *y, 1);
    }
}
