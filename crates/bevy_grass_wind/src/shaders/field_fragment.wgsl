// The fragment shader of a GPU grass field's chunks in the main pass (and, for a field
// drawn deferred, in the deferred prepass, which writes the G-buffer): the standard
// material's lighting (its uniform, `apply_pbr_lighting`), with the ambient light held
// back towards the root (FieldLight::root_ambient; the ribbon's place along the blade is
// its uv.y) and the sun let through the blade (FieldLight::translucency). The rounded
// normals are the vertex shader's. A field's instance is a blade, not a mesh: nothing
// here reads a mesh's uniform.
#import bevy_pbr::{
    pbr_bindings,
    pbr_functions,
    pbr_functions::alpha_discard,
    pbr_types,
    mesh_types,
    mesh_view_bindings::{lights, view},
}
#ifdef PREPASS_PIPELINE
#import bevy_pbr::{
    prepass_io::{VertexOutput, FragmentOutput},
    pbr_deferred_functions::deferred_output,
}
#else
#import bevy_pbr::{
    forward_io::{VertexOutput, FragmentOutput},
    pbr_functions::{apply_pbr_lighting, main_pass_post_lighting_processing},
}
#endif
#ifdef SCREEN_SPACE_AMBIENT_OCCLUSION
#import bevy_pbr::mesh_view_bindings::screen_space_ambient_occlusion_texture
#import bevy_pbr::ssao_utils::ssao_multibounce
#import bevy_pbr::lighting
#endif
#import bevy_grass_wind::field::field_data

// The standard material's input to its lighting for a blade's fragment: the field's
// material (its uniform), the blade's colour, its two-sided normal, and the field's
// flags (it receives shadows).
fn field_pbr_input(in: VertexOutput, is_front: bool) -> pbr_types::PbrInput {
    var pbr_input = pbr_types::pbr_input_new();
    pbr_input.flags = mesh_types::MESH_FLAGS_SHADOW_RECEIVER_BIT;
    pbr_input.is_orthographic = view.clip_from_view[3].w == 1.0;
    pbr_input.V = pbr_functions::calculate_view(in.world_position, pbr_input.is_orthographic);
    pbr_input.frag_coord = in.position;
    pbr_input.world_position = in.world_position;
    pbr_input.material = pbr_bindings::material;
#ifdef VERTEX_COLORS
    pbr_input.material.base_color *= in.color;
#endif
    pbr_input.world_normal = pbr_functions::prepare_world_normal(in.world_normal, true, is_front);
    pbr_input.N = normalize(pbr_input.world_normal);
#ifdef SCREEN_SPACE_AMBIENT_OCCLUSION
    let NdotV = max(dot(pbr_input.N, pbr_input.V), 0.0001);
    let ssao = textureLoad(screen_space_ambient_occlusion_texture, vec2<i32>(in.position.xy), 0i).r;
    let ssao_multibounce = ssao_multibounce(ssao, pbr_input.material.base_color.rgb);
    pbr_input.diffuse_occlusion = min(pbr_input.diffuse_occlusion, ssao_multibounce);
    let roughness = lighting::perceptualRoughnessToRoughness(pbr_input.material.perceptual_roughness);
    pbr_input.specular_occlusion = saturate(pow(NdotV + ssao, exp2(-16.0 * roughness - 1.0)) - 1.0 + ssao);
#endif
    return pbr_input;
}

@fragment
fn fragment(in: VertexOutput, @builtin(front_facing) is_front: bool) -> FragmentOutput {
    var pbr_input = field_pbr_input(in, is_front);
    pbr_input.material.base_color = alpha_discard(pbr_input.material, pbr_input.material.base_color);
#ifdef VERTEX_UVS_A
    pbr_input.diffuse_occlusion *= mix(field_data.params.root_ambient, 1.0, in.uv.y);
#endif
#ifdef PREPASS_PIPELINE
    // Deferred: Bevy's deferred lighting lights the G-buffer (without the sun through
    // the blade).
    return deferred_output(in, pbr_input);
#else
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
#endif
}
