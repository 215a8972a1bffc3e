//! The readback's own shader, the plugin's shaders composed as the plugin composes them,
//! and the device of the machine's first adapter.

use bevy_grass_wind::shader::{
    FIELD_COMMON_WGSL, FIELD_IMPORT_PATH, MODEL_IMPORT_PATH, MODEL_WGSL,
};
use naga_oil::compose::{
    ComposableModuleDescriptor, Composer, NagaModuleDescriptor, ShaderDefValue,
};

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
pub(super) const READBACK_WGSL: &str = r#"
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

/// The device of the machine's first adapter, or why there is none.
pub(super) fn device() -> Result<(wgpu::Device, wgpu::Queue, String), String> {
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
pub(super) fn shader_module(
    source: &str,
    path: &str,
    defs: &[(&str, ShaderDefValue)],
) -> wgpu::naga::Module {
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
