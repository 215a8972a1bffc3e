//! The readback harness: the plugin's field pass and the field's vertex function run in
//! compute passes on a device of the test's own, over the buffers the plugin wrote, and
//! every pose, joint and made blade read back.

use std::borrow::Cow;

use super::drawn::{Drawn, MAX_JOINTS};
use super::shaders::{READBACK_WGSL, device, shader_module};
use crate::common::render_env;
use bevy::prelude::*;
use bevy::render::render_resource::encase::StorageBuffer;
use bevy::render::storage::ShaderBuffer;
use bevy_grass_wind::field::{
    FieldCameras, FieldChunks, FieldLayout, FieldSlots, FieldTrample, FieldWinds,
    GrassFieldMaterial, instance_bytes,
};
use bevy_grass_wind::grass_wind::gpu::FieldBlade;
use bevy_grass_wind::grass_wind::scatter::seed;
use bevy_grass_wind::shader::FIELD_PASS_WGSL;
use naga_oil::compose::ShaderDefValue;
use wgpu::util::DeviceExt;

/// The buffers the field pass reads the frame's winds and trample map from, as the
/// plugin wrote them at one tick: bindings 100, 101, 102, 103 and 106; and the winds
/// themselves, from which the plugin makes each chunk's layers (binding 101 of the field
/// pass: [`FieldWinds::local_layer_bytes`]).
#[derive(Clone)]
pub(crate) struct FrameBytes([Vec<u8>; 5], FieldWinds);

impl FrameBytes {
    /// The winds and the trample map `app` uploaded at its last tick.
    pub(crate) fn of(app: &App) -> Self {
        let world = app.world();
        let buffers = world.resource::<Assets<ShaderBuffer>>();
        let bytes = |handle: &Handle<ShaderBuffer>| -> Vec<u8> {
            let buffer = buffers.get(handle).expect("the plugin's buffer");
            buffer.data.clone().expect("a buffer the plugin wrote")
        };
        let winds = world.resource::<FieldWinds>();
        let trample = world.resource::<FieldTrample>();
        Self(
            [
                bytes(&winds.winds),
                bytes(&winds.layers),
                bytes(&winds.hashes),
                bytes(&winds.count),
                trample.buffer_bytes(),
            ],
            winds.clone(),
        )
    }
}

/// A GPU, the field pass's and the readback's pipelines, and the adapter's name.
pub(crate) struct Gpu {
    device: wgpu::Device,
    queue: wgpu::Queue,
    pass: wgpu::ComputePipeline,
    readback: wgpu::ComputePipeline,
    pub(crate) adapter: String,
}

impl Gpu {
    /// The GPU for `test`, or `None` when there is none here (said, or a failure where
    /// rendering is required).
    pub(crate) fn for_test(test: &str) -> Option<Self> {
        match Self::new() {
            Ok(gpu) => Some(gpu),
            Err(why) => {
                render_env::not_run(test, &why);
                None
            }
        }
    }

    fn new() -> Result<Self, String> {
        let (device, queue, adapter) = device()?;
        let group = ShaderDefValue::UInt(0);
        let pipeline = |label: &str, module: wgpu::naga::Module| {
            let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Naga(Cow::Owned(module)),
            });
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(label),
                layout: None,
                module: &shader,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        // The field pass as the plugin composes it (`field::pass`).
        let pass = pipeline(
            "field pass",
            shader_module(
                FIELD_PASS_WGSL,
                "field_pass.wgsl",
                &[
                    ("MATERIAL_BIND_GROUP", group),
                    ("GRASS_WIND_GROUP", group),
                    ("FIELD_PASS", ShaderDefValue::Bool(true)),
                ],
            ),
        );
        let readback = pipeline(
            "readback",
            shader_module(
                READBACK_WGSL,
                "readback.wgsl",
                &[("MATERIAL_BIND_GROUP", group)],
            ),
        );
        Ok(Self {
            device,
            queue,
            pass,
            readback,
            adapter,
        })
    }

    fn buffer(&self, label: &str, bytes: &[u8], usage: wgpu::BufferUsages) -> wgpu::Buffer {
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytes,
                usage,
            })
    }

    fn bind(
        &self,
        pipeline: &wgpu::ComputePipeline,
        bound: &[(u32, &wgpu::Buffer)],
    ) -> wgpu::BindGroup {
        let entries: Vec<wgpu::BindGroupEntry> = bound
            .iter()
            .map(|(binding, buffer)| wgpu::BindGroupEntry {
                binding: *binding,
                resource: buffer.as_entire_binding(),
            })
            .collect();
        self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        })
    }

    /// Every blade the field's shaders make and every joint they lay out, for every
    /// draw of every chunk, from the buffers the plugin wrote: the field pass run once,
    /// under the winds of the app's last tick.
    pub(crate) fn field_joints(&self, app: &App, field: Entity) -> Drawn {
        self.field_frames(app, field, &[FrameBytes::of(app)])
    }

    /// [`field_joints`](Self::field_joints) after the field pass has run one frame under
    /// each of `frames`' winds in turn: the previous joints are the next-to-last frame's.
    pub(crate) fn field_frames(&self, app: &App, field: Entity, frames: &[FrameBytes]) -> Drawn {
        let world = app.world();
        let layout = world.get::<FieldLayout>(field).expect("a built field");
        let chunks = world.get::<FieldChunks>(field).expect("a built field");
        let slots = world.get::<FieldSlots>(field).expect("the field's slots");
        let chunk = chunks.entities()[0];
        // A chunk has a mesh but no material of Bevy's: the field queues its items.
        assert!(
            world.get::<Mesh3d>(chunk).is_some()
                && world
                    .get::<MeshMaterial3d<GrassFieldMaterial>>(chunk)
                    .is_none(),
            "a chunk is queued by the field, not by Bevy's material queue"
        );
        let material = world
            .resource::<Assets<GrassFieldMaterial>>()
            .get(&layout.material)
            .expect("the field's material");
        let ext = &material.extension;
        // The material binds the field's slots and poses.
        assert_eq!(ext.slots, slots.slots);
        assert_eq!(ext.instances, slots.instances);
        // And the cameras of lower detail, as the plugin lists them.
        let table = world.resource::<FieldCameras>();
        assert_eq!(ext.cameras, table.buffer);
        let camera_bytes = FieldCameras::bytes(&table.cameras);
        let buffers = world.resource::<Assets<ShaderBuffer>>();
        let ground_bytes = buffers
            .get(&ext.ground)
            .and_then(|b| b.data.clone())
            .expect("the field's ground, as the plugin wrote it");
        assert_eq!(
            ground_bytes.len(),
            layout.gpu_bytes,
            "the field's GPU memory is its settings and ground"
        );
        // The buffer opens with the field's settings, as a storage buffer lays them out.
        let mut params = StorageBuffer::new(Vec::<u8>::new());
        params
            .write(&ext.params)
            .expect("the field's settings encode");
        let params = params.into_inner();
        assert_eq!(
            &ground_bytes[..params.len()],
            &params[..],
            "the settings lead the buffer"
        );
        let (cx, cz) = layout.spec.grid();
        let per_chunk = layout.spec.blades_per_chunk();
        let chunk_count = cx * cz;
        let count = (chunk_count * per_chunk) as usize;
        let storage = wgpu::BufferUsages::STORAGE;
        // Every chunk in the slot of its own number, every blade of it posed.
        // Then each slot's chunk seed, as the plugin's slot map has them.
        let field_key = seed::field_key(layout.spec.seed);
        let seeds = (0..chunk_count)
            .map(|c| seed::chunk_seed(seed::chunk_key(field_key, (c % cx, c / cx))));
        let slot_map: Vec<u8> = (0..chunk_count)
            .chain(seeds)
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let slot_buffer = self.buffer("slots", &slot_map, storage);
        let ground = self.buffer("ground", &ground_bytes, storage);
        let cameras = self.buffer("cameras", &camera_bytes, storage);
        let instances = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("instances"),
            size: (count.max(1) as u64) * instance_bytes(layout.spec.segments, layout.previous),
            usage: storage,
            mapped_at_creation: false,
        });
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
        let mut kept = Vec::new();
        for (frame, bytes) in frames.iter().enumerate() {
            let mut list = Vec::new();
            for word in [frame as u32 + 1, chunk_count, bytes.1.layer_count(), 0] {
                list.extend(word.to_le_bytes());
            }
            // Each chunk stays in its slot: from the second frame on, every blade of it
            // was posed there the frame before.
            let before = if frame == 0 { 0 } else { per_chunk };
            for c in 0..chunk_count {
                for word in [c, c, per_chunk, before] {
                    list.extend(word.to_le_bytes());
                }
            }
            let shared: Vec<wgpu::Buffer> = bytes
                .0
                .iter()
                .map(|b| self.buffer("frame", b, storage | wgpu::BufferUsages::UNIFORM))
                .collect();
            let list = self.buffer("pass list", &list, storage);
            // The frame's layers, then each chunk's from its center, as the plugin's
            // field pass binds them.
            let mut layers = bytes.1.local_layer_bytes(layout, 0..chunk_count);
            let frame_layers = bytes.1.layer_count() as usize * 32;
            assert_eq!(
                layers[..frame_layers],
                bytes.0[1][..frame_layers],
                "the pass's layers open with the frame's, as uploaded"
            );
            layers.resize(layers.len().max(32), 0);
            let layers = self.buffer("layers", &layers, storage);
            let bind_group = self.bind(
                &self.pass,
                &[
                    (100, &shared[0]),
                    (101, &layers),
                    (102, &shared[2]),
                    (103, &shared[3]),
                    (104, &ground),
                    (106, &shared[4]),
                    (108, &instances),
                    (109, &list),
                ],
            );
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            pass.set_pipeline(&self.pass);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.dispatch_workgroups(per_chunk.div_ceil(64), chunk_count, 1);
            drop(pass);
            kept.push((shared, list, layers));
        }
        // Distances up to past the farthest band's end.
        let p = &ext.params;
        let end = [p.lod_end, p.fade_end, p.shadow_end]
            .into_iter()
            .filter(|d| *d < f32::MAX)
            .fold(1.0f32, f32::max);
        let step = end * 1.1 / 15.0;
        let mut shape = Vec::new();
        for word in [count as u32, ext.params.segments, step.to_bits(), 0] {
            shape.extend(word.to_le_bytes());
        }
        let shape = self.buffer("shape", &shape, storage);
        // The joints of every draw, then its previous joints, its made blade, its scales.
        let joints_size = (count * MAX_JOINTS * 16) as u64;
        let size = 2 * joints_size + (count.max(1) * 77 * 16) as u64;
        let output = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("joints"),
            size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = self.bind(
            &self.readback,
            &[
                (0, &output),
                (1, &shape),
                (104, &ground),
                (107, &slot_buffer),
                (108, &instances),
                (110, &cameras),
            ],
        );
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            pass.set_pipeline(&self.readback);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.dispatch_workgroups(count.div_ceil(64) as u32, 1, 1);
        }
        encoder.copy_buffer_to_buffer(&output, 0, &readback, 0, size);
        self.queue.submit([encoder.finish()]);
        let slice = readback.slice(..);
        slice.map_async(wgpu::MapMode::Read, |r| r.expect("the joints map"));
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .expect("the GPU finishes");
        let data = slice.get_mapped_range();
        let vecs: Vec<Vec4> = data
            .chunks_exact(16)
            .map(|c| {
                let f = |k: usize| f32::from_le_bytes([c[k], c[k + 1], c[k + 2], c[k + 3]]);
                Vec4::new(f(0), f(4), f(8), f(12))
            })
            .collect();
        let n = count * MAX_JOINTS;
        Drawn {
            per_chunk,
            columns: cx,
            joints: vecs[..n].to_vec(),
            previous: vecs[n..2 * n].to_vec(),
            made: vecs[2 * n..2 * n + count * 3].to_vec(),
            scales: vecs[2 * n + count * 3..2 * n + count * 11].to_vec(),
            colors: vecs[2 * n + count * 11..2 * n + count * 44].to_vec(),
            edges: vecs[2 * n + count * 44..2 * n + count * 77].to_vec(),
            distances: std::array::from_fn(|k| k as f32 * step),
        }
    }
}

/// Asserts the GPU's made blade is the CPU's: each value within 1e-6 of itself (or of 1
/// for a value under 1; the ground enters through a grid read and a normal). Counts the
/// values equal bit for bit in `exact` (equal, out of all).
pub(crate) fn same_blade(gpu: &FieldBlade, cpu: &FieldBlade, exact: &mut (usize, usize)) {
    let pairs = [
        ("root.x", gpu.root.x, cpu.root.x),
        ("root.y", gpu.root.y, cpu.root.y),
        ("root.z", gpu.root.z, cpu.root.z),
        ("up.x", gpu.up.x, cpu.up.x),
        ("up.y", gpu.up.y, cpu.up.y),
        ("up.z", gpu.up.z, cpu.up.z),
        ("height", gpu.height, cpu.height),
        ("width", gpu.width, cpu.width),
        ("stiffness", gpu.stiffness, cpu.stiffness),
        ("exponent", gpu.exponent, cpu.exponent),
        ("shade", gpu.shade, cpu.shade),
    ];
    for (what, g, c) in pairs {
        exact.1 += 1;
        if g.to_bits() == c.to_bits() {
            exact.0 += 1;
        }
        assert!(
            (g - c).abs() <= 1e-6 * c.abs().max(1.0),
            "{what}: GPU {g}, CPU {c} (blade at {})",
            cpu.root
        );
    }
}
