// The fragment shader of a GPU grass field's chunks in the main pass: the standard
// material's, with the ambient light held back towards the root (FieldLight::root_ambient;
// the ribbon's place along the blade is its uv.y). The rounded normals and the
// translucency are the vertex shader's and the standard material's.
#import bevy_pbr::{
    pbr_fragment::pbr_input_from_standard_material,
    pbr_functions::{alpha_discard, apply_pbr_lighting, main_pass_post_lighting_processing},
    pbr_types,
    forward_io::{VertexOutput, FragmentOutput},
}
#import bevy_grass_wind::field::field_data

@fragment
fn fragment(in: VertexOutput, @builtin(front_facing) is_front: bool) -> FragmentOutput {
    var pbr_input = pbr_input_from_standard_material(in, is_front);
    pbr_input.material.base_color = alpha_discard(pbr_input.material, pbr_input.material.base_color);
#ifdef VERTEX_UVS_A
    pbr_input.diffuse_occlusion *= mix(field_data.params.root_ambient, 1.0, in.uv.y);
#endif
    var out: FragmentOutput;
    if (pbr_input.material.flags & pbr_types::STANDARD_MATERIAL_FLAGS_UNLIT_BIT) == 0u {
        out.color = apply_pbr_lighting(pbr_input);
    } else {
        out.color = pbr_input.material.base_color;
    }
    out.color = main_pass_post_lighting_processing(pbr_input, out.color);
    return out;
}
