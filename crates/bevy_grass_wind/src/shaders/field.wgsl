// The vertex shader of a GPU grass field's chunks: the blades bent by the model, lit by
// the standard material's fragment shader.
#import bevy_pbr::{
    mesh_functions,
    forward_io::{Vertex, VertexOutput},
    view_transformations::position_world_to_clip,
}
#import bevy_grass_wind::field::field_vertex

@vertex
fn vertex(vertex: Vertex) -> VertexOutput {
    var out: VertexOutput;
    let v = field_vertex(mesh_functions::get_tag(vertex.instance_index), vertex.position);
    out.world_position = vec4<f32>(v.position, 1.0);
    out.position = position_world_to_clip(v.position);
    out.world_normal = v.normal;
#ifdef VERTEX_COLORS
    out.color = v.color;
#endif
#ifdef VERTEX_OUTPUT_INSTANCE_INDEX
    out.instance_index = vertex.instance_index;
#endif
#ifdef VISIBILITY_RANGE_DITHER
    out.visibility_range_dither = mesh_functions::get_visibility_range_dither_level(
        vertex.instance_index,
        out.world_position,
    );
#endif
    return out;
}
