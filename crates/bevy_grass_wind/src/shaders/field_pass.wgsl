// The field pass: once a frame, before anything is drawn, for each chunk in view of a
// camera, in two steps around the field cull (field_cull.wgsl). `head`, before it, makes
// each blade from the seed and lays out its head (root, height, up, patches: what the
// cull reads) into its instance (field_common.wgsl's instance layout). `pose`, after
// it, poses by the model and lays out, joint by joint, only the blades the cull kept for
// some camera (each once, however many keep it), with the joints it had the frame before
// where some view needs them; every pass that draws the blade reads it there. `main`
// does both for every blade, kept or not (FieldPassSettings::pose_unkept).
#import bevy_grass_wind::field::{
    make_blade, MadeBlade, blade_pose, pose_bend, field_data, field_instances, field_hue_noise,
    instance_words, joint_words, keeps_previous, oct_encode, INSTANCE_HEAD
}
#import bevy_grass_wind::model::{grass_layer_base, influence_coefficient, trampled_offset}

// What to pose: the frame's number (from 1), how many chunks, how many layers the winds
// have, a word the pass does not read, and each chunk's slot, its number, how many of
// its blades are drawn (its first ones) and how many of them were in that slot for that
// chunk the frame before (0 for a slot given this frame). The layers bound with it are the frame's, then each
// chunk's copy of them taken from its local origin, in the order of the entries.
struct PassList {
    frame: u32,
    count: u32,
    layers: u32,
    pad_y: u32,
    entries: array<vec4<u32>>,
}

@group(0) @binding(109) var<storage, read> pass_list: PassList;

// Two bits a blade, sixteen blades a word, a slot's blades from a word of their own:
// KEPT (some camera's cull kept it this frame; set by the cull, cleared by `head`) and
// POSED (posed the frame before, by `pose`).
@group(0) @binding(118) var<storage, read_write> field_marks: array<atomic<u32>>;
const KEPT: u32 = 1u;
const POSED: u32 = 2u;

fn put_vec3(at: u32, v: vec3<f32>) {
    field_instances[at] = bitcast<u32>(v.x);
    field_instances[at + 1u] = bitcast<u32>(v.y);
    field_instances[at + 2u] = bitcast<u32>(v.z);
}

// A blade of the pass: its instance's first word, its slot's entry, its index.
struct PassBlade {
    at: u32,
    entry: vec4<u32>,
    index: u32,
    // Its marks' word, and its bits' shift in it.
    mark: u32,
    shift: u32,
}

// The blade of invocation `id`, where there is one (`at` is NONE where there is not).
fn pass_blade(id: vec3<u32>) -> PassBlade {
    var b: PassBlade;
    b.at = 0xffffffffu;
    if id.y >= pass_list.count {
        return b;
    }
    b.entry = pass_list.entries[id.y];
    grass_layer_base = pass_list.layers * (id.y + 1u);
    b.index = id.x;
    if b.index >= b.entry.z {
        return b;
    }
    let per_chunk = field_data.params.per_chunk;
    b.at = (b.entry.x * per_chunk + b.index) * instance_words();
    b.mark = b.entry.x * ((per_chunk + 15u) / 16u) + b.index / 16u;
    b.shift = 2u * (b.index % 16u);
    return b;
}

fn made_blade(b: PassBlade) -> MadeBlade {
    let chunk = b.entry.y;
    return make_blade(vec2<u32>(chunk % field_data.params.columns, chunk / field_data.params.columns), b.index);
}

// The blade's head: what the cull reads (root, height, up, patches).
fn lay_head(at: u32, made: MadeBlade) {
    put_vec3(at, made.blade.root);
    field_instances[at + 3u] = bitcast<u32>(made.blade.height);
    field_instances[at + 4u] = oct_encode(made.blade.up);
    field_instances[at + 5u] = pack2x16snorm(made.patches);
}

// The blade posed by the model and laid out: its hue noise and share, its joints, and,
// where some view needs them, the frame before's (those it was posed at then where
// `before`, else this frame's).
fn lay_pose(at: u32, made: MadeBlade, before: bool) {
    let blade = made.blade;
    let pose = blade_pose(blade);
    let n = field_data.params.segments;
    let words = joint_words();
    let now = at + INSTANCE_HEAD;
    let then = now + words;
    let previous = keeps_previous();
    // The frame before's joints and share, where the blade was posed there then: this
    // frame's would-be previous pose is the one it was drawn at.
    if previous && before {
        field_instances[then + words] = bitcast<u32>(unpack2x16unorm(field_instances[at + 6u]).y);
        for (var w = 0u; w < words; w++) {
            field_instances[then + w] = field_instances[now + w];
        }
    }
    field_instances[at + 6u] = pack2x16unorm(vec2<f32>(field_hue_noise(made), pose.share));
    // The joints from the root, as the CPU sums them, over the height: three halves a
    // joint.
    let lean = pose_bend(blade, pose.bend);
    let length = blade.height * pose.share / f32(n);
    let inverse = 1.0 / blade.height;
    var offset = vec3<f32>(0.0);
    var halves = array<f32, 2>(0.0, 0.0);
    var q = 0u;
    for (var j = 1u; j <= n; j++) {
        offset += trampled_offset(lean, blade.up, length, influence_coefficient(j, n, field_data.params.curve, blade.exponent));
        let v = offset * inverse;
        for (var c = 0u; c < 3u; c++) {
            halves[q & 1u] = v[c];
            if (q & 1u) == 1u {
                field_instances[now + q / 2u] = pack2x16snorm(vec2<f32>(halves[0], halves[1]));
            }
            q++;
        }
    }
    if (q & 1u) == 1u {
        field_instances[now + q / 2u] = pack2x16snorm(vec2<f32>(halves[0], 0.0));
    }
    // Not posed the frame before: the previous pose is this one.
    if previous && !before {
        field_instances[then + words] = bitcast<u32>(pose.share);
        for (var w = 0u; w < words; w++) {
            field_instances[then + w] = field_instances[now + w];
        }
    }
}

// Every blade made, laid out and posed, kept or not.
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let b = pass_blade(id);
    if b.at == 0xffffffffu {
        return;
    }
    let made = made_blade(b);
    if made.exists == 0u {
        field_instances[b.at + 3u] = 0u;
        return;
    }
    // Posed in this slot the frame before, and the same blade (an edit may have made
    // another).
    let before = b.index < b.entry.w && bitcast<f32>(field_instances[b.at + 3u]) == made.blade.height;
    lay_head(b.at, made);
    lay_pose(b.at, made, before);
}

// Before the cull: every blade made and its head laid out; its KEPT mark cleared, and its
// POSED one where the slot's blade is another (no blade, or another height: an edit).
@compute @workgroup_size(64)
fn head(@builtin(global_invocation_id) id: vec3<u32>) {
    let b = pass_blade(id);
    if b.at == 0xffffffffu {
        return;
    }
    let made = made_blade(b);
    var clear = KEPT;
    if made.exists == 0u {
        field_instances[b.at + 3u] = 0u;
        clear = KEPT | POSED;
    } else {
        if bitcast<f32>(field_instances[b.at + 3u]) != made.blade.height {
            clear = KEPT | POSED;
        }
        lay_head(b.at, made);
    }
    atomicAnd(&field_marks[b.mark], ~(clear << b.shift));
}

// After the cull: the blades it kept, posed; each blade's POSED mark says whether it was
// posed this frame, for the next.
@compute @workgroup_size(64)
fn pose(@builtin(global_invocation_id) id: vec3<u32>) {
    let b = pass_blade(id);
    if b.at == 0xffffffffu {
        return;
    }
    let marks = (atomicLoad(&field_marks[b.mark]) >> b.shift) & (KEPT | POSED);
    if (marks & KEPT) == 0u {
        if (marks & POSED) != 0u {
            atomicAnd(&field_marks[b.mark], ~(POSED << b.shift));
        }
        return;
    }
    let made = made_blade(b);
    if made.exists == 0u {
        return;
    }
    lay_pose(b.at, made, b.index < b.entry.w && (marks & POSED) != 0u);
    if (marks & POSED) == 0u {
        atomicOr(&field_marks[b.mark], POSED << b.shift);
    }
}
