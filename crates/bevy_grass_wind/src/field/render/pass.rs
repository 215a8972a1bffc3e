//! The field pass, in the render world: once a frame, before any view is drawn, a compute
//! pass poses the blades of every chunk in view ([`FieldSlots`]) by the model (the
//! winds, the waves, the regions, the trample map), once a blade, into the field's
//! instances. Every pass that draws the blade (main, prepass, each shadow view) then only
//! lays out its ribbon. Its GPU time is in Bevy's render diagnostics as "grass field
//! pass" where the adapter has timestamp queries. On an adapter with no compute shaders
//! (WebGL2) the field plugin says so once at start-up and spawns no chunk (the resource
//! `FieldsUnsupported`); CPU blades still draw.

use bevy::prelude::*;
use bevy::render::diagnostic::{DiagnosticsRecorder, RecordDiagnostics, begin_diagnostics_frame};
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_resource::binding_types::{
    storage_buffer_read_only_sized, storage_buffer_sized,
};
use bevy::render::render_resource::{
    BindGroup, BindGroupLayoutDescriptor, BindGroupLayoutEntries, BufferInitDescriptor,
    BufferUsages, CachedComputePipelineId, ComputePassDescriptor, ComputePipelineDescriptor,
    PipelineCache, ShaderStages,
};
use bevy::render::renderer::{
    RenderAdapter, RenderDevice, RenderGraph, RenderGraphSystems, RenderQueue,
};
use bevy::render::storage::{GpuShaderBuffer, ShaderBuffer};
use bevy::render::{Extract, ExtractSchedule, Render, RenderApp, RenderStartup, RenderSystems};
use bevy::shader::ShaderDefVal;

use super::cull::{FieldCullPipeline, FieldDraws, dispatch_cull, entry};
use super::slots::FieldSlots;
use super::trample::FieldTrample;
use super::winds::FieldWinds;
use crate::shader::FIELD_PASS_SHADER_PATH;

/// The blades a workgroup of the field pass poses.
const WORKGROUP: u32 = 64;

/// The pipeline of the field pass, made at start-up.
#[derive(Resource)]
struct FieldPassPipeline {
    layout: BindGroupLayoutDescriptor,
    pipeline: CachedComputePipelineId,
}

/// One field's work this frame, as extracted.
struct FieldWork {
    ground: AssetId<ShaderBuffer>,
    instances: AssetId<ShaderBuffer>,
    /// Slot, chunk number, blades, blades posed there the frame before.
    draws: Vec<[u32; 4]>,
}

/// What the field pass does this frame: the shared buffers, each field's work, and the
/// frame's number (from 1).
#[derive(Resource, Default)]
struct FieldPasses {
    winds: Option<[AssetId<ShaderBuffer>; 5]>,
    fields: Vec<FieldWork>,
    frame: u32,
    /// Bind groups and dispatch sizes, made in `PrepareBindGroups`.
    ready: Vec<(BindGroup, [u32; 2])>,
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
            run_passes
                .in_set(RenderGraphSystems::Begin)
                // Within the diagnostics' frame, where they are recorded.
                .after(begin_diagnostics_frame),
        );
}

fn init_pipeline(
    mut commands: Commands,
    asset_server: Res<AssetServer>,
    pipeline_cache: Res<PipelineCache>,
    adapter: Res<RenderAdapter>,
    device: Res<RenderDevice>,
) {
    if super::support::unsupported(&adapter, &device).is_some() {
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
                (103, read()),
                (104, read()),
                (106, read()),
                (108, storage_buffer_sized(false, None)),
                (109, read()),
            ),
        ),
    );
    let pipeline = pipeline_cache.queue_compute_pipeline(ComputePipelineDescriptor {
        label: Some("grass field pass".into()),
        layout: vec![layout.clone()],
        shader: asset_server.load(FIELD_PASS_SHADER_PATH),
        shader_defs: vec![
            ShaderDefVal::UInt("MATERIAL_BIND_GROUP".into(), 0),
            ShaderDefVal::UInt("GRASS_WIND_GROUP".into(), 0),
            "FIELD_PASS".into(),
        ],
        entry_point: Some("main".into()),
        ..default()
    });
    commands.insert_resource(FieldPassPipeline { layout, pipeline });
}

fn extract_passes(
    fields: Extract<Query<&FieldSlots>>,
    winds: Extract<Option<Res<FieldWinds>>>,
    trample: Extract<Option<Res<FieldTrample>>>,
    mut passes: ResMut<FieldPasses>,
) {
    passes.frame = passes.frame.wrapping_add(1).max(1);
    passes.winds = winds.as_ref().zip(trample.as_ref()).map(|(w, t)| {
        [
            w.winds.id(),
            w.layers.id(),
            w.hashes.id(),
            w.count.id(),
            t.buffer.id(),
        ]
    });
    passes.fields = fields
        .iter()
        .filter(|slots| !slots.draws.is_empty())
        .map(|slots| FieldWork {
            ground: slots.ground.id(),
            instances: slots.instances.id(),
            draws: slots.draws.clone(),
        })
        .collect();
}

fn prepare_passes(
    mut passes: ResMut<FieldPasses>,
    pipeline: Option<Res<FieldPassPipeline>>,
    pipeline_cache: Res<PipelineCache>,
    buffers: Res<RenderAssets<GpuShaderBuffer>>,
    device: Res<RenderDevice>,
) {
    let passes = &mut *passes;
    passes.ready.clear();
    let (Some(pipeline), Some(shared)) = (pipeline, passes.winds) else {
        return;
    };
    let Some(shared) = shared
        .iter()
        .map(|id| buffers.get(*id))
        .collect::<Option<Vec<_>>>()
    else {
        return;
    };
    let layout = pipeline_cache.get_bind_group_layout(&pipeline.layout);
    for work in &passes.fields {
        let (Some(ground), Some(instances)) =
            (buffers.get(work.ground), buffers.get(work.instances))
        else {
            continue;
        };
        let count = work.draws.len().min(65_535);
        let mut list = Vec::with_capacity(16 + count * 16);
        for word in [passes.frame, count as u32, 0, 0] {
            list.extend(word.to_le_bytes());
        }
        let mut widest = 0;
        for draw in &work.draws[..count] {
            widest = widest.max(draw[2]);
            for word in *draw {
                list.extend(word.to_le_bytes());
            }
        }
        let list = device.create_buffer_with_data(&BufferInitDescriptor {
            label: Some("grass field pass list"),
            contents: &list,
            usage: BufferUsages::STORAGE,
        });
        let entries = [
            entry(100, &shared[0].buffer),
            entry(101, &shared[1].buffer),
            entry(102, &shared[2].buffer),
            entry(103, &shared[3].buffer),
            entry(104, &ground.buffer),
            entry(106, &shared[4].buffer),
            entry(108, &instances.buffer),
            entry(109, &list),
        ];
        let bind_group = device.create_bind_group("grass field pass", &layout, &entries);
        passes
            .ready
            .push((bind_group, [widest.div_ceil(WORKGROUP), count as u32]));
    }
}

#[allow(clippy::too_many_arguments)]
fn run_passes(
    passes: Res<FieldPasses>,
    pipeline: Option<Res<FieldPassPipeline>>,
    cull: Option<Res<FieldCullPipeline>>,
    draws: Res<FieldDraws>,
    pipeline_cache: Res<PipelineCache>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
    diagnostics: Option<Res<DiagnosticsRecorder>>,
) {
    if passes.ready.is_empty() {
        return;
    }
    let Some(compute) = pipeline.and_then(|p| pipeline_cache.get_compute_pipeline(p.pipeline))
    else {
        return;
    };
    let mut encoder = device.create_command_encoder(&Default::default());
    let span = diagnostics
        .as_ref()
        .map(|d| d.time_span(&mut encoder, "grass field pass"));
    {
        let mut pass = encoder.begin_compute_pass(&ComputePassDescriptor {
            label: Some("grass field pass"),
            timestamp_writes: None,
        });
        pass.set_pipeline(compute);
        for (bind_group, [x, y]) in &passes.ready {
            if *x == 0 || *y == 0 {
                continue;
            }
            pass.set_bind_group(0, bind_group, &[]);
            pass.dispatch_workgroups(*x, *y, 1);
        }
    }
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
    queue.submit([encoder.finish()]);
}
