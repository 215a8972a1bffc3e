//! The model's WGSL (`bevy_grass_wind::model`) run on the GPU and read back: every joint
//! of 10,000 random field blades, packed as a field stores them (all curves, stiffness,
//! 1–32 segments, on slopes, under a wind with spatial waves and two local winds, one
//! radial), within 1e-4 · H of `WindFrame::pose_at` on the CPU, at t = 0, 1.25, 86,400
//! and ±10⁷ s.
//!
//! It runs on whatever Vulkan driver the machine has (in CI the software one,
//! lavapipe). Without one the test says it did not run; with
//! `GRASS_WIND_REQUIRE_RENDER=1` (which `.ci/run` sets) that is a failure.

use std::borrow::Cow;

use bevy::prelude::*;
use bevy_grass_wind::grass_wind::gpu::{FieldBlade, GpuWinds};
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::shader::{MODEL_IMPORT_PATH, MODEL_WGSL, WIND_GROUP_DEF};
use grass_wind_tests::*;
use naga_oil::compose::{
    ComposableModuleDescriptor, Composer, NagaModuleDescriptor, ShaderDefValue,
};
use wgpu::util::DeviceExt;

/// Joints a blade may have in the output: 32 segments and the root.
const MAX_JOINTS: usize = 33;

/// The compute pass: each invocation poses one blade with the model's functions.
const POSE_WGSL: &str = r#"
#import bevy_grass_wind::model::{
    wind_at, blade_bend, segment_offset, influence_coefficient, FieldBladeRaw, unpack_field_blade
}

@group(0) @binding(0) var<storage, read> blades: array<FieldBladeRaw>;
// Each blade's segment count and curve (a field's settings, one field per blade here).
@group(0) @binding(1) var<storage, read> shapes: array<vec2<u32>>;
@group(0) @binding(2) var<storage, read_write> joints: array<vec4<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= arrayLength(&blades) {
        return;
    }
    let blade = unpack_field_blade(blades[i]);
    let segments = shapes[i].x;
    let curve = shapes[i].y;
    let bend = blade_bend(wind_at(blade.root), blade.up, blade.x_axis, blade.stiffness);
    let length = blade.height / f32(segments);
    let base = i * 33u;
    var local = vec3<f32>(0.0);
    joints[base] = vec4<f32>(blade.root, 1.0);
    for (var s = 1u; s <= segments; s++) {
        let c = influence_coefficient(s, segments, curve, blade.exponent);
        local += segment_offset(bend, blade.up, length, c);
        joints[base + s] = vec4<f32>(blade.root + local, 1.0);
    }
}
"#;

/// A blade of the test: a field blade as the GPU holds it, its curve and segments, and
/// the same blade as the CPU poses it.
struct TestBlade {
    field: FieldBlade,
    segments: u32,
    curve: u32,
    blade: Blade,
    transform: GlobalTransform,
}

fn random_blades(count: usize) -> Vec<TestBlade> {
    let mut rng = Rng(2026);
    (0..count)
        .map(|_| {
            // Roots over a 60 m field on uneven ground, on slopes of up to 0.4 rad.
            let tilt = Quat::from_rotation_y(rng.range(0.0, 6.3) as f32)
                * Quat::from_rotation_x(rng.range(-0.4, 0.4) as f32);
            let field = FieldBlade {
                root: Vec3::new(
                    rng.range(-30.0, 30.0) as f32,
                    rng.range(-0.5, 0.5) as f32,
                    rng.range(-30.0, 30.0) as f32,
                ),
                up: tilt * Vec3::Y,
                yaw: rng.range(0.0, 6.3) as f32,
                height: rng.range(0.2, 2.0) as f32,
                width: rng.range(0.01, 0.1) as f32,
                stiffness: rng.range(0.05, 1.0) as f32,
                exponent: rng.range(0.5, 4.0) as f32,
                shade: rng.range(0.8, 1.2) as f32,
            }
            .quantized();
            let curve = (rng.unit() * 3.0) as u32;
            let influence = match curve {
                0 => Influence::Linear,
                1 => Influence::Power(field.exponent),
                _ => Influence::PowerPlusLinear(field.exponent),
            };
            let segments = 1 + (rng.unit() * 32.0) as u32;
            TestBlade {
                field,
                segments,
                curve,
                blade: Blade::new(field.height, segments)
                    .with_influence(influence)
                    .with_stiffness(field.stiffness),
                transform: GlobalTransform::from(
                    Transform::from_translation(field.root).with_rotation(field.rotation()),
                ),
            }
        })
        .collect()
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

/// The compute shader, the model imported into it by name as a field's shaders do.
fn shader_module() -> wgpu::naga::Module {
    let defs = || {
        [(WIND_GROUP_DEF.to_owned(), ShaderDefValue::UInt(0))]
            .into_iter()
            .collect()
    };
    let mut composer = Composer::default();
    let added = composer.add_composable_module(ComposableModuleDescriptor {
        source: MODEL_WGSL,
        file_path: "model.wgsl",
        as_name: Some(MODEL_IMPORT_PATH.to_owned()),
        shader_defs: defs(),
        ..Default::default()
    });
    if let Err(e) = added {
        panic!("model.wgsl: {}", e.emit_to_string(&composer));
    }
    let made = composer.make_naga_module(NagaModuleDescriptor {
        source: POSE_WGSL,
        file_path: "pose.wgsl",
        shader_defs: defs(),
        ..Default::default()
    });
    made.unwrap_or_else(|e| panic!("pose.wgsl: {}", e.emit_to_string(&composer)))
}

/// A storage buffer of `bytes`, padded so it is never empty.
fn storage(device: &wgpu::Device, label: &str, mut bytes: Vec<u8>) -> wgpu::Buffer {
    bytes.resize(bytes.len().max(32), 0);
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: &bytes,
        usage: wgpu::BufferUsages::STORAGE,
    })
}

/// The joints the GPU computes for `blades` under `winds`, `MAX_JOINTS` a blade.
fn gpu_joints(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    pipeline: &wgpu::ComputePipeline,
    blades: &[TestBlade],
    winds: &GpuWinds,
) -> Vec<Vec3> {
    let count = blades.len();
    let out_size = (count * MAX_JOINTS * 16) as u64;
    let mut bytes = Vec::with_capacity(count * 32);
    let mut shapes = Vec::with_capacity(count * 8);
    for b in blades {
        b.field.write_bytes(&mut bytes);
        shapes.extend(b.segments.to_le_bytes());
        shapes.extend(b.curve.to_le_bytes());
    }
    let blades = storage(device, "blades", bytes);
    let shapes = storage(device, "shapes", shapes);
    let output = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("joints"),
        size: out_size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: out_size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let wind_buffer = storage(device, "winds", winds.wind_bytes());
    let layer_buffer = storage(device, "layers", winds.layer_bytes());
    let hash_buffer = storage(device, "hashes", winds.hash_bytes());
    let mut count_bytes = Vec::new();
    for word in [winds.winds.len() as u32, 0, 0, 0] {
        count_bytes.extend(word.to_le_bytes());
    }
    let count_buffer = storage(device, "wind count", count_bytes);
    fn entry(binding: u32, buffer: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
        wgpu::BindGroupEntry {
            binding,
            resource: buffer.as_entire_binding(),
        }
    }
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("pose"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            entry(0, &blades),
            entry(1, &shapes),
            entry(2, &output),
            entry(100, &wind_buffer),
            entry(101, &layer_buffer),
            entry(102, &hash_buffer),
            entry(103, &count_buffer),
        ],
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.dispatch_workgroups(count.div_ceil(64) as u32, 1, 1);
    }
    encoder.copy_buffer_to_buffer(&output, 0, &readback, 0, out_size);
    queue.submit([encoder.finish()]);
    let slice = readback.slice(..);
    slice.map_async(wgpu::MapMode::Read, |r| r.expect("the joints map"));
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("the GPU finishes");
    let data = slice.get_mapped_range();
    data.chunks_exact(16)
        .map(|c| {
            let f = |k: usize| f32::from_le_bytes([c[k], c[k + 1], c[k + 2], c[k + 3]]);
            Vec3::new(f(0), f(4), f(8))
        })
        .collect()
}

/// The CPU's wind frame at `t`: the plugin's own systems, in a headless app, with the
/// test's winds and blades (whose bounds the spatial waves' tables cover).
fn cpu_frame(blades: &[TestBlade], t: f64) -> App {
    let mut app = headless_app(1.0 / 60.0, GrassWindPlugin::default());
    app.insert_resource(GrassClock::Manual(t));
    app.world_mut().spawn(
        Wind::default()
            .with_direction(Vec3::new(1.0, 0.0, 0.35))
            .with_wave_speed(6.0),
    );
    // A walker parting the grass, and a fan blowing through a box.
    app.world_mut().spawn((
        Wind::steady(0.9).with_region(WindRegion::sphere(6.0, 2.5).radial()),
        Transform::from_xyz(4.0, 0.0, -3.0),
    ));
    app.world_mut().spawn((
        Wind::steady(0.7)
            .with_direction(Vec3::Z)
            .with_strength(0.8)
            .with_region(WindRegion::cuboid(Vec3::new(8.0, 3.0, 5.0), 1.5)),
        Transform::from_xyz(-12.0, 0.0, 10.0),
    ));
    for b in blades {
        app.world_mut()
            .spawn((b.blade.clone(), b.transform.compute_transform()));
    }
    app.update();
    app
}

#[test]
fn the_shader_poses_every_blade_as_the_cpu_does() {
    let test = "gpu::the_shader_poses_every_blade_as_the_cpu_does";
    let (device, queue, adapter) = match device() {
        Ok(d) => d,
        Err(why) => return render_env::not_run(test, &why),
    };
    let module = shader_module();
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("pose"),
        source: wgpu::ShaderSource::Naga(Cow::Owned(module)),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("pose"),
        layout: None,
        module: &shader,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });

    let blades = random_blades(10_000);
    for t in [0.0, 1.25, 86_400.0, 1e7, -1e7] {
        let app = cpu_frame(&blades, t);
        let frame = app.world().resource::<WindFrame>();
        assert_eq!(frame.time(), t);
        assert_eq!(frame.winds().len(), 3, "every wind is in the frame");
        let winds = GpuWinds::pack(frame.winds(), frame.time());
        let gpu = gpu_joints(&device, &queue, &pipeline, &blades, &winds);
        let mut worst = 0.0f32;
        let mut bent = 0;
        for (k, b) in blades.iter().enumerate() {
            let cpu = frame.pose_at(&b.blade, &b.transform, t);
            let h = b.blade.height;
            assert_eq!(cpu.joints().len(), b.blade.segments as usize + 1);
            if cpu.bend().length() > 0.05 {
                bent += 1;
            }
            for (i, want) in cpu.joints().iter().enumerate() {
                let got = gpu[k * MAX_JOINTS + i];
                let error = (got - *want).length() / h;
                worst = worst.max(error);
                assert!(
                    error <= 1e-4,
                    "t = {t}, blade {k} ({:?}), joint {i}: GPU {got}, CPU {want}, {error:e} · H",
                    b.blade
                );
            }
        }
        // The test means something only if the blades really bend.
        assert!(bent > blades.len() / 2, "t = {t}: {bent} blades bent");
        eprintln!(
            "t = {t}: worst joint {worst:e} · H over {} blades on {adapter}, {} B of winds",
            blades.len(),
            winds.size()
        );
    }
}
