// The field cull: once a frame, after the field pass, for each camera and each chunk in
// view of any camera, every blade of the chunk is read from its instance (as the field
// pass made it) and kept where that camera draws it: it exists, the camera's fade and
// level of detail keep it, and its bound is in the camera's frustum, widened for a blade
// that casts a shadow by how far its shadow may fall (so that shadows cast into view from
// outside it are kept). In three steps: `count` counts each chunk's kept blades of each
// level for each camera; `place` gives each chunk's level its range of the camera's
// share of `field_drawn`, nearest chunk first, until one does not fit (it and every
// farther one draw nothing, and their blades are counted as left out), so the same
// chunks are drawn frame after frame for a still camera; `write` writes the kept blades
// into their ranges, and `place` each draw (an indexed indirect draw: one blade's ribbon,
// an instance a kept blade) to `cull_args`. The camera's shadow maps draw the same
// draws: what a shadow shows is what the camera keeps, and no shadow map culls on its
// own. The vertex shader finds its blade there by its instance index.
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
// (index count, first index, base vertex; then, for the near one, 1 where the field casts
// shadows, and for the far one, how many chunks); each chunk's slot, number, blades (its
// first ones), and a word the cull does not read.
struct CullList {
    header: vec4<u32>,
    near: vec4<u32>,
    far: vec4<u32>,
    entries: array<vec4<u32>>,
}

@group(0) @binding(112) var<storage, read> cull_views: array<CullView>;
@group(0) @binding(113) var<storage, read> cull_list: CullList;
// The instances each view asked for this frame (some may not have fitted), then, after
// the last view's, those that found no room, then the instances each view has placed.
@group(0) @binding(114) var<storage, read_write> cull_counts: array<atomic<u32>>;
// Five words a draw: index count, instance count, first index, base vertex, first
// instance.
@group(0) @binding(115) var<storage, read_write> cull_args: array<u32>;

// Each chunk's kept blades of each level for each view, then the first of its range
// (NONE: none), four words a chunk a view: (view × chunks + chunk) × 4 + level, + 2.
@group(0) @binding(116) var<storage, read_write> cull_wanted: array<u32>;
// For each view, the chunks (their places among the entries) nearest first.
@group(0) @binding(117) var<storage, read> cull_order: array<u32>;

// The counters' word of the instances that found no room
// (bevy_grass_wind::field::MAX_FIELD_VIEWS); the views' placed instances follow it.
const OVERFLOW: u32 = 16u;
const NONE: u32 = 0xffffffffu;

var<workgroup> kept: array<atomic<u32>, 2>;
var<workgroup> cursor: array<atomic<u32>, 2>;
var<workgroup> first: array<u32, 2>;

// How camera `view` draws a blade: at which level (0 near, 1 far, 2 not drawn), at what
// share of its width, and whether its shadow is drawn.
struct Kept {
    level: u32,
    scale: f32,
    casts: bool,
}

// How camera `view` draws blade `index` of the chunk in slot `slot`.
fn level_of(view: CullView, slot: u32, index: u32) -> Kept {
    var none: Kept;
    none.level = 2u;
    let at = (slot * field_data.params.per_chunk + index) * instance_words();
    let height = bitcast<f32>(field_instances[at + 3u]);
    if !(height > 0.0) {
        return none;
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
            return none;
        }
    }
    let casts = field_casts_shadow(d, bitcast<f32>(field_instances[at + 13u]));
    // However the blade bends, its ribbon is within its height of its root, and half
    // its width (widened by the scale) across.
    var radius = height + width * max(scale, 1.0);
    // A blade whose shadow the camera's shadow maps draw: as far again as its shadow
    // may fall.
    if cull_list.near.w != 0u && casts {
        radius += view.eye.w * height;
    }
    let center = vec4<f32>(root, 1.0);
    for (var i = 0u; i < 6u; i++) {
        if dot(view.planes[i], center) + radius <= 0.0 {
            return none;
        }
    }
    return Kept(level, scale, casts);
}

// The chunks this dispatch culls (the far mesh's last word).
fn chunk_count() -> u32 {
    return cull_list.far.w;
}

// The blades of the chunk of entry `e` to cull: none where its slot holds another chunk.
fn chunk_blades(e: u32) -> u32 {
    let entry = cull_list.entries[e];
    return select(entry.z, 0u, field_slots[entry.x] != entry.y);
}

@compute @workgroup_size(64)
fn count(@builtin(local_invocation_index) lane: u32, @builtin(workgroup_id) group: vec3<u32>) {
    let e = group.x;
    let v = group.y;
    let view = cull_views[v];
    let slot = cull_list.entries[e].x;
    let blades = chunk_blades(e);
    if lane < 2u {
        atomicStore(&kept[lane], 0u);
    }
    workgroupBarrier();
    for (var i = lane; i < blades; i += 64u) {
        let level = level_of(view, slot, i).level;
        if level < 2u {
            atomicAdd(&kept[level], 1u);
        }
    }
    workgroupBarrier();
    if lane < 2u {
        let wanted = atomicLoad(&kept[lane]);
        cull_wanted[(v * chunk_count() + e) * 4u + lane] = wanted;
        atomicAdd(&cull_counts[v], wanted);
    }
}

// One invocation a view: the chunks' ranges, nearest first, after the instances earlier
// fields placed; and every chunk's draws.
@compute @workgroup_size(1)
fn place(@builtin(workgroup_id) group: vec3<u32>) {
    let v = group.x;
    let n = chunk_count();
    let capacity = cull_list.header.y;
    var used = atomicLoad(&cull_counts[OVERFLOW + 1u + v]);
    var full = false;
    var left_out = 0u;
    for (var rank = 0u; rank < n; rank++) {
        let e = cull_order[v * n + rank];
        let slot = cull_list.entries[e].x;
        for (var level = 0u; level < 2u; level++) {
            let at = (v * n + e) * 4u;
            let wanted = cull_wanted[at + level];
            var base = NONE;
            if wanted > 0u {
                if !full && used + wanted <= capacity {
                    base = v * capacity + used;
                    used += wanted;
                } else {
                    full = true;
                    left_out += wanted;
                }
            }
            cull_wanted[at + 2u + level] = base;
            var mesh = cull_list.near;
            if level == 1u {
                mesh = cull_list.far;
            }
            let a = ((v * cull_list.header.w) + cull_list.header.z + slot * 2u + level) * 5u;
            cull_args[a] = mesh.x;
            cull_args[a + 1u] = select(wanted, 0u, base == NONE);
            cull_args[a + 2u] = mesh.y;
            cull_args[a + 3u] = mesh.z;
            cull_args[a + 4u] = select(base, 0u, base == NONE);
        }
    }
    atomicStore(&cull_counts[OVERFLOW + 1u + v], used);
    if left_out > 0u {
        atomicAdd(&cull_counts[OVERFLOW], left_out);
    }
}

@compute @workgroup_size(64)
fn write(@builtin(local_invocation_index) lane: u32, @builtin(workgroup_id) group: vec3<u32>) {
    let e = group.x;
    let v = group.y;
    let view = cull_views[v];
    let slot = cull_list.entries[e].x;
    let blades = chunk_blades(e);
    let at = (v * chunk_count() + e) * 4u;
    if lane < 2u {
        atomicStore(&cursor[lane], 0u);
        first[lane] = cull_wanted[at + 2u + lane];
    }
    workgroupBarrier();
    if first[0] == NONE && first[1] == NONE {
        return;
    }
    let per_chunk = field_data.params.per_chunk;
    for (var i = lane; i < blades; i += 64u) {
        let blade = level_of(view, slot, i);
        let level = blade.level;
        if level < 2u && first[level] != NONE {
            let k = first[level] + atomicAdd(&cursor[level], 1u);
            field_drawn[2u * k] = slot * per_chunk + i;
            field_drawn[2u * k + 1u] = bitcast<u32>(blade.scale) | select(0x80000000u, 0u, blade.casts);
        }
    }
}
