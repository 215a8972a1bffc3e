// The field cull: once a frame, after the field pass, for each camera and each chunk in
// view of any camera, every blade of the chunk is read from its instance (as the field
// pass made it) and kept where that camera draws it: it exists, the camera's fade and level of detail keep it, and its
// bound is in the camera's frustum, widened for a blade that casts a shadow by how far
// its shadow may fall (so that shadows cast into view from outside it are kept). The kept
// blades of each level are written, compacted, to the camera's share of `field_drawn`,
// and the chunk's draw for the camera (an indexed indirect draw: one blade's ribbon, an
// instance a kept blade) to `cull_args`. The camera's shadow maps draw the same draws:
// what a shadow shows is what the camera keeps, and no shadow map culls on its own. The
// vertex shader finds its blade there by its instance index.
#import bevy_grass_wind::field::{
    field_data, field_slots, field_drawn, field_instances, camera_detail, field_blade_scale_at,
    field_casts_shadow, instance_words, instance_vec3
}

// A camera: its frustum's six half-spaces (normal, d: inside where normal · p + d > 0),
// and the point its blades are measured from (its position), w: how far a shadow cast
// into its view may fall from the blade that casts it, in the blade's heights.
struct CullView {
    planes: array<vec4<f32>, 6>,
    eye: vec4<f32>,
}

// What to cull: the views (x), the instances a view may draw (y), the field's first draw
// among a view's (z) and the draws a view has (w); the near and the far ribbon's mesh
// (index count, first index, base vertex, and for the near one 1 where the field casts
// shadows); each chunk's slot, number, blades (its first ones), and a word the cull does
// not read.
struct CullList {
    header: vec4<u32>,
    near: vec4<u32>,
    far: vec4<u32>,
    entries: array<vec4<u32>>,
}

@group(0) @binding(112) var<storage, read> cull_views: array<CullView>;
@group(0) @binding(113) var<storage, read> cull_list: CullList;
// The instances each view asked for this frame (some may not have fitted), then, after
// the last view's, those that found no room.
@group(0) @binding(114) var<storage, read_write> cull_counts: array<atomic<u32>>;
// Five words a draw: index count, instance count, first index, base vertex, first
// instance.
@group(0) @binding(115) var<storage, read_write> cull_args: array<u32>;

// The counters' last word: instances that found no room (bevy_grass_wind::field::MAX_FIELD_VIEWS).
const OVERFLOW: u32 = 16u;
const NONE: u32 = 0xffffffffu;

var<workgroup> kept: array<atomic<u32>, 2>;
var<workgroup> cursor: array<atomic<u32>, 2>;
var<workgroup> first: array<u32, 2>;

// The level camera `view` draws blade `index` of the chunk in slot `slot` at: 0 near, 1
// far, 2 not drawn.
fn level_of(view: CullView, slot: u32, index: u32) -> u32 {
    let at = (slot * field_data.params.per_chunk + index) * instance_words();
    let height = bitcast<f32>(field_instances[at + 3u]);
    if !(height > 0.0) {
        return 2u;
    }
    let root = instance_vec3(at);
    let width = bitcast<f32>(field_instances[at + 10u]);
    let u = bitcast<f32>(field_instances[at + 12u]);
    let eye = view.eye.xyz;
    let d = distance(eye, root) / camera_detail(eye);
    var level = 0u;
    var scale = field_blade_scale_at(d, 0u, index, u);
    if scale <= 0.0 {
        level = 1u;
        scale = field_blade_scale_at(d, 1u, index, u);
        if scale <= 0.0 {
            return 2u;
        }
    }
    // However the blade bends, its ribbon is within its height of its root, and half
    // its width (widened by the scale) across.
    var radius = height + width * max(scale, 1.0);
    // A blade whose shadow the camera's shadow maps draw: as far again as its shadow
    // may fall.
    if cull_list.near.w != 0u && field_casts_shadow(d, bitcast<f32>(field_instances[at + 13u])) {
        radius += view.eye.w * height;
    }
    let center = vec4<f32>(root, 1.0);
    for (var i = 0u; i < 6u; i++) {
        if dot(view.planes[i], center) + radius <= 0.0 {
            return 2u;
        }
    }
    return level;
}

@compute @workgroup_size(64)
fn main(@builtin(local_invocation_index) lane: u32, @builtin(workgroup_id) group: vec3<u32>) {
    let entry = cull_list.entries[group.x];
    let v = group.y;
    let view = cull_views[v];
    let slot = entry.x;
    let blades = select(entry.z, 0u, field_slots[slot] != entry.y);
    if lane < 2u {
        atomicStore(&kept[lane], 0u);
        atomicStore(&cursor[lane], 0u);
    }
    workgroupBarrier();
    for (var i = lane; i < blades; i += 64u) {
        let level = level_of(view, slot, i);
        if level < 2u {
            atomicAdd(&kept[level], 1u);
        }
    }
    workgroupBarrier();
    if lane < 2u {
        let wanted = atomicLoad(&kept[lane]);
        let capacity = cull_list.header.y;
        var count = 0u;
        var base = NONE;
        if wanted > 0u {
            let start = atomicAdd(&cull_counts[v], wanted);
            if start + wanted <= capacity {
                count = wanted;
                base = v * capacity + start;
            } else {
                atomicAdd(&cull_counts[OVERFLOW], wanted);
            }
        }
        first[lane] = base;
        var mesh = cull_list.near;
        if lane == 1u {
            mesh = cull_list.far;
        }
        let a = ((v * cull_list.header.w) + cull_list.header.z + slot * 2u + lane) * 5u;
        cull_args[a] = mesh.x;
        cull_args[a + 1u] = count;
        cull_args[a + 2u] = mesh.y;
        cull_args[a + 3u] = mesh.z;
        cull_args[a + 4u] = select(base, 0u, base == NONE);
    }
    workgroupBarrier();
    let per_chunk = field_data.params.per_chunk;
    for (var i = lane; i < blades; i += 64u) {
        let level = level_of(view, slot, i);
        if level < 2u && first[level] != NONE {
            let k = atomicAdd(&cursor[level], 1u);
            field_drawn[first[level] + k] = slot * per_chunk + i;
        }
    }
}
