// The vertex shader of a GPU grass field's chunks, for the main pass (lit by the
// standard material's fragment shader) and for the prepass and shadows (so the blades
// cast the shadows they are drawn with): each blade the field cull kept for the view's
// camera laid out from the instance the field pass made for it this frame, and from the
// previous frame's joints for the motion vectors. No blade is made, no wind evaluated
// and no joint summed here.
#import bevy_pbr::{mesh_view_bindings::view, view_transformations::position_world_to_clip}
#ifdef PREPASS_PIPELINE
#import bevy_pbr::prepass_io::{Vertex, VertexOutput}
#else
#import bevy_pbr::forward_io::{Vertex, VertexOutput}
#endif
#import bevy_grass_wind::field::kept_vertex

@vertex
fn vertex(vertex: Vertex) -> VertexOutput {
    var out: VertexOutput;
#ifdef MOTION_VECTOR_PREPASS
    let previous = true;
#else
    let previous = false;
#endif
#ifdef PREPASS_PIPELINE
#ifdef NORMAL_PREPASS_OR_DEFERRED_PREPASS
    let look = true;
#else
    let look = false;
#endif
#else
    let look = true;
#endif
    // The blade the field cull kept for this view's camera at this instance, with the
    // scale it is drawn at: laid out from its instance.
    let v = kept_vertex(vertex.instance_index, vertex.position, previous, look);
    out.world_position = vec4<f32>(v.position, 1.0);
    out.position = position_world_to_clip(v.position);
    var drawn = v.exists != 0u;
#ifdef PREPASS_PIPELINE
    // A shadow view (its LOD origin is the camera it serves, not its own position) draws
    // its camera's casters alone (field_cull.wgsl puts them first in each range, and the
    // shadow draws count only them): this only guards a blade past the field's shadow
    // range.
    if any(view.world_position != view.lod_view_world_position) && !v.casts {
        drawn = false;
    }
#endif
    if !drawn {
        // No such blade: every vertex of it at one point outside the view.
        out.world_position = vec4<f32>(0.0, 0.0, 0.0, 1.0);
        out.position = vec4<f32>(2.0, 2.0, 2.0, 1.0);
    }
#ifdef PREPASS_PIPELINE
#ifdef UNCLIPPED_DEPTH_ORTHO_EMULATION
    out.unclipped_depth = out.position.z;
    out.position.z = min(out.position.z, 1.0);
#endif
#ifdef NORMAL_PREPASS_OR_DEFERRED_PREPASS
    out.world_normal = v.normal;
#endif
#ifdef MOTION_VECTOR_PREPASS
    out.previous_world_position = vec4<f32>(v.previous, 1.0);
    if !drawn {
        out.previous_world_position = out.world_position;
    }
#endif
#else
    out.world_normal = v.normal;
#endif
#ifdef VERTEX_COLORS
    out.color = v.color;
#endif
#ifdef VERTEX_UVS_A
    out.uv = v.uv;
#endif
#ifdef VERTEX_OUTPUT_INSTANCE_INDEX
    // Not a mesh's: the instance is a blade, and the fragment shader reads no mesh.
    out.instance_index = 0u;
#endif
    return out;
}
