// The drawn blades' readback (bevy_grass_wind::field::ReadDrawnBlades): once a frame,
// after the field cull, for each camera that asks and each field, every blade the cull
// kept for the camera's main view is laid out joint by joint by the function the field's
// vertex shader draws it with (kept_vertex, both edges of the ribbon, whose middle is
// the spine), now and at the previous frame's pose, and written to the camera's buffer
// with its field, its id, its level's scale and its root.
#import bevy_grass_wind::field::{kept_vertex, field_data, field_slots, field_drawn}

// The words of the list: 0 the camera's row among the cull's views, 1 the field's first
// draw in a row, 2 the draws a row has, 3 the words `out.words` has room for, 4 and 5
// the field entity's bits (low, high), 6 and 7 the joints of the near and the far level,
// 8 how many entries; from 9 the near level's joints, then the far level's, then each
// entry's slot.
@group(0) @binding(116) var<storage, read> read_list: array<u32>;

// The cull's draws (field_cull.wgsl): five words a draw, four a slot (its levels for
// the camera, then for its shadow maps), a row of draws a view.
@group(0) @binding(115) var<storage, read> cull_args: array<u32>;

// What is read back: the words used (or asked for), the blades that found no room, six
// words the CPU writes (the times), then the records: the field entity's bits (2 words),
// the blade's cell (2) and index, its joints n, its scale, its root (3), its level, then
// n joints now and n at the previous pose (3 floats each), relative to the root.
struct ReadOut {
    used: atomic<u32>,
    left_out: atomic<u32>,
    times: array<u32, 6>,
    words: array<u32>,
}

@group(0) @binding(117) var<storage, read_write> read_out: ReadOut;

const RECORD: u32 = 11u;

fn put(at: u32, v: vec3<f32>) {
    read_out.words[at] = bitcast<u32>(v.x);
    read_out.words[at + 1u] = bitcast<u32>(v.y);
    read_out.words[at + 2u] = bitcast<u32>(v.z);
}

@compute @workgroup_size(64)
fn main(@builtin(local_invocation_index) lane: u32, @builtin(workgroup_id) group: vec3<u32>) {
    if group.x >= read_list[8] {
        return;
    }
    let level = group.y;
    let slot = read_list[9u + read_list[6] + read_list[7] + group.x];
    let a = (read_list[0] * read_list[2] + read_list[1] + slot * 4u + level) * 5u;
    let count = cull_args[a + 1u];
    let first = cull_args[a + 4u];
    let n = read_list[6u + level];
    let joints = 9u + select(0u, read_list[6], level == 1u);
    let words = RECORD + 6u * n;
    let capacity = read_list[3];
    let per_chunk = max(field_data.params.per_chunk, 1u);
    let chunk = field_slots[slot];
    for (var i = lane; i < count; i += 64u) {
        let k = field_drawn[2u * (first + i)];
        let index = k % per_chunk;
        if atomicLoad(&read_out.used) + words > capacity {
            atomicAdd(&read_out.left_out, 1u);
            continue;
        }
        let at = atomicAdd(&read_out.used, words);
        if at + words > capacity {
            atomicAdd(&read_out.left_out, 1u);
            continue;
        }
        read_out.words[at] = read_list[4];
        read_out.words[at + 1u] = read_list[5];
        read_out.words[at + 2u] = chunk % field_data.params.columns;
        read_out.words[at + 3u] = chunk / field_data.params.columns;
        read_out.words[at + 4u] = index;
        read_out.words[at + 5u] = n;
        read_out.words[at + 10u] = level;
        for (var j = 0u; j < n; j++) {
            let joint = read_list[joints + j];
            let one = kept_vertex(first + i, vec3<f32>(0.0, f32(2u * joint), f32(level)), true, false);
            let two = kept_vertex(first + i, vec3<f32>(0.0, f32(2u * joint + 1u), f32(level)), true, false);
            if j == 0u {
                read_out.words[at + 6u] = bitcast<u32>(one.scale);
                put(at + 7u, one.root);
            }
            put(at + RECORD + 3u * j, 0.5 * (one.offset + two.offset));
            put(at + RECORD + 3u * (n + j), 0.5 * (one.previous_offset + two.previous_offset));
        }
    }
}
