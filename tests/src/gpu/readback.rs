//! The readback harness: the plugin's field pass and the field's vertex function run in
//! compute passes on a device of the test's own, over the buffers the plugin wrote, and
//! every pose, joint and made blade read back.

use std::borrow::Cow;

use crate::common::render_env;
use bevy::prelude::*;
use bevy::render::render_resource::encase::StorageBuffer;
use bevy::render::storage::ShaderBuffer;
use bevy_grass_wind::field::{
    BladeId, FieldCameras, FieldChunks, FieldLayout, FieldMaterial, FieldSlots, FieldTrample,
    FieldWinds, INSTANCE_BYTES,
};
use bevy_grass_wind::grass_wind::gpu::FieldBlade;
use bevy_grass_wind::shader::{
    FIELD_COMMON_WGSL, FIELD_IMPORT_PATH, FIELD_PASS_WGSL, MODEL_IMPORT_PATH, MODEL_WGSL,
};
use naga_oil::compose::{
    ComposableModuleDescriptor, Composer, NagaModuleDescriptor, ShaderDefValue,
};
use wgpu::util::DeviceExt;

/// Joints a blade may have in the output: 32 segments and the root.
pub(crate) const MAX_JOINTS: usize = 33;

/// The readback pass: each invocation is one draw of one chunk (every chunk of the
/// field in its own slot, every draw of a chunk, as the chunk meshes name them). It lays
/// out the blade's ribbon with the field's own `field_vertex`, from the pose the field
/// pass made, and writes each joint (the middle of its two ribbon vertices) now and in
/// the previous frame, the blade the shader made (three `vec4`s: root and H, up and
/// width, k, p, shade and whether it exists), each joint's colour, and the scale the field's
/// `field_blade_scale` gives its width at 16 distances from its root (0, z, 2z, … with z
/// the bits of `shape.z`), at the near level then the far one (eight `vec4`s), and each
/// joint's half edge (from the middle of the ribbon to its second vertex) with the dot
/// of the two vertices' normals.
const READBACK_WGSL: &str = r#"
#import bevy_grass_wind::field::{field_vertex, field_blade_scale, make_blade, field_data}

// The joints, 33 a draw, then the previous joints, 33 a draw, then the made blades, 3 a
// draw, then the scales, 8 a draw, then the joints' colours, 33 a draw, then their half
// edges and normals' dots, 33 a draw (one buffer: a stage may bind only 8 storage
// buffers).
@group(0) @binding(0) var<storage, read_write> joints: array<vec4<f32>>;
// x: the draws (chunks × draws a chunk), y: the field's segments, z: the distances' step.
@group(0) @binding(1) var<storage, read> shape: vec4<u32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= shape.x {
        return;
    }
    let field = field_data.params;
    let chunk = i / field.per_chunk;
    let index = i % field.per_chunk;
    let m = make_blade(vec2<u32>(chunk % field.columns, chunk / field.columns), index);
    let b = m.blade;
    let made = shape.x * 66u + i * 3u;
    joints[made] = vec4<f32>(b.root, b.height);
    joints[made + 1u] = vec4<f32>(b.up, b.width);
    joints[made + 2u] = vec4<f32>(b.stiffness, b.exponent, b.shade, f32(m.exists));
    for (var q = 0u; q < 8u; q++) {
        var v: vec4<f32>;
        for (var c = 0u; c < 4u; c++) {
            let d = f32((q % 4u) * 4u + c) * bitcast<f32>(shape.z);
            v[c] = field_blade_scale(d, q / 4u, index, m.key);
        }
        joints[shape.x * 69u + i * 8u + q] = v;
    }
    // Seen from its own root: drawn in full at the near level.
    for (var j = 0u; j <= shape.y; j++) {
        let a = field_vertex(chunk, vec3<f32>(f32(index), f32(2u * j), 0.0), true, b.root);
        let c = field_vertex(chunk, vec3<f32>(f32(index), f32(2u * j + 1u), 0.0), true, b.root);
        joints[i * 33u + j] = vec4<f32>(0.5 * (a.offset + c.offset), f32(a.exists));
        joints[shape.x * 77u + i * 33u + j] = a.color;
        joints[shape.x * 110u + i * 33u + j] = vec4<f32>(0.5 * (c.position - a.position), dot(a.normal, c.normal));
        joints[(shape.x + i) * 33u + j] = vec4<f32>(0.5 * (a.previous_offset + c.previous_offset), f32(a.exists));
    }
}
"#;

/// What the GPU made and drew for every draw of every chunk of a field.
pub(crate) struct Drawn {
    per_chunk: u32,
    columns: u32,
    /// `MAX_JOINTS` a draw; `w` 1 where the blade exists.
    joints: Vec<Vec4>,
    /// The same, under the previous frame's winds.
    previous: Vec<Vec4>,
    /// Three a draw, as `READBACK_WGSL` writes them.
    made: Vec<Vec4>,
    /// Eight a draw: the width's scale at each of `distances`, near level then far.
    scales: Vec<Vec4>,
    /// The distances from the root the scales were taken at.
    pub(crate) distances: [f32; 16],
    /// `MAX_JOINTS` a draw: the colour the shader gives each joint (before lighting).
    colors: Vec<Vec4>,
    /// `MAX_JOINTS` a draw: each joint's half edge and its normals' dot.
    edges: Vec<Vec4>,
}

impl Drawn {
    fn draw(&self, id: BladeId) -> usize {
        ((id.cell.0 + id.cell.1 * self.columns) * self.per_chunk + id.index) as usize
    }

    /// Draw `k`'s joints relative to its root, as the shader lays them out.
    fn joints_of(joints: &[Vec4], k: usize) -> Option<Vec<Vec3>> {
        let joints = joints.get(k * MAX_JOINTS..(k + 1) * MAX_JOINTS)?;
        (joints[0].w == 1.0).then(|| joints.iter().map(|j| j.xyz()).collect())
    }

    /// Draw `k`'s root, as the shader made it.
    fn root_of(&self, k: usize) -> Vec3 {
        self.made[3 * k].xyz()
    }

    /// The joints the GPU drew blade `id` through, if it drew it: its root plus
    /// [`offsets`](Self::offsets), as the vertex shader adds them.
    pub(crate) fn joints(&self, id: BladeId) -> Option<Vec<Vec3>> {
        let k = self.draw(id);
        let root = self.root_of(k);
        Some(
            Self::joints_of(&self.joints, k)?
                .into_iter()
                .map(|j| root + j)
                .collect(),
        )
    }

    /// The joints the GPU drew blade `id` through relative to its root (the spine before
    /// its f32 world position is added), if it drew it.
    pub(crate) fn offsets(&self, id: BladeId) -> Option<Vec<Vec3>> {
        Self::joints_of(&self.joints, self.draw(id))
    }

    /// Where the GPU says blade `id`'s joints were the frame before (the motion vectors').
    pub(crate) fn previous(&self, id: BladeId) -> Option<Vec<Vec3>> {
        let k = self.draw(id);
        let root = self.root_of(k);
        Some(
            Self::joints_of(&self.previous, k)?
                .into_iter()
                .map(|j| root + j)
                .collect(),
        )
    }

    /// The blade the GPU made for draw `id`, if it exists there.
    pub(crate) fn blade(&self, id: BladeId) -> Option<FieldBlade> {
        let k = self.draw(id);
        let m = self.made.get(3 * k..3 * k + 3)?;
        (m[2].w == 1.0).then(|| FieldBlade {
            root: m[0].xyz(),
            up: m[1].xyz(),
            yaw: 0.0,
            height: m[0].w,
            width: m[1].w,
            stiffness: m[2].x,
            exponent: m[2].y,
            shade: m[2].z,
        })
    }

    /// The scale of blade `id`'s width the shader gives at `level` (0 near, 1 far) seen
    /// from each of [`distances`](Self::distances).
    pub(crate) fn scales(&self, id: BladeId, level: u32) -> [f32; 16] {
        let k = self.draw(id) * 8 + level as usize * 4;
        let mut out = [0.0; 16];
        for (q, v) in self.scales[k..k + 4].iter().enumerate() {
            out[4 * q..4 * q + 4].copy_from_slice(&v.to_array());
        }
        out
    }

    /// The colour the shader gave each joint of blade `id` (its shade included).
    /// Each joint's half edge (xyz) and the dot of its two vertices' normals (w).
    pub(crate) fn edges(&self, id: BladeId) -> &[Vec4] {
        let k = self.draw(id) * MAX_JOINTS;
        &self.edges[k..k + MAX_JOINTS]
    }

    pub(crate) fn colors(&self, id: BladeId) -> &[Vec4] {
        let k = self.draw(id) * MAX_JOINTS;
        &self.colors[k..k + MAX_JOINTS]
    }

    /// Every draw the GPU made a blade for.
    pub(crate) fn ids(&self) -> Vec<BladeId> {
        let draws = self.made.len() / 3;
        (0..draws as u32)
            .map(|k| {
                let chunk = k / self.per_chunk;
                BladeId {
                    cell: (chunk % self.columns, chunk / self.columns),
                    index: k % self.per_chunk,
                }
            })
            .filter(|&id| self.blade(id).is_some())
            .collect()
    }
}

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

/// The device of the machine's first adapter, or why there is none.
fn device() -> Result<(wgpu::Device, wgpu::Queue, String), String> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter =
        bevy::tasks::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
            .map_err(|e| format!("no GPU adapter: {e}"))?;
    let name = adapter.get_info().name;
    let (device, queue) =
        bevy::tasks::block_on(adapter.request_device(&wgpu::DeviceDescriptor::default()))
            .map_err(|e| format!("no device on {name}: {e}"))?;
    Ok((device, queue, name))
}

/// `source` with the model and the field's module imported into it by name, as the
/// plugin's shaders import them, with the shader defs `defs` (every bind group at 0).
fn shader_module(source: &str, path: &str, defs: &[(&str, ShaderDefValue)]) -> wgpu::naga::Module {
    let defs = || {
        defs.iter()
            .map(|(name, value)| ((*name).to_owned(), *value))
            .collect()
    };
    let mut composer = Composer::default();
    for (module, file, name) in [
        (MODEL_WGSL, "model.wgsl", MODEL_IMPORT_PATH),
        (FIELD_COMMON_WGSL, "field_common.wgsl", FIELD_IMPORT_PATH),
    ] {
        let added = composer.add_composable_module(ComposableModuleDescriptor {
            source: module,
            file_path: file,
            as_name: Some(name.to_owned()),
            shader_defs: defs(),
            ..Default::default()
        });
        if let Err(e) = added {
            panic!("{file}: {}", e.emit_to_string(&composer));
        }
    }
    let made = composer.make_naga_module(NagaModuleDescriptor {
        source,
        file_path: path,
        shader_defs: defs(),
        ..Default::default()
    });
    made.unwrap_or_else(|e| panic!("{path}: {}", e.emit_to_string(&composer)))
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
        let material = world
            .get::<MeshMaterial3d<FieldMaterial>>(chunk)
            .expect("a chunk's material");
        assert_eq!(
            material.0, layout.material,
            "chunks draw with the field's material"
        );
        let material = world
            .resource::<Assets<FieldMaterial>>()
            .get(&material.0)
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
        let slot_map: Vec<u8> = (0..chunk_count).flat_map(|c| c.to_le_bytes()).collect();
        let slot_buffer = self.buffer("slots", &slot_map, storage);
        let ground = self.buffer("ground", &ground_bytes, storage);
        let cameras = self.buffer("cameras", &camera_bytes, storage);
        let instances = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("instances"),
            size: (count.max(1) as u64) * INSTANCE_BYTES,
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
                .map(|b| self.buffer("frame", b, storage))
                .collect();
            let list = self.buffer("pass list", &list, storage);
            // The frame's layers, then each chunk's from its centre, as the plugin's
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
