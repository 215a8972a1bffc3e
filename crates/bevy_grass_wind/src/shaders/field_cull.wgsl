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
// an instance a kept blade) to `cull_args`. Each range holds its casters first, and the
// camera's shadow maps draw those alone, from draws of their own: what a shadow shows is
// what the camera keeps, no shadow map culls on its own, and no blade that casts no
// shadow is laid out in one. The vertex shader finds its blade there by its instance
// index. `write` marks each blade it keeps (KEPT in `field_marks`): the field pass's
// `pose`, after the cull, poses those alone (each once, however many views keep it),
// and the counters count them.
// Eight storage buffers in its one stage (WebGPU's default limit is 8): the field's
// ground and instances, the kept blades, the list (with the views and their order), the
// counters, the draws, the chunks' counts and the blades' marks.
#import bevy_grass_wind::field::{
    field_data, field_drawn, field_instances, field_blade_scale_at, field_casts_shadow,
    instance_words, instance_vec3, instance_width, chunk_seed, seed_hash, seed_unit,
    shadows_thin_out
}

// A camera: its frustum's six half-spaces (normal, d: inside where normal · p + d > 0),
// and the point its blades are measured from (its position), w: how far a shadow cast
// into its view may fall every way from the blade that casts it, in the blade's heights;
// the direction its sun shines along, w: how far along it a blade's shadow may fall, in
// its heights (0: no sun, the shadows fall every way); and the detail it draws the
// fields at (FieldCameras::detail_at).
struct CullView {
    planes: array<vec4<f32>, 6>,
    eye: vec4<f32>,
    light: vec4<f32>,
    detail: f32,
}

// The vec4s a view takes in the list.
const VIEW_WORDS: u32 = 9u;

// What to cull: the views (x), the instances a view may draw (y), the field's first draw
// among a view's (z) and the draws a view has (w); the near and the far ribbon's mesh
// (index count, first index, base vertex; then, for the near one, 1 where the field casts
// shadows, and for the far one, how many chunks); where the views and their order start
// among `words` (in vec4s); then each chunk's slot, number, blades (its first ones), and
// a word the cull does not read; then each view (VIEW_WORDS vec4s: its planes, its eye,
// its sun, its detail); then, for each view, the chunks (their places among the entries,
// REJECTED set on those out of its view) nearest first, four a vec4. `count` and `write`
// take a view's chunks in that order.
struct CullList {
    header: vec4<u32>,
    near: vec4<u32>,
    far: vec4<u32>,
    at: vec4<u32>,
    words: array<vec4<u32>>,
}

@group(0) @binding(113) var<storage, read> cull_list: CullList;

// View `v` of the list.
fn cull_view(v: u32) -> CullView {
    var view: CullView;
    let first = cull_list.at.x + VIEW_WORDS * v;
    for (var i = 0u; i < 6u; i++) {
        view.planes[i] = bitcast<vec4<f32>>(cull_list.words[first + i]);
    }
    view.eye = bitcast<vec4<f32>>(cull_list.words[first + 6u]);
    view.light = bitcast<vec4<f32>>(cull_list.words[first + 7u]);
    view.detail = bitcast<f32>(cull_list.words[first + 8u].x);
    return view;
}

// The chunk `rank`th nearest view `v` (its place among the entries, with REJECTED set
// where its box is out of the view's frustum widened for its casters: none of its blades
// is read for the view).
fn cull_order(v: u32, rank: u32) -> u32 {
    let i = v * chunk_count() + rank;
    return cull_list.words[cull_list.at.y + i / 4u][i % 4u];
}
const REJECTED: u32 = 0x80000000u;
// The instances each view asked for this frame (some may not have fitted), then, after
// the last view's, those that found no room, then the instances each view has placed.
@group(0) @binding(114) var<storage, read_write> cull_counts: array<atomic<u32>>;
// Five words a draw: index count, instance count, first index, base vertex, first
// instance.
@group(0) @binding(115) var<storage, read_write> cull_args: array<u32>;

// Each chunk's kept blades of each level for each view, then the first of its range
// (NONE: none), then how many of them cast shadows: WANTED words a chunk a view,
// (view × chunks + chunk) × WANTED + level, + 2, + 4.
@group(0) @binding(116) var<storage, read_write> cull_wanted: array<u32>;
const WANTED: u32 = 8u;

// The draws a slot has in a view's row: its near and far level for the camera, then the
// same for its shadow maps (the casters alone, the first blades of each range).
const SLOT_DRAWS: u32 = 4u;

// The counters' word of the instances that found no room
// (bevy_grass_wind::field::MAX_FIELD_VIEWS); the views' placed instances follow it.
const OVERFLOW: u32 = 16u;
// The counters' word of the blades kept by any view (each once): those the field pass
// poses (bevy_grass_wind::field::drawn::POSED_WORD).
const POSED: u32 = 33u;
// The counters' word of the blades `count` read, over every view (those of the chunks
// no view rejected by its box; bevy_grass_wind::field::drawn::TESTED_WORD).
const TESTED: u32 = 34u;
const NONE: u32 = 0xffffffffu;

// The blades' marks (field_pass.wgsl): two bits a blade, sixteen blades a word, a slot's
// blades from a word of their own; bit 0 of a blade's two, KEPT, is set here on each
// blade a view keeps.
@group(0) @binding(118) var<storage, read_write> field_marks: array<atomic<u32>>;
// The blades this workgroup marked first this frame.
var<workgroup> marked: atomic<u32>;

var<workgroup> kept: array<atomic<u32>, 4>;
var<workgroup> cursor: array<atomic<u32>, 4>;
var<workgroup> first: array<u32, 2>;
// The room `place` gave the chunk's level: `write` never passes it, whatever `count` said.
var<workgroup> room: array<u32, 2>;
// How many of the room's blades cast shadows: they take its first places.
var<workgroup> casters: array<u32, 2>;

// How camera `view` draws a blade: at which level (0 near, 1 far, 2 not drawn), at what
// share of its width, and whether its shadow is drawn.
struct Kept {
    level: u32,
    scale: f32,
    casts: bool,
}

// How camera `view` draws blade `index` of the chunk in slot `slot`, whose seed is
// `seed` (chunk_seed: made once a chunk, not a blade).
fn level_of(view: CullView, slot: u32, seed: u32, index: u32) -> Kept {
    var none: Kept;
    none.level = 2u;
    let at = (slot * field_data.params.per_chunk + index) * instance_words();
    let height = bitcast<f32>(field_instances[at + 3u]);
    if !(height > 0.0) {
        return none;
    }
    let root = instance_vec3(at);
    let key = seed_hash(index ^ seed);
    let u = seed_unit(key, 10u);
    let eye = view.eye.xyz;
    let d = distance(eye, root) / view.detail;
    var level = 0u;
    var scale = field_blade_scale_at(d, 0u, index, u);
    if scale <= 0.0 {
        level = 1u;
        scale = field_blade_scale_at(d, 1u, index, u);
        if scale <= 0.0 {
            return none;
        }
    }
    var casts = d < field_data.params.shadow_start;
    if shadows_thin_out() {
        casts = field_casts_shadow(d, seed_unit(key, 9u));
    }
    let width = instance_width(key, unpack2x16snorm(field_instances[at + 5u]).x);
    // However the blade bends, its ribbon is within its height of its root, and half
    // its width (widened by the scale) across.
    var radius = height + width * max(scale, 1.0);
    // A blade whose shadow the camera's shadow maps draw: as far again as its shadow
    // may fall, along the sun (the bound swept along it: a capsule, each half-space
    // met where either end of it is) or every way.
    var along = 0.0;
    if cull_list.near.w != 0u && casts {
        radius += view.eye.w * height;
        along = view.light.w * height;
    }
    let center = vec4<f32>(root, 1.0);
    for (var i = 0u; i < 6u; i++) {
        let plane = view.planes[i];
        if dot(plane, center) + radius + along * max(dot(plane.xyz, view.light.xyz), 0.0) <= 0.0 {
            return none;
        }
    }
    return Kept(level, scale, casts);
}

// The chunks this dispatch culls (the far mesh's last word).
fn chunk_count() -> u32 {
    return cull_list.far.w;
}

// The blades of the chunk of entry `e` to cull.
fn chunk_blades(e: u32) -> u32 {
    return cull_list.words[e].z;
}

@compute @workgroup_size(64)
fn count(@builtin(local_invocation_index) lane: u32, @builtin(workgroup_id) group: vec3<u32>) {
    let v = group.y;
    let ranked = cull_order(v, group.x);
    let e = ranked & ~REJECTED;
    let view = cull_view(v);
    let slot = cull_list.words[e].x;
    let seed = chunk_seed(cull_list.words[e].y);
    // A chunk rejected by its box: none of its blades is read, and it keeps none.
    let blades = select(chunk_blades(e), 0u, (ranked & REJECTED) != 0u);
    if lane == 0u {
        atomicAdd(&cull_counts[TESTED], blades);
    }
    if lane < 4u {
        atomicStore(&kept[lane], 0u);
    }
    workgroupBarrier();
    for (var i = lane; i < blades; i += 64u) {
        let blade = level_of(view, slot, seed, i);
        if blade.level < 2u {
            atomicAdd(&kept[blade.level], 1u);
            if blade.casts {
                atomicAdd(&kept[2u + blade.level], 1u);
            }
        }
    }
    workgroupBarrier();
    let at = (v * chunk_count() + e) * WANTED;
    if lane < 2u {
        var wanted = atomicLoad(&kept[lane]);
        var casts = atomicLoad(&kept[2u + lane]);
#ifdef CULL_UNDERCOUNT
        // A test build (FieldCullUndercount): `count` reserves half the blades it
        // counted, and `write` must stay within that room.
        wanted = wanted / 2u;
        casts = casts / 2u;
#endif
        cull_wanted[at + lane] = wanted;
        cull_wanted[at + 4u + lane] = casts;
        atomicAdd(&cull_counts[v], wanted);
    }
}

// The invocations of a workgroup of `place`.
const PLACE_GROUP: u32 = 256u;
// A count past every room (saturating sums stop here, so none wraps).
const SATURATED: u32 = 0x7fffffffu;

var<workgroup> scan: array<u32, 256>;
var<workgroup> place_chunks: u32;
var<workgroup> carry: u32;
var<workgroup> placed: atomic<u32>;
var<workgroup> left_out: atomic<u32>;

fn saturating_add(a: u32, b: u32) -> u32 {
    return min(a + b, SATURATED);
}

// One workgroup a view: the chunks' ranges, nearest first, after the instances earlier
// fields placed, as a prefix sum over the chunks' levels in that order (256 at a time);
// and every chunk's draws. A level fits where the levels before it and it fit the
// view's room: as the levels' counts only add up, those that fit are the first ones,
// and from the first that does not, none is placed (so a still camera's chunks keep
// their ranges). A draw that draws nothing (its mesh has no index) takes no room.
@compute @workgroup_size(256)
fn place(@builtin(local_invocation_index) lane: u32, @builtin(workgroup_id) group: vec3<u32>) {
    let v = group.x;
    if lane == 0u {
        place_chunks = chunk_count();
        carry = 0u;
        atomicStore(&placed, 0u);
        atomicStore(&left_out, 0u);
    }
    let n = workgroupUniformLoad(&place_chunks);
    let capacity = cull_list.header.y;
    let used = min(atomicLoad(&cull_counts[OVERFLOW + 1u + v]), capacity);
    let room = capacity - used;
    let items = 2u * n;
    for (var start = 0u; start < items; start += PLACE_GROUP) {
        let i = start + lane;
        var wanted = 0u;
        var at = 0u;
        var slot = 0u;
        let level = i % 2u;
        var mesh = cull_list.near;
        if level == 1u {
            mesh = cull_list.far;
        }
        if i < items {
            let e = cull_order(v, i / 2u) & ~REJECTED;
            slot = cull_list.words[e].x;
            at = (v * n + e) * WANTED;
            wanted = select(0u, min(cull_wanted[at + level], SATURATED), mesh.x > 0u);
        }
        scan[lane] = wanted;
        workgroupBarrier();
        for (var step = 1u; step < PLACE_GROUP; step *= 2u) {
            var add = 0u;
            if lane >= step {
                add = scan[lane - step];
            }
            workgroupBarrier();
            scan[lane] = saturating_add(scan[lane], add);
            workgroupBarrier();
        }
        // The levels before this one, nearest first.
        let before = saturating_add(carry, scan[lane] - wanted);
        if i < items {
            var base = NONE;
            if wanted > 0u {
                if before <= room && wanted <= room - before {
                    base = v * capacity + used + before;
                    atomicAdd(&placed, wanted);
                } else {
                    atomicAdd(&left_out, wanted);
                }
            }
            cull_wanted[at + level] = wanted;
            cull_wanted[at + 2u + level] = base;
            // The casters, at most the blades placed, lead the range: the shadow maps'
            // draw is its first ones.
            let casts = min(cull_wanted[at + 4u + level], wanted);
            cull_wanted[at + 4u + level] = casts;
            let a = ((v * cull_list.header.w) + cull_list.header.z + slot * SLOT_DRAWS + level) * 5u;
            let counts = vec2<u32>(wanted, casts);
            for (var k = 0u; k < 2u; k++) {
                let d = a + k * 10u;
                cull_args[d] = mesh.x;
                cull_args[d + 1u] = select(counts[k], 0u, base == NONE);
                cull_args[d + 2u] = mesh.y;
                cull_args[d + 3u] = mesh.z;
                cull_args[d + 4u] = select(base, 0u, base == NONE);
            }
        }
        workgroupBarrier();
        if lane == 0u {
            carry = saturating_add(carry, scan[PLACE_GROUP - 1u]);
        }
        workgroupBarrier();
    }
    if lane == 0u {
        atomicStore(&cull_counts[OVERFLOW + 1u + v], used + atomicLoad(&placed));
        let left = atomicLoad(&left_out);
        if left > 0u {
            atomicAdd(&cull_counts[OVERFLOW], left);
        }
    }
}

@compute @workgroup_size(64)
fn write(@builtin(local_invocation_index) lane: u32, @builtin(workgroup_id) group: vec3<u32>) {
    let v = group.y;
    let e = cull_order(v, group.x) & ~REJECTED;
    let view = cull_view(v);
    let slot = cull_list.words[e].x;
    let seed = chunk_seed(cull_list.words[e].y);
    let blades = chunk_blades(e);
    let at = (v * chunk_count() + e) * WANTED;
    if lane < 4u {
        atomicStore(&cursor[lane], 0u);
    }
    if lane == 0u {
        atomicStore(&marked, 0u);
    }
    if lane < 2u {
        first[lane] = cull_wanted[at + 2u + lane];
        room[lane] = select(cull_wanted[at + lane], 0u, first[lane] == NONE);
        casters[lane] = min(cull_wanted[at + 4u + lane], room[lane]);
    }
    workgroupBarrier();
    let per_chunk = field_data.params.per_chunk;
    let marks = slot * ((per_chunk + 15u) / 16u);
    if first[0] != NONE || first[1] != NONE {
        for (var i = lane; i < blades; i += 64u) {
            let blade = level_of(view, slot, seed, i);
            let level = blade.level;
            if level < 2u && first[level] != NONE {
                // Casters from the range's start, the others from its end: within the
                // room placed for the level, whatever `count` said (a blade past it is
                // not written), and the casters within their own share.
                var place = NONE;
                if blade.casts {
                    let c = atomicAdd(&cursor[level], 1u);
                    if c < casters[level] {
                        place = c;
                    }
                } else {
                    let c = atomicAdd(&cursor[2u + level], 1u);
                    if c < room[level] - casters[level] {
                        place = room[level] - 1u - c;
                    }
                }
                if place != NONE {
                    let k = first[level] + place;
                    field_drawn[2u * k] = slot * per_chunk + i;
                    field_drawn[2u * k + 1u] = bitcast<u32>(blade.scale) | select(0x80000000u, 0u, blade.casts);
                    // Kept: to be posed (once, whichever view marks it first).
                    let bit = 1u << (2u * (i % 16u));
                    let was = atomicOr(&field_marks[marks + i / 16u], bit);
                    if (was & bit) == 0u {
                        atomicAdd(&marked, 1u);
                    }
                }
            }
        }
    }
    workgroupBarrier();
    if lane == 0u {
        let n = atomicLoad(&marked);
        if n > 0u {
            atomicAdd(&cull_counts[POSED], n);
        }
    }
}
