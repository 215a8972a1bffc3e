// The fragment shader of a GPU grass field's chunks in the main pass: the standard
// material's, with the ambient light held back towards the root (FieldLight::root_ambient;
// the ribbon's place along the blade is its uv.y) and the sun let through the blade
// (FieldLight::translucency). The rounded normals are the vertex shader's.
#import bevy_pbr::{
    pbr_fragment::pbr_input_from_standard_material,
    pbr_functions::{alpha_discard, apply_pbr_lighting, main_pass_post_lighting_processing},
    pbr_types,
    mesh_types,
    forward_io::{VertexOutput, FragmentOutput},
    mesh_view_bindings::{lights, view},
}
#import bevy_grass_wind::field::field_data

@fragment
fn fragment(in: VertexOutput, @builtin(front_facing) is_front: bool) -> FragmentOutput {
    var pbr_input = pbr_input_from_standard_material(in, is_front);
    // A field's instance is a blade, not a mesh: its flags are the field's (it receives
    // shadows), not those of a mesh at its index.
    pbr_input.flags = mesh_types::MESH_FLAGS_SHADOW_RECEIVER_BIT;
    pbr_input.material.base_color = alpha_discard(pbr_input.material, pbr_input.material.base_color);
#ifdef VERTEX_UVS_A
    pbr_input.diffuse_occlusion *= mix(field_data.params.root_ambient, 1.0, in.uv.y);
#endif
    var out: FragmentOutput;
    if (pbr_input.material.flags & pbr_types::STANDARD_MATERIAL_FLAGS_UNLIT_BIT) == 0u {
        out.color = apply_pbr_lighting(pbr_input);
        let through = field_data.params.translucency;
        if through > 0.0 {
            // A Lambert lobe on the far side of the blade for each directional light, as
            // the standard material's diffuse transmission (without its shadow).
            var light = vec3<f32>(0.0);
            for (var i = 0u; i < lights.n_directional_lights; i++) {
                let sun = lights.directional_lights[i];
                light += sun.color.rgb * max(dot(-pbr_input.N, sun.direction_to_light), 0.0);
            }
            let color = pbr_input.material.base_color.rgb * (through / 3.14159265358979);
            out.color = vec4<f32>(out.color.rgb + color * light * view.exposure, out.color.a);
        }
    } else {
        out.color = pbr_input.material.base_color;
    }
    out.color = main_pass_post_lighting_processing(pbr_input, out.color);
    return out;
}
