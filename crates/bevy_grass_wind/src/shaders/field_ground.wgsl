// The fragment shader of the ground under a field (bevy_grass_wind::field::FieldGroundExtension):
// the standard material's, its base colour turned to the field's far colour with the
// distance from the camera inside the field's rectangle (FieldGroundExtension::color_at).
#import bevy_pbr::{
    pbr_fragment::pbr_input_from_standard_material,
    pbr_functions::{alpha_discard, apply_pbr_lighting, main_pass_post_lighting_processing},
    pbr_types,
    forward_io::{VertexOutput, FragmentOutput},
    mesh_view_bindings::view,
}

struct FieldGroundExtension {
    far_color: vec4<f32>,
    under_color: vec4<f32>,
    under: f32,
    near: f32,
    far: f32,
    min: vec2<f32>,
    max: vec2<f32>,
}

@group(#{MATERIAL_BIND_GROUP}) @binding(100) var<uniform> ground: FieldGroundExtension;

@fragment
fn fragment(in: VertexOutput, @builtin(front_facing) is_front: bool) -> FragmentOutput {
    var pbr_input = pbr_input_from_standard_material(in, is_front);
    let p = in.world_position.xz;
    if all(p >= ground.min) && all(p <= ground.max) {
        let d = distance(in.world_position.xyz, view.world_position);
        let t = smoothstep(ground.near, ground.far, d);
        let base = pbr_input.material.base_color;
        let under = mix(base.rgb, ground.under_color.rgb, ground.under);
        pbr_input.material.base_color = vec4<f32>(mix(under, ground.far_color.rgb, t), base.a);
    }
    pbr_input.material.base_color = alpha_discard(pbr_input.material, pbr_input.material.base_color);
    var out: FragmentOutput;
    if (pbr_input.material.flags & pbr_types::STANDARD_MATERIAL_FLAGS_UNLIT_BIT) == 0u {
        out.color = apply_pbr_lighting(pbr_input);
    } else {
        out.color = pbr_input.material.base_color;
    }
    out.color = main_pass_post_lighting_processing(pbr_input, out.color);
    return out;
}
