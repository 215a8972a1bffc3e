//! GPU fields read back through the plugin's own path: the wind buffers `upload_winds`
//! wrote, each field's blade buffer and settings from its material, and the shader
//! function the field draws with (`field_vertex` of `bevy_grass_wind::field`), run in a
//! compute pass. No CPU blade stands anywhere: every joint of every field blade (1 to 32
//! segments, all three curves, on slopes, under a wind with spatial waves, a radial local
//! wind and a box wind) is held to the oracle crate (MODEL.md's formulas in f64, the
//! hash computed, no table) within 1e-4 · H, at t = 0, 1.25, 86,400 and 10⁷ s. The
//! anchors' CPU twins are held to the same readback, before and after their field moves.
//!
//! It runs on whatever Vulkan driver the machine has (in CI the software one,
//! lavapipe). Without one the test says it did not run; with
//! `GRASS_WIND_REQUIRE_RENDER=1` (which `.ci/run` sets) that is a failure.

use std::borrow::Cow;

use crate::common::oracle;
use crate::common::render_env;
use bevy::prelude::*;
use bevy::render::render_resource::encase::StorageBuffer;
use bevy::render::storage::ShaderBuffer;
use bevy_grass_wind::field::{
    BladeId, FieldBladeAnchor, FieldChunks, FieldCurve, FieldLayout, FieldMaterial, FieldTrample,
    FieldWinds, GrassField, HeightFn,
};
use bevy_grass_wind::grass_wind::gpu::FieldBlade;
use bevy_grass_wind::grass_wind::scatter::FieldSpec;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::shader::{
    FIELD_COMMON_WGSL, FIELD_IMPORT_PATH, MODEL_IMPORT_PATH, MODEL_WGSL,
};
use naga_oil::compose::{
    ComposableModuleDescriptor, Composer, NagaModuleDescriptor, ShaderDefValue,
};
use wgpu::util::DeviceExt;

/// Joints a blade may have in the output: 32 segments and the root.
pub(crate) const MAX_JOINTS: usize = 33;

/// The compute pass: each invocation lays out one blade's ribbon with the field's own
/// `field_vertex`, and writes each joint as the middle of its two ribbon vertices.
/// Each invocation is one draw of one chunk (every chunk of the field, every draw of a
/// chunk, as the chunk meshes name them): it writes the blade the shader made (three
/// `vec4`s: root and H, up and width, k, p, shade and whether it exists) and each joint.
const READBACK_WGSL: &str = r#"
#import bevy_grass_wind::field::{field_vertex, make_blade, field_data}

// The joints, 33 a draw, then the made blades, 3 a draw (one buffer: a stage may bind
// only 8 storage buffers).
@group(0) @binding(0) var<storage, read_write> joints: array<vec4<f32>>;
// x: the draws (chunks × draws a chunk), y: the field's segments.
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
    let made = shape.x * 33u + i * 3u;
    joints[made] = vec4<f32>(b.root, b.height);
    joints[made + 1u] = vec4<f32>(b.up, b.width);
    joints[made + 2u] = vec4<f32>(b.stiffness, b.exponent, b.shade, f32(m.exists));
    for (var j = 0u; j <= shape.y; j++) {
        let a = field_vertex(chunk, vec3<f32>(f32(index), f32(2u * j), 0.0));
        let c = field_vertex(chunk, vec3<f32>(f32(index), f32(2u * j + 1u), 0.0));
        joints[i * 33u + j] = vec4<f32>(0.5 * (a.position + c.position), f32(a.exists));
    }
}
"#;

/// What the GPU made and drew for every draw of every chunk of a field.
pub(crate) struct Drawn {
    per_chunk: u32,
    columns: u32,
    /// `MAX_JOINTS` a draw; `w` 1 where the blade exists.
    joints: Vec<Vec4>,
    /// Three a draw, as `READBACK_WGSL` writes them.
    made: Vec<Vec4>,
}

impl Drawn {
    fn draw(&self, id: BladeId) -> usize {
        ((id.cell.0 + id.cell.1 * self.columns) * self.per_chunk + id.index) as usize
    }

    /// The joints the GPU drew blade `id` through, if it drew it.
    pub(crate) fn joints(&self, id: BladeId) -> Option<Vec<Vec3>> {
        let k = self.draw(id);
        let joints = self.joints.get(k * MAX_JOINTS..(k + 1) * MAX_JOINTS)?;
        (joints[0].w == 1.0).then(|| joints.iter().map(|j| j.xyz()).collect())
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

/// The compute shader, the model and the field's module imported into it by name as
/// the field's vertex shader imports them, the material's bind group at 0.
fn shader_module() -> wgpu::naga::Module {
    let defs = || {
        [("MATERIAL_BIND_GROUP".to_owned(), ShaderDefValue::UInt(0))]
            .into_iter()
            .collect()
    };
    let mut composer = Composer::default();
    for (source, path, name) in [
        (MODEL_WGSL, "model.wgsl", MODEL_IMPORT_PATH),
        (FIELD_COMMON_WGSL, "field_common.wgsl", FIELD_IMPORT_PATH),
    ] {
        let added = composer.add_composable_module(ComposableModuleDescriptor {
            source,
            file_path: path,
            as_name: Some(name.to_owned()),
            shader_defs: defs(),
            ..Default::default()
        });
        if let Err(e) = added {
            panic!("{path}: {}", e.emit_to_string(&composer));
        }
    }
    let made = composer.make_naga_module(NagaModuleDescriptor {
        source: READBACK_WGSL,
        file_path: "readback.wgsl",
        shader_defs: defs(),
        ..Default::default()
    });
    made.unwrap_or_else(|e| panic!("readback.wgsl: {}", e.emit_to_string(&composer)))
}

/// A GPU, the readback pipeline, and the adapter's name.
pub(crate) struct Gpu {
    device: wgpu::Device,
    queue: wgpu::Queue,
    pipeline: wgpu::ComputePipeline,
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
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("readback"),
            source: wgpu::ShaderSource::Naga(Cow::Owned(shader_module())),
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("readback"),
            layout: None,
            module: &shader,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        Ok(Self {
            device,
            queue,
            pipeline,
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

    /// Every blade the field's shader makes and every joint it lays out, for every draw
    /// of every chunk, from the buffers the plugin wrote.
    pub(crate) fn field_joints(&self, app: &App, field: Entity) -> Drawn {
        let world = app.world();
        let buffers = world.resource::<Assets<ShaderBuffer>>();
        let bytes = |handle: &Handle<ShaderBuffer>| -> Vec<u8> {
            let buffer = buffers.get(handle).expect("the plugin's buffer");
            buffer.data.clone().expect("a buffer the plugin wrote")
        };
        let layout = world.get::<FieldLayout>(field).expect("a built field");
        let chunks = world.get::<FieldChunks>(field).expect("a built field");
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
        let winds = world.resource::<FieldWinds>();
        // The material binds the shared wind buffers the plugin uploads each tick, and
        // the trample map's.
        assert_eq!(ext.winds, winds.winds);
        assert_eq!(ext.hashes, winds.hashes);
        let trample = world.resource::<FieldTrample>();
        assert_eq!(ext.trample, trample.buffer);
        let (cx, cz) = layout.spec.grid();
        let per_chunk = layout.spec.blades_per_chunk();
        let count = (cx * cz * per_chunk) as usize;
        let ground_bytes = bytes(&ext.ground);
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
        let mut shape = Vec::new();
        for word in [count as u32, ext.params.segments, 0, 0] {
            shape.extend(word.to_le_bytes());
        }
        // The joints of every draw, then its made blade.
        let out_size = (count * MAX_JOINTS * 16) as u64;
        let made_size = (count.max(1) * 3 * 16) as u64;
        let output = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("joints"),
            size: out_size + made_size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: out_size + made_size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let storage = wgpu::BufferUsages::STORAGE;
        let bound = [
            (1, self.buffer("shape", &shape, storage)),
            (100, self.buffer("winds", &bytes(&ext.winds), storage)),
            (101, self.buffer("layers", &bytes(&ext.layers), storage)),
            (102, self.buffer("hashes", &bytes(&ext.hashes), storage)),
            (
                103,
                self.buffer("wind count", &bytes(&ext.wind_count), storage),
            ),
            (104, self.buffer("ground", &ground_bytes, storage)),
            (
                106,
                self.buffer("trample", &trample.buffer_bytes(), storage),
            ),
        ];
        let mut entries = vec![wgpu::BindGroupEntry {
            binding: 0,
            resource: output.as_entire_binding(),
        }];
        entries.extend(bound.iter().map(|(binding, buffer)| wgpu::BindGroupEntry {
            binding: *binding,
            resource: buffer.as_entire_binding(),
        }));
        let bind_group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("readback"),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.dispatch_workgroups(count.div_ceil(64) as u32, 1, 1);
        }
        encoder.copy_buffer_to_buffer(&output, 0, &readback, 0, out_size + made_size);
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
        let joints_end = count * MAX_JOINTS;
        Drawn {
            per_chunk,
            columns: cx,
            joints: vecs[..joints_end].to_vec(),
            made: vecs[out_size as usize / 16..out_size as usize / 16 + count * 3].to_vec(),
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

/// The winds of the test: a global wind with spatial waves, a walker's radial sphere
/// and a fan's box; as the plugin's components, and as the oracle's.
pub(crate) fn winds() -> Vec<(Wind, Vec3, oracle::ModelWind)> {
    let direction = Vec3::new(1.0, 0.0, 0.35);
    let walker = Vec3::new(4.0, 0.0, -3.0);
    let fan = Vec3::new(-12.0, 0.0, 10.0);
    let v = crate::common::oracle_point;
    vec![
        (
            Wind::default()
                .with_direction(direction)
                .with_wave_speed(6.0),
            Vec3::ZERO,
            oracle::ModelWind {
                direction: v(direction),
                wave_speed: 6.0,
                ..oracle::ModelWind::default()
            },
        ),
        (
            Wind::steady(0.9).with_region(WindRegion::sphere(6.0, 2.5).radial()),
            walker,
            oracle::ModelWind {
                mean: 0.9,
                layers: vec![],
                origin: v(walker),
                region: Some(oracle::ModelRegion {
                    shape: oracle::ModelShape::Sphere(6.0),
                    falloff: 2.5,
                    radial: true,
                }),
                ..oracle::ModelWind::default()
            },
        ),
        (
            Wind::steady(0.7)
                .with_direction(Vec3::Z)
                .with_strength(0.8)
                .with_region(WindRegion::cuboid(Vec3::new(8.0, 3.0, 5.0), 1.5)),
            fan,
            oracle::ModelWind {
                direction: [0.0, 0.0, 1.0],
                strength: 0.8,
                mean: 0.7,
                layers: vec![],
                origin: v(fan),
                region: Some(oracle::ModelRegion {
                    shape: oracle::ModelShape::Box([8.0, 3.0, 5.0]),
                    falloff: 1.5,
                    radial: false,
                }),
                ..oracle::ModelWind::default()
            },
        ),
    ]
}

/// Small fields far apart (80 m, where the waves' felt times span 13 s), with 1 to 32
/// segments and every curve, on sloped ground, two of them under the local winds.
fn fields() -> Vec<(GrassField, Vec3)> {
    let places = [
        Vec3::new(4.0, 0.0, -3.0),
        Vec3::new(-12.0, 1.0, 10.0),
        Vec3::new(40.0, -2.0, 30.0),
        Vec3::new(-40.0, 0.5, -30.0),
        Vec3::new(25.0, 0.0, -35.0),
        Vec3::new(-30.0, 3.0, 38.0),
    ];
    let segments = [1, 32, 7, 2, 13, 4];
    let curves = [
        FieldCurve::Linear,
        FieldCurve::Power,
        FieldCurve::PowerPlusLinear,
    ];
    places
        .iter()
        .zip(segments)
        .enumerate()
        .map(|(i, (&place, segments))| {
            let field = GrassField {
                spec: FieldSpec {
                    half_extents: Vec2::new(5.0, 4.0),
                    density: 6.0,
                    seed: 100 + i as u64,
                    segments,
                    height: 0.2..1.8,
                    width: 0.01..0.08,
                    stiffness: 0.05..1.0,
                    exponent: 0.5..4.0,
                    chunk_size: 10.0,
                    follow_normal: true,
                    ..FieldSpec::default()
                },
                curve: curves[i % 3],
                // Slopes of up to about 0.5 rad.
                heights: Some(HeightFn::new(|p: Vec2| 0.4 * p.x + 0.6 * (0.5 * p.y).sin())),
                ..GrassField::default()
            };
            (field, place)
        })
        .collect()
}

/// The test's fields under its winds, built at `t`, with no CPU blade but the anchors.
fn field_app(t: f64) -> (App, Vec<Entity>) {
    let mut app = crate::field::windless_app(t, ());
    for (wind, at, _) in winds() {
        app.world_mut()
            .spawn((wind, Transform::from_translation(at)));
    }
    let fields = fields()
        .into_iter()
        .map(|(field, at)| {
            app.world_mut()
                .spawn((field, Transform::from_translation(at)))
                .id()
        })
        .collect();
    app.update();
    (app, fields)
}

/// Every joint the oracle gives blade `blade` of a field of `segments` and `curve` at `t`.
fn oracle_joints(
    winds: &[oracle::ModelWind],
    blade: &FieldBlade,
    segments: u32,
    curve: FieldCurve,
    t: f64,
) -> Vec<Vec3> {
    let v = crate::common::oracle_point;
    let root = v(blade.root);
    let w = oracle::wind_sum(winds, root, t);
    let influence = crate::common::influence_curve(curve.with_exponent(blade.exponent));
    oracle::joints_3d(
        root,
        v(blade.up),
        f64::from(blade.height),
        segments,
        &*influence,
        f64::from(blade.stiffness),
        w,
    )
    .into_iter()
    .map(crate::common::from_oracle)
    .collect()
}

#[test]
fn every_drawn_joint_is_the_model_with_no_cpu_blade_anywhere() {
    let Some(gpu) = Gpu::for_test("gpu::every_drawn_joint_is_the_model_with_no_cpu_blade_anywhere")
    else {
        return;
    };
    let models: Vec<oracle::ModelWind> = winds().into_iter().map(|(_, _, w)| w).collect();
    for t in [0.0, 1.25, 86_400.0, 1e7] {
        let (mut app, fields) = field_app(t);
        let world = app.world_mut();
        let cpu_blades = world
            .query_filtered::<(), With<Blade>>()
            .iter(world)
            .count();
        assert_eq!(cpu_blades, 0, "no CPU blade stretches the tables");
        let world = app.world();
        assert_eq!(world.resource::<WindFrame>().time(), t);
        let (mut worst, mut blades, mut bent) = (0.0f32, 0, 0);
        let mut exact = (0usize, 0usize);
        for &field in &fields {
            let spec = world.get::<GrassField>(field).expect("a field");
            let (segments, curve) = (spec.spec.segments, spec.curve);
            let layout = world.get::<FieldLayout>(field).expect("built");
            let data = layout.blades();
            assert!(data.len() > 100, "{} blades", data.len());
            let drawn = gpu.field_joints(&app, field);
            // The GPU makes the blades the CPU makes, and no other.
            let ids: Vec<BladeId> = data.iter().map(|(id, _)| *id).collect();
            assert_eq!(drawn.ids(), ids, "the GPU's blades are the CPU's");
            for (id, blade) in &data {
                let made = drawn.blade(*id).expect("made");
                same_blade(&made, blade, &mut exact);
            }
            for (id, blade) in &data {
                let k = id;
                let drawn = drawn.joints(*id).expect("drawn");
                let want = oracle_joints(&models, blade, segments, curve, t);
                let h = blade.height;
                // Bent: the tip more than 2.5° off the blade's axis.
                if (want[segments as usize] - want[0])
                    .normalize()
                    .dot(blade.up)
                    < 0.999
                {
                    bent += 1;
                }
                for (i, want) in want.iter().enumerate() {
                    let got = drawn[i];
                    let error = (got - *want).length() / h;
                    worst = worst.max(error);
                    assert!(
                        error <= 1e-4,
                        "t = {t}, field of {segments} segments at {}, blade {k:?} at {}, joint {i}: \
                         drawn {got}, model {want}, {error:e} · H",
                        world
                            .get::<GlobalTransform>(field)
                            .expect("placed")
                            .translation(),
                        blade.root,
                    );
                }
            }
            blades += data.len();
        }
        // The test means something only if the blades really bend.
        assert!(bent > blades / 2, "t = {t}: {bent} of {blades} blades bent");
        eprintln!(
            "t = {t}: worst drawn joint {worst:e} · H from the model over {blades} blades on {}; \
             made blades: {} of {} values bit for bit the CPU's, the rest within 1e-6",
            gpu.adapter, exact.0, exact.1
        );
    }
}

#[test]
fn an_anchor_is_where_its_blade_is_drawn_before_and_after_its_field_moves() {
    let Some(gpu) = Gpu::for_test(
        "gpu::an_anchor_is_where_its_blade_is_drawn_before_and_after_its_field_moves",
    ) else {
        return;
    };
    let (mut app, fields) = field_app(1.25);
    let field = fields[2];
    let ids: Vec<BladeId> = {
        let layout = app.world().get::<FieldLayout>(field).expect("built");
        let all = layout.blades();
        [0, 17, 101].map(|k| all[k].0).to_vec()
    };
    let anchors: Vec<(Entity, BladeId)> = ids
        .into_iter()
        .map(|id| {
            let anchor = app.world_mut().spawn(FieldBladeAnchor::new(field, id)).id();
            (anchor, id)
        })
        .collect();
    let check = |app: &App, what: &str| {
        let world = app.world();
        let drawn = gpu.field_joints(app, field);
        let layout = world.get::<FieldLayout>(field).expect("built");
        for &(anchor, id) in &anchors {
            let pose = world.get::<BladePose>(anchor).expect("the twin's pose");
            let h = layout.blade(id).expect("a blade").height;
            assert_eq!(pose.joints().len(), layout.spec.segments as usize + 1);
            let joints = drawn.joints(id).expect("drawn");
            for (i, twin) in pose.joints().iter().enumerate() {
                let got = joints[i];
                let error = (got - *twin).length() / h;
                assert!(
                    error <= 1e-4,
                    "{what}: blade {id:?}, joint {i}: drawn {got}, anchor {twin}, {error:e} · H"
                );
            }
        }
        layout.blade(anchors[0].1).expect("a blade").root
    };
    // The twins take their blades this tick and are posed the next.
    app.update();
    let before = check(&app, "in place");
    app.world_mut()
        .get_mut::<Transform>(field)
        .expect("placed")
        .translation += Vec3::new(-6.0, 0.5, 9.0);
    app.update();
    app.update();
    let after = check(&app, "moved");
    assert!(
        (after - before - Vec3::new(-6.0, 0.5, 9.0)).xz().length() < 1e-3,
        "the field moved its blade from {before} to {after}"
    );
}

#[test]
fn a_felt_time_beyond_the_table_is_held_alike_on_the_cpu_and_the_gpu() {
    let Some(gpu) =
        Gpu::for_test("gpu::a_felt_time_beyond_the_table_is_held_alike_on_the_cpu_and_the_gpu")
    else {
        return;
    };
    // A wave of 1 mm/s over a field 80 m long: 80,000 s of felt time, 100,000 steps of
    // 0.8 s and 533,334 of 0.15 s, more than a table holds. The short layer weighs
    // most, so a wrong lookup past its table's edge shows.
    let mut app = crate::field::windless_app(500.0, ());
    app.world_mut().spawn(
        Wind::default()
            .with_wave_speed(0.001)
            .with_noise(WindNoise {
                layers: vec![
                    NoiseLayer::new(0.2, 0.8).expect("a layer"),
                    NoiseLayer::new(0.8, 0.15).expect("a layer"),
                ],
            }),
    );
    let field = app
        .world_mut()
        .spawn(GrassField {
            spec: FieldSpec {
                half_extents: Vec2::new(40.0, 1.0),
                density: 2.0,
                segments: 5,
                chunk_size: 80.0,
                ..FieldSpec::default()
            },
            ..GrassField::default()
        })
        .id();
    app.update();
    let blades = app
        .world()
        .get::<FieldLayout>(field)
        .expect("built")
        .blades();
    let count = blades.len();
    let anchors: Vec<Entity> = blades
        .iter()
        .map(|(id, _)| {
            app.world_mut()
                .spawn(FieldBladeAnchor::new(field, *id))
                .id()
        })
        .collect();
    app.update();
    app.update();
    let world = app.world();
    let held: Vec<_> = world
        .resource::<WindFrame>()
        .winds()
        .iter()
        .flat_map(|(_, table)| table.held().collect::<Vec<_>>())
        .collect();
    assert_eq!(held.len(), 2, "both layers are held: {held:?}");
    let drawn = gpu.field_joints(&app, field);
    let (mut far, mut worst) = (0, 0.0f32);
    for (index, &anchor) in anchors.iter().enumerate() {
        let (id, blade) = &blades[index];
        let joints = drawn.joints(*id).expect("drawn");
        // Beyond ±26 m the 0.8 s layer's felt time is held at the table's edge.
        if blade.root.x.abs() > 30.0 {
            far += 1;
        }
        let pose = world.get::<BladePose>(anchor).expect("the twin's pose");
        for (i, twin) in pose.joints().iter().enumerate() {
            let got = joints[i];
            let error = (got - *twin).length() / blade.height;
            worst = worst.max(error);
            // Felt times here lie up to 54,000 steps from the table's start. The shader
            // forms them in f32 (its wave speed 0.001 is off by 5e-8 of itself, and an
            // f32 holds a step there to 1/256), so ω is good to a few thousandths here
            // (4e-3 · H seen): a looser bound than a field's 1e-4 · H, and still far
            // below what a lookup that kept its fraction past the edge (the old
            // defect) is off by, 2.6e-2 · H and more.
            assert!(
                error <= 1e-2,
                "blade {index} at {}, joint {i}: drawn {got}, CPU {twin}, {error:e} · H",
                blade.root
            );
        }
    }
    assert!(far > 10, "only {far} blades stand where the table is held");
    eprintln!("held tables: worst drawn joint {worst:e} · H from the CPU over {count} blades");
}

#[test]
fn the_gpu_makes_the_cpus_blades_bit_for_bit_on_flat_ground() {
    let Some(gpu) = Gpu::for_test("gpu::the_gpu_makes_the_cpus_blades_bit_for_bit_on_flat_ground")
    else {
        return;
    };
    let mut app = crate::field::windless_app(2.0, ());
    app.world_mut().spawn(Wind::default());
    // A stripe pattern of density, which thins the field by each blade's own draw.
    let stripes = app
        .world_mut()
        .resource_mut::<Assets<Image>>()
        .add(crate::field::image(16, 4, |x, _| (x * 17) as u8));
    let fields: Vec<Entity> = [
        (Vec3::new(1500.0, 3.0, -2500.0), None),
        (Vec3::new(-30.0, 0.0, 12.0), Some(stripes)),
    ]
    .into_iter()
    .enumerate()
    .map(|(i, (at, density_map))| {
        let field = GrassField {
            spec: FieldSpec {
                half_extents: Vec2::new(7.0, 5.0),
                density: 40.0,
                seed: 0xDEAD_BEEF_0000_0000 + i as u64,
                chunk_size: 4.0,
                ..FieldSpec::default()
            },
            density_map,
            ..GrassField::default()
        };
        app.world_mut()
            .spawn((field, Transform::from_translation(at)))
            .id()
    })
    .collect();
    app.update();
    app.update();
    for field in fields {
        let world = app.world();
        let layout = world.get::<FieldLayout>(field).expect("built");
        let blades = layout.blades();
        let drawn = gpu.field_joints(&app, field);
        let ids: Vec<BladeId> = blades.iter().map(|(id, _)| *id).collect();
        assert_eq!(drawn.ids(), ids, "the GPU's blades are the CPU's");
        let mut exact = (0, 0);
        for (id, blade) in &blades {
            same_blade(&drawn.blade(*id).expect("made"), blade, &mut exact);
        }
        eprintln!(
            "flat field at {}: {} blades, {} of {} values bit for bit the CPU's on {}",
            layout.centre,
            blades.len(),
            exact.0,
            exact.1,
            gpu.adapter
        );
        assert_eq!(exact.0, exact.1, "on flat ground every value is the CPU's");
        assert!(blades.len() > 1000, "{} blades", blades.len());
    }
}
