//! The field cull, in the render world: once a frame, after the field pass, a compute
//! pass keeps, for each camera and each chunk in view of any, the blades that camera
//! draws: those that exist, that the camera's fade and level of detail keep, and whose
//! bound is in the camera's frustum, widened for the blades that cast shadows by as far
//! as the camera's lights may throw them (`reach::shadow_reach`). It writes them, compacted,
//! into the camera's share of [`FieldDrawn`](crate::field::FieldDrawn), and each chunk's
//! indirect draw for the camera (one blade's ribbon, an instance a kept blade) into the
//! draws' buffer, which `draw`'s render command draws from. Each range holds its casters
//! first, and a shadow map draws those of the camera it serves, from draws of its own: it
//! culls nothing of its own, so the cull's work does not grow with the cascades, a shadow
//! shows what the camera's LOD and fade keep, and no blade that casts none is laid out
//! in it. Its GPU time is "grass field cull" in Bevy's render diagnostics.

use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use bevy::render::mesh::allocator::MeshAllocator;
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_resource::binding_types::{
    storage_buffer_read_only_sized, storage_buffer_sized,
};
use bevy::render::render_resource::{
    BindGroupEntry, BindGroupLayoutDescriptor, BindGroupLayoutEntries, Buffer, BufferUsages,
    CachedComputePipelineId, ComputePass, PipelineCache, ShaderStages,
};
use bevy::render::renderer::{RenderDevice, RenderQueue};
use bevy::render::storage::GpuShaderBuffer;
use bevy::render::{ExtractSchedule, Render, RenderApp, RenderStartup, RenderSystems};

use super::cull_work::{FieldCullWork, extract_cull};
use super::draws::{ARGS_BYTES, FieldDraws, SLOT_DRAWS};
use super::kept::FieldGpuObjects;
use super::queue_field_compute_with;
use super::rows::{CameraRows, REJECTED, ViewItem, box_outside, camera_rows, nearest_first};
use crate::field::drawn::COUNTER_WORDS;
use crate::field::support::binding_limit;
use crate::shader::FIELD_CULL_SHADER_PATH;

/// The field cull's pipelines, made at start-up: its steps `count`, `place` and
/// `write`.
#[derive(Resource)]
pub(crate) struct FieldCullPipeline {
    layout: BindGroupLayoutDescriptor,
    pipelines: [CachedComputePipelineId; 3],
}

/// Adds the field cull to the render world, where there is one.
pub(crate) fn build(app: &mut App) {
    let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
        return;
    };
    render_app
        .init_resource::<FieldCullWork>()
        .init_resource::<FieldDraws>()
        .init_resource::<FieldGpuObjects>()
        .add_systems(RenderStartup, init_pipeline)
        .add_systems(ExtractSchedule, extract_cull)
        .add_systems(
            Render,
            (
                prepare_cull.in_set(RenderSystems::PrepareResources),
                bind_cull.in_set(RenderSystems::PrepareBindGroups),
            ),
        );
}

/// A test build of the cull, in the render world (inserted there before the first
/// frame): its `count` reserves half the blades it counts, so that a test sees `write`
/// keep within the room `place` gave, whatever `count` said. Not for games.
#[doc(hidden)]
#[derive(Resource, Clone, Copy, Debug, Default)]
pub struct FieldCullUndercount;

fn init_pipeline(
    mut commands: Commands,
    asset_server: Res<AssetServer>,
    pipeline_cache: Res<PipelineCache>,
    adapter: Res<bevy::render::renderer::RenderAdapter>,
    device: Res<RenderDevice>,
    undercount: Option<Res<FieldCullUndercount>>,
) {
    if crate::field::support::unsupported(&adapter, &device).is_some() {
        return;
    }
    let read = || storage_buffer_read_only_sized(false, None);
    let write = || storage_buffer_sized(false, None);
    let layout = BindGroupLayoutDescriptor::new(
        "grass field cull",
        &BindGroupLayoutEntries::with_indices(
            ShaderStages::COMPUTE,
            // Eight storage buffers: within WebGPU's default of 8 a stage
            // (`CULL_STORAGE_BUFFERS`).
            (
                (104, read()),
                (108, read()),
                (111, write()),
                (113, read()),
                (114, write()),
                (115, write()),
                (116, write()),
                (118, write()),
            ),
        ),
    );
    let shader = asset_server.load(FIELD_CULL_SHADER_PATH);
    let undercount: &[&'static str] = if undercount.is_some() {
        &["FIELD_CULL", "CULL_UNDERCOUNT"]
    } else {
        &["FIELD_CULL"]
    };
    let pipelines = ["count", "place", "write"].map(|step| {
        queue_field_compute_with(
            &pipeline_cache,
            shader.clone(),
            format!("grass field cull ({step})"),
            &layout,
            (undercount, step),
        )
    });
    commands.insert_resource(FieldCullPipeline { layout, pipelines });
}

#[allow(clippy::too_many_arguments)]
fn prepare_cull(
    work: Res<FieldCullWork>,
    mut draws: ResMut<FieldDraws>,
    views: Query<ViewItem>,
    allocator: Res<MeshAllocator>,
    buffers: Res<RenderAssets<GpuShaderBuffer>>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
    mut made: ResMut<FieldGpuObjects>,
) {
    let draws = &mut *draws;
    draws.views.clear();
    draws.chunks.clear();
    draws.pending.clear();
    draws.cameras.clear();
    draws.bases.clear();
    draws.rows = 0;
    let Some((_, counts, per_view, room)) = work.drawn else {
        draws.kept.sweep();
        return;
    };
    let rows = (!work.fields.is_empty())
        .then(|| camera_rows(views.iter(), room))
        .flatten();
    let Some(CameraRows {
        rows,
        cameras,
        shadows,
    }) = rows
    else {
        draws.kept.sweep();
        return;
    };
    for (i, main) in cameras.iter().enumerate() {
        draws.cameras.insert(*main, i as u32);
    }
    for (entity, row) in shadows {
        draws.views.insert(entity, (row, true));
    }
    draws.rows = rows.len() as u32;
    // Each view's nine vec4s: its planes, its eye, its sun, its detail.
    let mut view_words: Vec<u32> = Vec::with_capacity(rows.len() * 36);
    for (i, (entity, row)) in rows.iter().enumerate() {
        draws.views.insert(*entity, (i as u32, false));
        for v in row {
            view_words.extend(v.to_array().map(f32::to_bits));
        }
        let eye = row[6].truncate();
        let detail = work
            .details
            .iter()
            .find(|(at, _)| *at == eye)
            .map_or(1.0, |(_, d)| *d);
        view_words.extend([detail.to_bits(), 0, 0, 0]);
    }
    // Each field's draws start where the previous field's end; the draws' buffer is
    // held to the device's storage binding limit: a field past it is not culled (and
    // draws nothing), said once.
    let limit = binding_limit(Some(&device));
    let mut bases = HashMap::new();
    let mut stride = 0u32;
    for (entity, field) in &work.fields {
        let wide = u64::from(stride + SLOT_DRAWS * field.capacity) * rows.len() as u64 * ARGS_BYTES;
        if wide > limit {
            if draws.reported.insert(*entity) {
                warn!(
                    "GrassField on {entity}: the fields' draws would take {wide} bytes, past \
                     the adapter's storage binding limit of {limit} bytes; it is not drawn"
                );
            }
            continue;
        }
        bases.insert(*entity, stride);
        stride += SLOT_DRAWS * field.capacity;
    }
    draws.stride = stride;
    draws.bases.clone_from(&bases);
    let size = u64::from(stride) * rows.len() as u64 * ARGS_BYTES;
    draws.args.sized(
        &device,
        "grass field draws",
        size,
        BufferUsages::STORAGE | BufferUsages::INDIRECT | BufferUsages::COPY_SRC,
        &mut made,
    );
    for &(chunk, field, slot, level) in &work.chunks {
        if let Some(base) = bases.get(&field) {
            draws
                .chunks
                .insert(chunk, (base + slot * SLOT_DRAWS + level, field));
        }
    }
    // The counters start each frame at 0.
    draws.counts = buffers.get(counts).map(|c| c.buffer.clone());
    if let Some(counts) = &draws.counts {
        queue.write_buffer(counts, 0, &[0; 4 * COUNTER_WORDS]);
    }
    let eyes: Vec<Vec3> = rows.iter().map(|(_, row)| row[6].truncate()).collect();
    for (i, (entity, field)) in work.fields.iter().enumerate() {
        let Some(&base) = bases.get(entity) else {
            continue;
        };
        let mesh = |level: usize| -> [u32; 4] {
            let Some(id) = field.meshes[level] else {
                return [0, 0, 0, u32::from(field.casts && level == 0)];
            };
            match (
                allocator.mesh_index_slice(&id),
                allocator.mesh_vertex_slice(&id),
            ) {
                (Some(indices), Some(vertices)) => [
                    indices.range.end - indices.range.start,
                    indices.range.start,
                    vertices.range.start,
                    u32::from(field.casts && level == 0),
                ],
                _ => [0, 0, 0, u32::from(field.casts && level == 0)],
            }
        };
        let count = field.draws.len().min(65_535);
        let mut order = nearest_first(&field.centers[..count], &eyes);
        // A chunk whose box a view's frustum (widened for its casters) does not meet is
        // rejected for that view before any of its blades is read: its place in the
        // view's order has its top bit set.
        for (v, (_, row)) in rows.iter().enumerate() {
            for e in &mut order[v * count..(v + 1) * count] {
                let slot = field.draws[*e as usize][0];
                if let Some(&(center, half)) = field.boxes.get(&slot) {
                    let tallest = 2.0 * half.y;
                    let radius = tallest + field.widest;
                    if box_outside(row, (center, half), radius, field.casts.then_some(tallest)) {
                        *e |= REJECTED;
                    }
                }
            }
        }
        // In vec4s: the head (4), the entries, the views, the order.
        let views_at = 4 + count;
        let order_at = views_at + view_words.len() / 4;
        let header = [rows.len() as u32, per_view, base, stride];
        let mut list: Vec<u32> = Vec::with_capacity(4 * order_at + order.len() + 4);
        list.extend(header);
        list.extend(mesh(0));
        let far = mesh(1);
        list.extend([far[0], far[1], far[2], count as u32]);
        list.extend([(views_at - 4) as u32, (order_at - 4) as u32, 0, 0]);
        for draw in &field.draws[..count] {
            list.extend(draw);
        }
        list.extend(&view_words);
        list.extend(&order);
        list.resize(list.len().next_multiple_of(4), 0);
        let bytes: Vec<u8> = list.iter().flat_map(|w| w.to_le_bytes()).collect();
        let kept = draws.kept.of(*entity);
        kept.list.write(
            (&device, &queue),
            "grass field cull list",
            &bytes,
            &mut made,
        );
        kept.wanted.sized(
            &device,
            "grass field cull wanted",
            32 * (count.max(1) * rows.len()) as u64,
            BufferUsages::STORAGE,
            &mut made,
        );
        draws.pending.push(i);
    }
    draws.kept.sweep();
}

fn bind_cull(
    work: Res<FieldCullWork>,
    mut draws: ResMut<FieldDraws>,
    pipeline: Option<Res<FieldCullPipeline>>,
    pipeline_cache: Res<PipelineCache>,
    buffers: Res<RenderAssets<GpuShaderBuffer>>,
    device: Res<RenderDevice>,
    mut made: ResMut<FieldGpuObjects>,
) {
    let draws = &mut *draws;
    draws.ready.clear();
    draws.culled.clear();
    bind_fields(
        draws,
        &work,
        pipeline.as_deref(),
        (&pipeline_cache, &buffers),
        &device,
        &mut made,
    );
    // A chunk whose field's cull does not run this frame has no draw: its old one is
    // last frame's.
    let culled = std::mem::take(&mut draws.culled);
    draws.chunks.retain(|_, (_, field)| culled.contains(field));
    draws.culled = culled;
}

fn bind_fields(
    draws: &mut FieldDraws,
    work: &FieldCullWork,
    pipeline: Option<&FieldCullPipeline>,
    (pipeline_cache, buffers): (&PipelineCache, &RenderAssets<GpuShaderBuffer>),
    device: &RenderDevice,
    made: &mut FieldGpuObjects,
) {
    let (Some(pipeline), Some((drawn, counts, _, _))) = (pipeline, work.drawn) else {
        return;
    };
    if pipeline
        .pipelines
        .iter()
        .any(|p| pipeline_cache.get_compute_pipeline(*p).is_none())
    {
        return;
    }
    let (Some(drawn), Some(counts), Some(args)) = (
        buffers.get(drawn),
        buffers.get(counts),
        draws.args.get().cloned(),
    ) else {
        return;
    };
    let layout = pipeline_cache.get_bind_group_layout(&pipeline.layout);
    let rows = draws.rows;
    let (mut ready, mut culled) = (Vec::new(), Vec::new());
    for &i in &draws.pending {
        let (entity, field) = &work.fields[i];
        let (Some(ground), Some(instances), Some(marks)) = (
            buffers.get(field.ground),
            buffers.get(field.instances),
            buffers.get(field.marks),
        ) else {
            continue;
        };
        let kept = draws.kept.of(*entity);
        let (Some(list), Some(wanted)) = (kept.list.get().cloned(), kept.wanted.get().cloned())
        else {
            continue;
        };
        let entries = [
            (104, &ground.buffer),
            (108, &instances.buffer),
            (111, &drawn.buffer),
            (113, &list),
            (114, &counts.buffer),
            (115, &args),
            (116, &wanted),
            (118, &marks.buffer),
        ];
        let bind_group = kept
            .bind
            .get(device, "grass field cull", &layout, &entries, made);
        ready.push((bind_group, [field.draws.len().min(65_535) as u32, rows]));
        culled.push(*entity);
    }
    draws.ready = ready;
    draws.culled = culled;
}

/// A bind group entry of all of `buffer`.
pub(crate) fn entry(binding: u32, buffer: &Buffer) -> BindGroupEntry<'_> {
    BindGroupEntry {
        binding,
        resource: buffer.as_entire_binding(),
    }
}

/// Runs the field cull in `pass`, where its pipelines are ready: for each field, its
/// three steps in turn (each dispatch sees the one before's writes).
pub(crate) fn dispatch_cull(
    pass: &mut ComputePass,
    draws: &FieldDraws,
    pipeline: Option<&FieldCullPipeline>,
    pipeline_cache: &PipelineCache,
) {
    let Some(pipeline) = pipeline else {
        return;
    };
    let [Some(count), Some(place), Some(write)] = pipeline
        .pipelines
        .map(|p| pipeline_cache.get_compute_pipeline(p))
    else {
        return;
    };
    for (bind_group, [chunks, views]) in &draws.ready {
        if *chunks == 0 || *views == 0 {
            continue;
        }
        pass.set_bind_group(0, bind_group, &[]);
        pass.set_pipeline(count);
        pass.dispatch_workgroups(*chunks, *views, 1);
        pass.set_pipeline(place);
        pass.dispatch_workgroups(*views, 1, 1);
        pass.set_pipeline(write);
        pass.dispatch_workgroups(*chunks, *views, 1);
    }
}
