// The field pass: once a frame, before anything is drawn, each blade of each chunk in
// view of a camera is made from the seed, posed by the model and laid out, joint by
// joint, into its instance (field_common.wgsl's instance layout), with the joints it had
// the frame before where some view needs them; the cull and every pass that draws the
// blade read it there.
#import bevy_grass_wind::field::{
    make_blade, blade_pose, pose_bend, field_data, field_instances, field_hue_noise,
    instance_words, joint_words, keeps_previous, oct_encode, INSTANCE_HEAD
}
#import bevy_grass_wind::model::{grass_layer_base, influence_coefficient, trampled_offset}

// What to pose: the frame's number (from 1), how many chunks, how many layers the winds
// have, and each chunk's slot, its number, how many of its blades are drawn (its first
// ones) and how many of them were posed in that slot for that chunk the frame before (0
// for a slot given this frame). The layers bound with it are the frame's, then each
// chunk's copy of them taken from its local origin, in the order of the entries.
struct PassList {
    frame: u32,
    count: u32,
    layers: u32,
    pad_y: u32,
    entries: array<vec4<u32>>,
}

@group(0) @binding(109) var<storage, read> pass_list: PassList;

fn put_vec3(at: u32, v: vec3<f32>) {
    field_instances[at] = bitcast<u32>(v.x);
    field_instances[at + 1u] = bitcast<u32>(v.y);
    field_instances[at + 2u] = bitcast<u32>(v.z);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.y >= pass_list.count {
        return;
    }
    let entry = pass_list.entries[id.y];
    grass_layer_base = pass_list.layers * (id.y + 1u);
    let index = id.x;
    if index >= entry.z {
        return;
    }
    let at = (entry.x * field_data.params.per_chunk + index) * instance_words();
    let chunk = entry.y;
    let made = make_blade(vec2<u32>(chunk % field_data.params.columns, chunk / field_data.params.columns), index);
    if made.exists == 0u {
        field_instances[at + 3u] = 0u;
        return;
    }
    let blade = made.blade;
    let pose = blade_pose(blade);
    let n = field_data.params.segments;
    let words = joint_words();
    let now = at + INSTANCE_HEAD;
    let then = now + words;
    let previous = keeps_previous();
    // The frame before's joints and share, where the blade was posed there then: this
    // frame's would-be previous pose is the one it was drawn at.
    let before = previous && index < entry.w && bitcast<f32>(field_instances[at + 3u]) == blade.height;
    if before {
        field_instances[then + words] = bitcast<u32>(unpack2x16unorm(field_instances[at + 6u]).y);
        for (var w = 0u; w < words; w++) {
            field_instances[then + w] = field_instances[now + w];
        }
    }
    put_vec3(at, blade.root);
    field_instances[at + 3u] = bitcast<u32>(blade.height);
    field_instances[at + 4u] = oct_encode(blade.up);
    field_instances[at + 5u] = pack2x16snorm(made.patches);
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
