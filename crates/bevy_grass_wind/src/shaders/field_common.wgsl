// A GPU grass field's blades, their poses and their vertices. Each vertex of a chunk's
// mesh (one blade's ribbon, drawn once for each blade the field cull kept) names its
// place on the ribbon (position.y: two vertices a joint, 2 × joint + side, so a
// far mesh drawn through fewer joints names the same ones) and its level of detail
// (position.z: 0 near, 1 far). The blade is made here from the field's seed, its chunk and
// its index, as grass_wind::scatter::FieldSpec::blade makes it on the CPU. The model (the
// winds, the waves, the regions, the trample map) is evaluated once a frame for each
// blade of a chunk in view, by the field pass (field_pass.wgsl, `blade_pose`), into the
// field's instances; the vertex shader only lays the ribbon out from its instance.
#define_import_path bevy_grass_wind::field

#import bevy_grass_wind::model::{
    FieldBlade, TrampleBend, arc_from_y, wind_at, blade_bend, influence_coefficient,
    trample_at, trample_bend, trampled_offset, trample, TAU
}

// The field's settings (bevy_grass_wind::field::FieldParams).
struct FieldParams {
    root_color: vec4<f32>,
    tip_color: vec4<f32>,
    center: vec3<f32>,
    segments: u32,
    half_size: vec2<f32>,
    chunk_size: f32,
    columns: u32,
    per_chunk: u32,
    strata: u32,
    field_key: u32,
    follow_normal: u32,
    height: vec2<f32>,
    width: vec2<f32>,
    stiffness: vec2<f32>,
    exponent: vec2<f32>,
    shade: vec2<f32>,
    normal_step: f32,
    curve: u32,
    ground_size: vec2<u32>,
    density_size: vec2<u32>,
    tip_width: f32,
    lod: u32,
    lod_start: f32,
    lod_end: f32,
    fade_start: f32,
    fade_end: f32,
    shadow_start: f32,
    shadow_end: f32,
    far_blades: u32,
    // FieldPatches (size 0: none).
    patch_size: f32,
    patch_height: f32,
    patch_shade: f32,
    patch_bare: f32,
    // FieldDryness: the dry colour (linear), the share of a living blade's length gone
    // dry from the tip, the share of dead blades.
    dry_color: vec4<f32>,
    dry_tips: f32,
    dead: f32,
    // FieldClumps (size 0: none), FieldPatches::width, GrassField::twist.
    clump_size: f32,
    clump_pull: f32,
    patch_width: f32,
    twist: f32,
    // FieldHues (size 0: none): the colour (linear), its size and amount.
    hue_color: vec4<f32>,
    hue_size: f32,
    hue_amount: f32,
    hue_grass: f32,
    // FieldPlants: the shares of flowers and seed heads, their colours (linear), the
    // flowers' size.
    flowers: f32,
    seed_heads: f32,
    flower_color: vec4<f32>,
    seed_color: vec4<f32>,
    flower_size: f32,
    // FieldLight::rounding, root_ambient and translucency.
    rounding: f32,
    root_ambient: f32,
    translucency: f32,
    // The lasting edits' mask (EditMask::gpu_floats): where it starts in `ground`, its
    // hash table's slots (0: no edits), the most probes a lookup takes, 1 / cell.
    edit_offset: u32,
    edit_slots: u32,
    edit_probes: u32,
    edit_inv_cell: f32,
    // The ground mesh's lookup grid (GroundTriangles): its lowest corner, its cells (0 × 0
    // for none), where its floats and its triangles start, 1 / its cell's side.
    mesh_lo: vec2<f32>,
    mesh_size: vec2<u32>,
    mesh_offset: u32,
    mesh_triangles: u32,
    mesh_inv_cell: f32,
    // FieldLayout::is_turned, yaw, basis and normal_basis: a turned or scaled field's
    // blades are placed in the world through them.
    turned: u32,
    yaw_turn: f32,
    // 1 where the instances keep the previous frame's pose (FieldLayout::previous).
    previous: u32,
    basis: mat3x3<f32>,
    normal_basis: mat3x3<f32>,
}

// The field's settings, then its ground's heights above the center (ground_size, 0 × 0
// for flat ground), then its density scale (density_size, 0 × 0 for none):
// grass_wind::scatter::Grid's values. (One storage buffer: with these settings in a
// uniform buffer of their own, Mesa 22.3's lavapipe, the software driver CI renders
// with, crashed in every draw of a field.)
struct FieldData {
    params: FieldParams,
    ground: array<f32>,
}

@group(#{MATERIAL_BIND_GROUP}) @binding(104) var<storage, read> field_data: FieldData;

// One blade's instance, made, posed and laid out by the field pass once a frame for each
// blade of a chunk in view, in `instance_words()` words
// (bevy_grass_wind::field::instance_bytes): every pass that draws the blade, and the
// cull, read it. What the seed gives for a few hashes is not kept but made again where
// it is read: the blade's key (`slot_key`, from its chunk and index), and from the key
// its plant, whether it is dead, its yaw and the draws its width, shade, level of detail,
// fade, shadow and twist go by. Words 0 to 2: the root; 3: the height H (0: no blade
// there); 4: its up axis, octahedral (`oct_encode`); 5: the patches' width and shade
// noise at its place (2n - 1 of FieldPatches, 0 for none; pack2x16snorm); 6: the colour
// patches' noise there (0 for none) and the share of H a cut leaves (pack2x16unorm).
// Then the joints 1 to N relative to the root, over H, three snorm16s a joint
// (pack2x16snorm's halves, in order), from a word of their own. Where some view needs
// the previous frame's pose (`params.previous`: a motion-vector prepass, a camera that
// reads its blades back), the frame before's joints follow in the same form, then its
// share (an f32).
const INSTANCE_HEAD: u32 = 7u;

// The words one region of joints takes: three halves a joint of N.
fn joint_words() -> u32 {
    return (3u * field_data.params.segments + 1u) / 2u;
}

// Whether the instances keep the previous frame's pose.
fn keeps_previous() -> bool {
    return field_data.params.previous != 0u;
}

// The words of one blade's instance.
fn instance_words() -> u32 {
    if keeps_previous() {
        return INSTANCE_HEAD + 2u * joint_words() + 1u;
    }
    return INSTANCE_HEAD + joint_words();
}

fn instance_vec3(at: u32) -> vec3<f32> {
    return vec3<f32>(bitcast<f32>(field_instances[at]), bitcast<f32>(field_instances[at + 1u]), bitcast<f32>(field_instances[at + 2u]));
}

// A unit vector in one word: its octahedral map, two snorm16s.
fn oct_encode(n: vec3<f32>) -> u32 {
    let p = n.xz / (abs(n.x) + abs(n.y) + abs(n.z));
    var q = p;
    if n.y < 0.0 {
        q = (vec2<f32>(1.0) - abs(p.yx)) * select(vec2<f32>(-1.0), vec2<f32>(1.0), p >= vec2<f32>(0.0));
    }
    return pack2x16snorm(q);
}

// The unit vector `oct_encode` put in `word`.
fn oct_decode(word: u32) -> vec3<f32> {
    let q = unpack2x16snorm(word);
    var n = vec3<f32>(q.x, 1.0 - abs(q.x) - abs(q.y), q.y);
    let t = max(-n.y, 0.0);
    n.x += select(t, -t, n.x >= 0.0);
    n.z += select(t, -t, n.z >= 0.0);
    return normalize(n);
}

// What the instance at `at` of the blade keyed `key` says of it besides its pose.
struct InstanceBlade {
    root: vec3<f32>,
    height: f32,
    key: u32,
    up: vec3<f32>,
    // The patches' width and shade noise (2n - 1), the colour patches' noise, and the
    // share of H a cut leaves.
    noise: vec4<f32>,
}

// Whether every blade of the field stands along +Y: not turned, and not following a
// ground's normal (it follows none, or its ground is flat: no heights, no mesh). Its up
// axis is then +Y exactly, as make_blade makes it, and its X axis its yaw's, with
// nothing to decode or turn.
fn field_upright() -> bool {
    let flat = field_data.params.ground_size.x == 0u && field_data.params.mesh_size.x == 0u;
    return field_data.params.turned == 0u && (field_data.params.follow_normal == 0u || flat);
}

fn instance_blade(at: u32, key: u32) -> InstanceBlade {
    var out: InstanceBlade;
    out.root = instance_vec3(at);
    out.height = bitcast<f32>(field_instances[at + 3u]);
    out.key = key;
    if field_upright() {
        out.up = vec3<f32>(0.0, 1.0, 0.0);
    } else {
        out.up = oct_decode(field_instances[at + 4u]);
    }
    out.noise = vec4<f32>(unpack2x16snorm(field_instances[at + 5u]), unpack2x16unorm(field_instances[at + 6u]));
    return out;
}

// The width of the blade keyed `key` whose patches' width noise is `n`: make_blade's.
fn instance_width(key: u32, n: f32) -> f32 {
    return pick(field_data.params.width, key, 5u) * (1.0 + field_data.params.patch_width * n);
}

// The X axis of the blade keyed `key` standing along `up`: make_blade's.
fn instance_x_axis(key: u32, up: vec3<f32>) -> vec3<f32> {
    var yaw = seed_unit(key, 3u) * TAU;
    if field_data.params.turned != 0u {
        yaw += field_data.params.yaw_turn;
    }
    let flat = vec3<f32>(cos(yaw), 0.0, -sin(yaw));
    // arc_from_y turns nothing about +Y.
    if field_upright() {
        return flat;
    }
    return arc_from_y(flat, up);
}

// Half `q` of the joints' region starting at word `at`.
fn joint_half(at: u32, q: u32) -> f32 {
    let w = unpack2x16snorm(field_instances[at + q / 2u]);
    return select(w.x, w.y, (q & 1u) == 1u);
}

// Joint `j` (0 the root) of the region starting at word `at`, of a blade of height `h`,
// relative to its root.
fn stored_joint(at: u32, j: u32, h: f32) -> vec3<f32> {
    if j == 0u {
        return vec3<f32>(0.0);
    }
    let q = 3u * (j - 1u);
    return h * vec3<f32>(joint_half(at, q), joint_half(at, q + 1u), joint_half(at, q + 2u));
}

// The chunk number in each slot (u32 max: none), then each slot's chunk seed
// (grass_wind::scatter::seed::chunk_seed, 0 for none).
@group(#{MATERIAL_BIND_GROUP}) @binding(107) var<storage, read> field_slots: array<u32>;
// The instances, per_chunk a slot, blade by blade, instance_words() words each.
#ifdef FIELD_PASS
@group(#{MATERIAL_BIND_GROUP}) @binding(108) var<storage, read_write> field_instances: array<u32>;
#else
@group(#{MATERIAL_BIND_GROUP}) @binding(108) var<storage, read> field_instances: array<u32>;
#endif

// The blades each camera draws this frame, compacted by the field cull (field_cull.wgsl):
// two words each, its place in the instances (slot × per_chunk + its index in the
// chunk) and the scale it is drawn at (f32, its sign bit set where its shadow is not
// drawn). A chunk's draw for a camera (and its shadow maps) is one blade's ribbon, an
// instance a kept blade, whose instance index is its place here.
#ifdef FIELD_CULL
@group(#{MATERIAL_BIND_GROUP}) @binding(111) var<storage, read_write> field_drawn: array<u32>;
#else
@group(#{MATERIAL_BIND_GROUP}) @binding(111) var<storage, read> field_drawn: array<u32>;
#endif

// The cameras that draw the fields at less than their full detail
// (bevy_grass_wind::field::FieldCameras): how many, then each one's position and detail.
struct FieldCameras {
    count: u32,
    entries: array<vec4<f32>>,
}

@group(#{MATERIAL_BIND_GROUP}) @binding(110) var<storage, read> field_cameras: FieldCameras;

// The detail the fields are drawn at for a view from `eye` (FieldCameras::detail_at):
// the first listed camera there, else 1 (so also for a shadow map of a point or spot
// light, which measures from no camera).
fn camera_detail(eye: vec3<f32>) -> f32 {
    let count = min(field_cameras.count, arrayLength(&field_cameras.entries));
    for (var i = 0u; i < count; i++) {
        let entry = field_cameras.entries[i];
        if all(entry.xyz == eye) {
            return entry.w;
        }
    }
    return 1.0;
}

// grass_wind::scatter::seed, in WGSL: u32 arithmetic is exact, so the same draws.
fn seed_hash(v: u32) -> u32 {
    var x = v;
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    x ^= x >> 16u;
    return x;
}

fn seed_unit(key: u32, channel: u32) -> f32 {
    return f32(seed_hash(key + channel * 0x9e3779b9u) >> 8u) * (1.0 / 16777216.0);
}

// Grid::sample of the grid at `offset` in field_ground.
fn grid_sample(offset: u32, size: vec2<u32>, uv: vec2<f32>) -> f32 {
    let n = vec2<f32>(size);
    let at = clamp(uv * n - 0.5, vec2<f32>(0.0), n - 1.0);
    let x0 = u32(floor(at.x));
    let z0 = u32(floor(at.y));
    let x1 = min(x0 + 1u, size.x - 1u);
    let z1 = min(z0 + 1u, size.y - 1u);
    let fx = at.x - f32(x0);
    let fz = at.y - f32(z0);
    let v00 = field_data.ground[offset + z0 * size.x + x0];
    let v10 = field_data.ground[offset + z0 * size.x + x1];
    let v01 = field_data.ground[offset + z1 * size.x + x0];
    let v11 = field_data.ground[offset + z1 * size.x + x1];
    let near = v00 + (v10 - v00) * fx;
    let far = v01 + (v11 - v01) * fx;
    return near + (far - near) * fz;
}

// Grid::at: the value at ground position `p` (relative to the center).
fn grid_at(offset: u32, size: vec2<u32>, p: vec2<f32>) -> f32 {
    let half = field_data.params.half_size;
    return grid_sample(offset, size, (p + half) / (2.0 * half));
}

fn ground_height(p: vec2<f32>) -> f32 {
    return grid_at(0u, field_data.params.ground_size, p);
}

// A made blade, or none (`exists` 0) where the draw stands outside the rectangle or the
// density scale drops it.
struct MadeBlade {
    blade: FieldBlade,
    exists: u32,
    // The blade's key, for its other draws.
    key: u32,
    // Where it stands on the ground, relative to the field's center.
    place: vec2<f32>,
    // The patches' width and shade noise at its place (2n - 1; 0 without patches).
    patches: vec2<f32>,
}

// grass_wind::scatter::noise: value noise keyed `key` at `q` (in lattice units).
fn patch_lattice(key: u32, x: i32, z: i32) -> f32 {
    let bits = seed_hash(key ^ seed_hash(bitcast<u32>(x) ^ seed_hash(bitcast<u32>(z))));
    return f32(bits >> 8u) * (1.0 / 16777216.0);
}

fn patch_noise(key: u32, q: vec2<f32>) -> f32 {
    let f = floor(q);
    let t = q - f;
    let s = t * t * (vec2<f32>(3.0) - 2.0 * t);
    let x = i32(f.x);
    let z = i32(f.y);
    let a = patch_lattice(key, x, z);
    let b = patch_lattice(key, x + 1, z);
    let c = patch_lattice(key, x, z + 1);
    let d = patch_lattice(key, x + 1, z + 1);
    let near = a + (b - a) * s.x;
    let far = c + (d - c) * s.x;
    return near + (far - near) * s.y;
}

// FieldClumps::center: the center of clump square (x, z).
fn clump_center(key: u32, x: i32, z: i32) -> vec2<f32> {
    let bits = seed_hash(key ^ seed_hash(bitcast<u32>(x) ^ seed_hash(bitcast<u32>(z))));
    let u = f32(bits & 0xffffu) * (1.0 / 65536.0);
    let v = f32(bits >> 16u) * (1.0 / 65536.0);
    return vec2<f32>(f32(x) + u, f32(z) + v) * field_data.params.clump_size;
}

// FieldClumps::place: a blade drawn at `p`, drawn towards the nearest of the four
// centers around it.
fn clump_place(p: vec2<f32>) -> vec2<f32> {
    let key = seed_hash(field_data.params.field_key ^ 0x510e527fu);
    let q = p / field_data.params.clump_size;
    let f = floor(q);
    let x = i32(f.x);
    let z = i32(f.y);
    let dx = select(1, -1, q.x - f.x < 0.5);
    let dz = select(1, -1, q.y - f.y < 0.5);
    var best = clump_center(key, x, z);
    var near = dot(best - p, best - p);
    let others = array<vec2<i32>, 3>(vec2<i32>(x + dx, z), vec2<i32>(x, z + dz), vec2<i32>(x + dx, z + dz));
    for (var k = 0u; k < 3u; k++) {
        let c = clump_center(key, others[k].x, others[k].y);
        let d = dot(c - p, c - p);
        if d < near {
            best = c;
            near = d;
        }
    }
    return best + (p - best) * (1.0 - field_data.params.clump_pull);
}

fn pick(r: vec2<f32>, key: u32, channel: u32) -> f32 {
    return r.x + (r.y - r.x) * seed_unit(key, channel);
}

// FieldSpec::blade: blade `index` of the chunk at `cell`.
// The lasting edits at ground position `p` (relative to the center), as EditMask::at:
// (the share of blades cleared, the share of height kept), whole 256ths. The cell is
// floor(p × (1 / cell)), its tile the cell >> 4 (floor division), found in the hash table
// of tiles by linear probing (tile_hash); an untouched cell is (0, 1).
fn edit_at(p: vec2<f32>) -> vec2<f32> {
    let slots = field_data.params.edit_slots;
    if slots == 0u {
        return vec2<f32>(0.0, 1.0);
    }
    // Held to the cells just past either end of those an edit may reach, as the CPU.
    let cell = vec2<i32>(clamp(floor(p * field_data.params.edit_inv_cell), vec2<f32>(-8000001.0), vec2<f32>(8000000.0)));
    let tile = cell >> vec2<u32>(4u);
    let local = cell & vec2<i32>(15);
    var at = ((bitcast<u32>(tile.x) * 0x9e3779b1u) ^ (bitcast<u32>(tile.y) * 0x85ebca77u)) & (slots - 1u);
    let base = field_data.params.edit_offset;
    for (var probe = 0u; probe < field_data.params.edit_probes; probe++) {
        let entry = base + at * 3u;
        let number = field_data.ground[entry + 2u];
        if number == 0.0 {
            break;
        }
        if i32(field_data.ground[entry]) == tile.x && i32(field_data.ground[entry + 1u]) == tile.y {
            let cells = base + slots * 3u + (u32(number) - 1u) * 256u;
            let code = u32(field_data.ground[cells + u32(local.y * 16 + local.x)]);
            return vec2<f32>(f32(code % 512u), f32(code / 512u)) * (1.0 / 256.0);
        }
        at = (at + 1u) & (slots - 1u);
    }
    return vec2<f32>(0.0, 1.0);
}

// GroundTriangles::at: the height and upward normal of the highest triangle under `p`
// (relative to the center), with the CPU's arithmetic on the CPU's numbers; `found` 0
// where no triangle is.
struct MeshGround {
    height: f32,
    normal: vec3<f32>,
    found: u32,
}

// grass_wind::scatter::EDGE_SLACK and STACK_GAP.
const EDGE_SLACK: f32 = 1e-5;
const STACK_GAP: f32 = 1e-4;

fn mesh_ground(p: vec2<f32>) -> MeshGround {
    var out: MeshGround;
    out.found = 0u;
    let size = field_data.params.mesh_size;
    let at = floor((p - field_data.params.mesh_lo) * field_data.params.mesh_inv_cell);
    if !(at.x >= 0.0 && at.y >= 0.0 && at.x < f32(size.x) && at.y < f32(size.y)) {
        return out;
    }
    let base = field_data.params.mesh_offset;
    let cell = base + (u32(at.y) * size.x + u32(at.x)) * 2u;
    let start = u32(field_data.ground[cell]);
    let count = u32(field_data.ground[cell + 1u]);
    let list = base + size.x * size.y * 2u + start;
    for (var k = 0u; k < count; k++) {
        let f = field_data.params.mesh_triangles + u32(field_data.ground[list + k]) * 13u;
        let dx = p.x - field_data.ground[f];
        let dz = p.y - field_data.ground[f + 2u];
        let inv = field_data.ground[f + 12u];
        let u = (dx * field_data.ground[f + 8u] - field_data.ground[f + 6u] * dz) * inv;
        let v = (field_data.ground[f + 3u] * dz - dx * field_data.ground[f + 5u]) * inv;
        if u >= -EDGE_SLACK && v >= -EDGE_SLACK && u + v <= 1.0 + EDGE_SLACK {
            let y = field_data.ground[f + 1u] + u * field_data.ground[f + 4u] + v * field_data.ground[f + 7u];
            if out.found == 0u || y > out.height + STACK_GAP {
                out.found = 1u;
                out.height = y;
                out.normal = vec3<f32>(field_data.ground[f + 9u], field_data.ground[f + 10u], field_data.ground[f + 11u]);
            }
        }
    }
    return out;
}

// The seed of the chunk at `cell`, which its blades' keys are made from (`blade_key`).
fn cell_seed(cell: vec2<u32>) -> u32 {
    let chunk = seed_hash(cell.y ^ seed_hash(cell.x ^ seed_hash(field_data.params.field_key)));
    return seed_hash(chunk ^ 0x68e31da4u);
}

// The key of blade `index` of the chunk at `cell`: every draw of the blade is made from it.
fn blade_key(cell: vec2<u32>, index: u32) -> u32 {
    return seed_hash(index ^ cell_seed(cell));
}

// The seed of chunk number `chunk` (`cell_seed`): once a chunk, the key of each of its
// blades is then one hash (`seed_hash(index ^ seed)`).
fn chunk_seed(chunk: u32) -> u32 {
    let columns = max(field_data.params.columns, 1u);
    let row = chunk / columns;
    return cell_seed(vec2<u32>(chunk - row * columns, row));
}

// The key of blade `index` of chunk number `chunk`.
fn chunk_key(chunk: u32, index: u32) -> u32 {
    return seed_hash(index ^ chunk_seed(chunk));
}

// The key of blade `index` of the chunk in slot `slot`: one hash of the chunk's seed,
// which the slot map keeps after the slots' chunk numbers.
fn slot_key(slot: u32, index: u32) -> u32 {
    return seed_hash(index ^ field_slots[arrayLength(&field_slots) / 2u + slot]);
}

fn make_blade(cell: vec2<u32>, index: u32) -> MadeBlade {
    var made: MadeBlade;
    made.exists = 0u;
    made.patches = vec2<f32>(0.0);
    let key = blade_key(cell, index);
    made.key = key;
    let c = field_data.params.strata;
    let s = index % (c * c);
    let side = field_data.params.chunk_size / f32(c);
    let lo = -field_data.params.half_size + vec2<f32>(cell) * field_data.params.chunk_size;
    let across = vec2<f32>(f32(s % c) + seed_unit(key, 0u), f32(s / c) + seed_unit(key, 1u));
    var p = lo + across * side;
    if field_data.params.clump_size > 0.0 {
        p = clump_place(p);
        if p.x < -field_data.params.half_size.x || p.y < -field_data.params.half_size.y {
            return made;
        }
    }
    if p.x > field_data.params.half_size.x || p.y > field_data.params.half_size.y || index >= field_data.params.per_chunk {
        return made;
    }
    made.place = p;
    // The density's scale (the density map's, times the patches'): FieldSpec::blade_from.
    var keep = 1.0;
    if field_data.params.density_size.x > 0u {
        keep = grid_at(field_data.params.ground_size.x * field_data.params.ground_size.y, field_data.params.density_size, p);
    }
    var tall = 1.0;
    var wide = 1.0;
    var dark = 1.0;
    if field_data.params.patch_size > 0.0 {
        let q = p / field_data.params.patch_size;
        let k = field_data.params.field_key;
        let n = 2.0 * patch_noise(seed_hash(k ^ 0x1b873593u), q) - 1.0;
        let m = 2.0 * patch_noise(seed_hash(k ^ 0x2f1bc7a1u), q) - 1.0;
        made.patches = vec2<f32>(n, m);
        tall = 1.0 + field_data.params.patch_height * n;
        wide = 1.0 + field_data.params.patch_width * n;
        dark = 1.0 + field_data.params.patch_shade * m;
        keep *= clamp((patch_noise(seed_hash(k ^ 0x6a09e667u), q) - field_data.params.patch_bare) / 0.1, 0.0, 1.0);
    }
    // As the CPU: a blade is kept only where its draw is below the scale, so a scale
    // that is not a number keeps none (the grids hold no value that could make one).
    if (field_data.params.density_size.x > 0u || field_data.params.patch_size > 0.0) && !(seed_unit(key, 2u) < keep) {
        return made;
    }
    // The lasting edits, as FieldSpec::blade_from reads them (channel CLEAR, 14).
    let edit = edit_at(p);
    if edit.x > 0.0 && seed_unit(key, 14u) < edit.x {
        return made;
    }
    var y = 0.0;
    var up = vec3<f32>(0.0, 1.0, 0.0);
    if field_data.params.mesh_size.x > 0u {
        let ground = mesh_ground(p);
        if ground.found == 0u {
            return made;
        }
        y = ground.height;
        if field_data.params.follow_normal != 0u {
            up = ground.normal;
        }
    } else if field_data.params.ground_size.x > 0u {
        let step = field_data.params.normal_step;
        y = ground_height(p);
        let dx = ground_height(p + vec2<f32>(step, 0.0)) - ground_height(p - vec2<f32>(step, 0.0));
        let dz = ground_height(p + vec2<f32>(0.0, step)) - ground_height(p - vec2<f32>(0.0, step));
        let normal = vec3<f32>(-dx, 2.0 * step, -dz);
        if field_data.params.follow_normal != 0u && dot(normal, normal) > 0.0 {
            up = normalize(normal);
        }
    }
    // The X axis only orients the ribbon and the bend of a blade without wind (which
    // stands straight whatever it is), so WGSL's sine and cosine are good enough here.
    var yaw = seed_unit(key, 3u) * TAU;
    let local = vec3<f32>(p.x, y, p.y);
    var root = field_data.params.center + local;
    // FieldLayout::placed: a turned or scaled field's blade in the world.
    if field_data.params.turned != 0u {
        root = field_data.params.center + field_data.params.basis * local;
        up = normalize(field_data.params.normal_basis * up);
        yaw += field_data.params.yaw_turn;
    }
    made.blade = FieldBlade(
        root,
        up,
        arc_from_y(vec3<f32>(cos(yaw), 0.0, -sin(yaw)), up),
        pick(field_data.params.height, key, 4u) * tall * edit.y,
        pick(field_data.params.width, key, 5u) * wide,
        pick(field_data.params.stiffness, key, 6u),
        pick(field_data.params.exponent, key, 7u),
        pick(field_data.params.shade, key, 8u) * dark,
    );
    made.exists = 1u;
    return made;
}

// The pose of a blade for the frame: its bend on (x_axis, x_axis × up) and its share of
// the height.
struct BladePose {
    bend: vec4<f32>,
    share: f32,
}

// The model for one blade: the winds at its root, and the trample map there. Trampled or
// cut (docs/model.md's Interaction), each segment bends by its own β⃗_i = c_i · wind + lean;
// else by c_i · k · b along the wind across the blade, which is the same with no lean.
fn blade_pose(blade: FieldBlade) -> BladePose {
    let wind = wind_at(blade.root);
    let pressed = trample_at(blade.root);
    let trampled = pressed.x != 0.0 || pressed.y != 0.0 || pressed.z != 1.0;
    var w: vec3<f32>;
    var l = vec3<f32>(0.0);
    if trampled {
        let t = trample_bend(wind, vec3<f32>(pressed.x, 0.0, pressed.y), blade.up, blade.stiffness, trample.view.flatten);
        w = t.wind;
        l = t.lean;
    } else {
        let bend = blade_bend(wind, blade.up, blade.x_axis, blade.stiffness);
        w = bend.across * bend.kb;
    }
    let z = cross(blade.x_axis, blade.up);
    var pose: BladePose;
    pose.bend = vec4<f32>(dot(w, blade.x_axis), dot(w, z), dot(l, blade.x_axis), dot(l, z));
    pose.share = pressed.z;
    return pose;
}

struct FieldVertex {
    position: vec3<f32>,
    // Where the vertex was under the previous frame's winds.
    previous: vec3<f32>,
    // The same two, relative to the root (before the root's f32 world position is added,
    // so exact however far the field is from the world origin).
    offset: vec3<f32>,
    previous_offset: vec3<f32>,
    normal: vec3<f32>,
    color: vec4<f32>,
    // The blade's root.
    root: vec3<f32>,
    // Its distance from the camera, over the camera's detail: what its level of detail,
    // its fade and its shadow are measured by (field_vertex; kept_vertex leaves it 0,
    // the cull having measured it).
    distance: f32,
    // Whether its shadow is drawn (the field's shadow range keeps it).
    casts: bool,
    // Where in the field's shadow range its shadow goes (0 at the start, 1 at the end).
    shadow: f32,
    // The share of its width the blade is drawn at at this distance (field_blade_scale).
    scale: f32,
    // Where on the ribbon: across it (0 one edge, 1 the other) and along it (0 root, 1 tip).
    uv: vec2<f32>,
    // 0 where the chunk has no such blade, the field pass did not pose it, or it is not
    // drawn at this level and distance (field_blade_scale): every vertex of it is the same
    // point.
    exists: u32,
}

// The share of a band's progress over which a blade shrinks from its full width to
// nothing (the thin module's SHRINK).
const SHRINK: f32 = 0.25;

// How far `d` is into the band from `start` to `end`: 0 before it, 1 past it.
fn band_progress(d: f32, start: f32, end: f32) -> f32 {
    if end <= start {
        return select(0.0, 1.0, d >= start);
    }
    return clamp((d - start) / (end - start), 0.0, 1.0);
}

// What is left of a blade whose draw is `u` at a band's progress `p` (run to 1 + SHRINK).
fn shrink(u: f32, p: f32) -> f32 {
    return clamp((u + SHRINK - p) / SHRINK, 0.0, 1.0);
}

// The scale of the width of blade `index` of its chunk (0: not drawn), whose key is
// `key`, drawn at `level` by a camera `d` from its root: GrassField::blade_scale, which
// says how. Blade by blade, from its own draw, so no fragment is discarded.
fn field_blade_scale(d: f32, level: u32, index: u32, key: u32) -> f32 {
    return field_blade_scale_at(d, level, index, seed_unit(key, 10u));
}

// The same, for the blade whose level-of-detail draw (channel 10) is `u`.
fn field_blade_scale_at(d: f32, level: u32, index: u32, u: f32) -> f32 {
    var scale = shrink(u, band_progress(d, field_data.params.fade_start, field_data.params.fade_end) * (1.0 + SHRINK));
    if field_data.params.lod == 0u {
        return select(0.0, scale, level == 0u);
    }
    let p = band_progress(d, field_data.params.lod_start, field_data.params.lod_end);
    if index < field_data.params.far_blades {
        if (u < p) != (level == 1u) {
            return 0.0;
        }
    } else if level != 0u {
        return 0.0;
    } else {
        scale *= shrink(u, p * (1.0 + SHRINK));
    }
    if field_data.params.per_chunk == 0u {
        return scale;
    }
    let share = f32(field_data.params.far_blades) / f32(field_data.params.per_chunk);
    return scale / (share + (1.0 - share) * (1.0 - p));
}

// Whether a blade whose root is `d` from the camera, and whose draw in the shadow range
// is `u`, casts a shadow (FieldShadows: Full and Off have no range; Near thins the
// shadows out blade by blade between 3/4 of its distance and all of it).
fn field_casts_shadow(d: f32, u: f32) -> bool {
    return d < field_data.params.shadow_start + (field_data.params.shadow_end - field_data.params.shadow_start) * u;
}

// Whether the field's shadows thin out by each blade's own draw (FieldShadows::Near):
// else a blade casts by its distance alone, and its draw need not be made.
fn shadows_thin_out() -> bool {
    return field_data.params.shadow_end > field_data.params.shadow_start;
}

// A point of a blade's ribbon: the joint's offset from the root, and the unit direction
// along the blade there.
struct Spine {
    offset: vec3<f32>,
    along: vec3<f32>,
}

// The bend `bend` (as BladePose has it) of `blade` as the model's wind and lean vectors.
fn pose_bend(blade: FieldBlade, bend: vec4<f32>) -> TrampleBend {
    let z = cross(blade.x_axis, blade.up);
    return TrampleBend(blade.x_axis * bend.x + z * bend.y, blade.x_axis * bend.z + z * bend.w);
}

// Joint `joint` of the blade whose instance starts at `at`, of height `h`, standing along
// `up`, from its joints now (`region` 0) or the frame before's (1): its offset, and the
// direction of the segments on either side of it (read, not summed: O(1)).
fn stored_spine(at: u32, region: u32, h: f32, up: vec3<f32>, joint: u32) -> Spine {
    let n = field_data.params.segments;
    let first = at + INSTANCE_HEAD + select(0u, region, keeps_previous()) * joint_words();
    let here = stored_joint(first, joint, h);
    var along = vec3<f32>(0.0);
    if joint > 0u {
        along += here - stored_joint(first, joint - 1u, h);
    }
    if joint < n {
        along += stored_joint(first, joint + 1u, h) - here;
    }
    if dot(along, along) <= 0.0 {
        along = up;
    }
    return Spine(here, normalize(along));
}

// What the blade keyed `key` is (GrassField::blade_plant): 0 grass, 1 a flower, 2 a seed
// head.
fn field_plant(key: u32) -> u32 {
    // No plants (the default): no draw to make.
    if field_data.params.flowers + field_data.params.seed_heads <= 0.0 {
        return 0u;
    }
    let u = seed_unit(key, 13u);
    if u < field_data.params.flowers {
        return 1u;
    }
    if u < field_data.params.flowers + field_data.params.seed_heads {
        return 2u;
    }
    return 0u;
}

// Half the ribbon's width at `s` of its length, of a blade of root width `width` that is
// `plant` (GrassField::ribbon_half_width).
fn field_half_width(plant: u32, width: f32, s: f32) -> f32 {
    let n = f32(field_data.params.segments);
    if plant == 1u && s * n > n - 1.5 {
        return field_data.params.flower_size * 0.5;
    }
    if plant == 2u && s > 0.6 {
        let t = (s - 0.6) / (1.0 - 0.6);
        return width * 0.5 * (0.5 + (1.8 - 0.5) * sin(3.14159265358979 * t));
    }
    if plant != 0u {
        return width * 0.5 * 0.5;
    }
    return width * 0.5 * (1.0 - s * (1.0 - field_data.params.tip_width));
}

// The colour patches' noise at the made blade `made` (0 to 1; 0 for none): they turn it
// towards their colour by `hue_amount` times it.
fn field_hue_noise(made: MadeBlade) -> f32 {
    if field_data.params.hue_size > 0.0 {
        return patch_noise(seed_hash(field_data.params.field_key ^ 0x3c6ef372u), made.place / field_data.params.hue_size);
    }
    return 0.0;
}

// Whether the blade keyed `key` is dead (FieldDryness::dead).
fn field_dead(key: u32) -> bool {
    return field_data.params.dead > 0.0 && seed_unit(key, 11u) < field_data.params.dead;
}

// The colour at `s` of its length (0 root, 1 tip) of a blade that is `plant`, `dead` or
// not, and turned `turn` by the colour patches, before its shade:
// GrassField::blade_color.
fn field_color(plant: u32, dead: bool, turn: f32, s: f32) -> vec4<f32> {
    let n = f32(field_data.params.segments);
    if plant == 2u && s > 0.6 {
        return field_data.params.seed_color;
    }
    // The colour patches turn the tip (and a flower's head) towards their colour.
    if plant == 1u && s * n > n - 1.5 {
        return mix(field_data.params.flower_color, field_data.params.hue_color, turn);
    }
    let tip = mix(field_data.params.tip_color, field_data.params.hue_color, turn * field_data.params.hue_grass);
    let green = mix(field_data.params.root_color, tip, s);
    if dead {
        return mix(field_data.params.dry_color * vec4<f32>(0.7, 0.7, 0.7, 1.0), field_data.params.dry_color, s);
    }
    if field_data.params.dry_tips > 0.0 && s > 1.0 - field_data.params.dry_tips {
        return mix(green, field_data.params.dry_color, (s - (1.0 - field_data.params.dry_tips)) / field_data.params.dry_tips);
    }
    return green;
}

// The point of `plant`'s ribbon at `joint`: the spine's, except a flower's last joint
// but one, which stands `flower_size` (at most a segment) below its tip, so its head
// is as long as it is wide. `share`: the share of its height H a cut leaves.
fn ribbon_spine(at: u32, region: u32, h: f32, up: vec3<f32>, plant: u32, share: f32, joint: u32) -> Spine {
    let n = field_data.params.segments;
    if plant != 1u || joint + 1u != n || n < 2u {
        return stored_spine(at, region, h, up, joint);
    }
    let tip = stored_spine(at, region, h, up, n);
    let head = min(field_data.params.flower_size, h * share / f32(n));
    return Spine(tip.offset - tip.along * head, tip.along);
}

// The unit direction across a ribbon whose spine runs along `along`, of a blade whose X
// axis is `x_axis`, turned `twist` radians about it.
fn ribbon_across(x_axis: vec3<f32>, along: vec3<f32>, twist: f32) -> vec3<f32> {
    var across = x_axis - along * dot(x_axis, along);
    if dot(across, across) <= 1e-12 {
        across = cross(along, vec3<f32>(0.0, 0.0, 1.0));
    }
    across = normalize(across);
    if twist != 0.0 {
        across = across * cos(twist) + cross(along, across) * sin(twist);
    }
    return across;
}

// The vertex at `place` (as the mesh names it) of the chunk in slot `slot`, seen from
// `eye` (the camera's position, which the blade's level, thinning and fade are measured
// from, over the camera's detail), laid out from the blade's instance alone: no blade is
// made and no joint summed here. Its previous position is laid out only where `previous`
// is true (the motion vector prepass) and the instances keep it.
fn field_vertex(slot: u32, place: vec3<f32>, previous: bool, eye: vec3<f32>) -> FieldVertex {
    var out: FieldVertex;
    out.exists = 0u;
    let chunk = field_slots[slot];
    if chunk == 0xffffffffu {
        return out;
    }
    let index = u32(place.x);
    let at = (slot * field_data.params.per_chunk + index) * instance_words();
    let h = bitcast<f32>(field_instances[at + 3u]);
    if !(h > 0.0) {
        return out;
    }
    let key = slot_key(slot, index);
    let d = distance(eye, instance_vec3(at)) / camera_detail(eye);
    let scale = field_blade_scale_at(d, u32(place.z), index, seed_unit(key, 10u));
    if scale <= 0.0 {
        return out;
    }
    out = lay_out(at, key, place, previous, scale, true);
    out.distance = d;
    out.shadow = seed_unit(key, 9u);
    out.casts = field_casts_shadow(d, out.shadow);
    return out;
}

// The vertex at `place` of the blade keyed `key` whose instance starts at `at`, drawn at
// `scale` of its width (as the cull measured it for the view's camera); its previous
// position where `previous` is true and the instances keep it (else the same as now),
// and its normal, colour and place on the ribbon where `look` is (the main pass and a
// normal prepass; a depth-only pass or a shadow map needs only the position).
fn lay_out(at: u32, key: u32, place: vec3<f32>, previous: bool, scale: f32, look: bool) -> FieldVertex {
    var out: FieldVertex;
    out.exists = 1u;
    out.scale = scale;
    let blade = instance_blade(at, key);
    let h = blade.height;
    let root = blade.root;
    let up = blade.up;
    let x_axis = instance_x_axis(key, up);
    let plant = field_plant(key);
    let k = u32(place.y);
    let joint = k / 2u;
    let side = f32(k % 2u) * 2.0 - 1.0;
    let s = f32(joint) / f32(field_data.params.segments);
    let half = scale * field_half_width(plant, instance_width(key, blade.noise.x), s);
    var twist = 0.0;
    if field_data.params.twist != 0.0 {
        twist = field_data.params.twist * (2.0 * seed_unit(key, 12u) - 1.0) * s;
    }
    let now = ribbon_spine(at, 0u, h, up, plant, blade.noise.w, joint);
    let across = ribbon_across(x_axis, now.along, twist);
    out.offset = now.offset + across * (side * half);
    out.position = root + out.offset;
    out.previous_offset = out.offset;
    out.previous = out.position;
    out.root = root;
    if previous && keeps_previous() {
        let share_then = bitcast<f32>(field_instances[at + INSTANCE_HEAD + 2u * joint_words()]);
        let then = ribbon_spine(at, 1u, h, up, plant, share_then, joint);
        out.previous_offset = then.offset + ribbon_across(x_axis, then.along, twist) * (side * half);
        out.previous = root + out.previous_offset;
    }
    if look {
        // Turned out towards each edge by the rounding: the blade shades as a curved
        // leaf.
        let flat = cross(across, now.along);
        out.normal = normalize(flat * cos(field_data.params.rounding) + across * (side * sin(field_data.params.rounding)));
        out.uv = vec2<f32>(side * 0.5 + 0.5, s);
        let shade = pick(field_data.params.shade, key, 8u) * (1.0 + field_data.params.patch_shade * blade.noise.y);
        let turn = field_data.params.hue_amount * blade.noise.z;
        out.color = field_color(plant, field_dead(key), turn, s) * vec4<f32>(vec3<f32>(shade), 1.0);
    }
    return out;
}

// The blade the field cull kept for the view at `kept` (two words of field_drawn: its
// place in the instances, and the scale it is drawn at, whose sign bit is set where its
// shadow is not drawn), as `lay_out` lays out its vertex at `place`.
fn kept_vertex(kept: u32, place: vec3<f32>, previous: bool, look: bool) -> FieldVertex {
    let blade = field_drawn[2u * kept];
    let bits = field_drawn[2u * kept + 1u];
    let at = blade * instance_words();
    let per_chunk = max(field_data.params.per_chunk, 1u);
    let slot = blade / per_chunk;
    let index = blade - slot * per_chunk;
    var out = lay_out(at, slot_key(slot, index), vec3<f32>(f32(index), place.y, place.z), previous, bitcast<f32>(bits & 0x7fffffffu), look);
    out.casts = (bits & 0x80000000u) == 0u;
    return out;
}
