// The field pass: once a frame, before anything is drawn, each blade of each chunk in
// view (of a camera or of a shadow) is made from the seed and posed by the model, and its
// pose written to the field's instances, where every pass that draws it reads it.
#import bevy_grass_wind::field::{make_blade, blade_pose, field_data, field_instances, FieldInstance, pack_change}
#import bevy_grass_wind::model::grass_layer_base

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
    let k = entry.x * field_data.params.per_chunk + index;
    let old = field_instances[k];
    let chunk = entry.y;
    let made = make_blade(vec2<u32>(chunk % field_data.params.columns, chunk / field_data.params.columns), index);
    var instance: FieldInstance;
    instance.share = pack2x16unorm(vec2<f32>(1.0, 1.0));
    if made.exists != 0u {
        let pose = blade_pose(made.blade);
        instance.now = pose.bend;
        var then = pose.share;
        if index < entry.w {
            instance.before = pack_change(old.now - pose.bend);
            then = unpack2x16unorm(old.share).x;
        }
        instance.share = pack2x16unorm(vec2<f32>(pose.share, then));
    }
    field_instances[k] = instance;
}
