// The blade-and-wind model on the GPU: the same operations, in the same order, as the
// fast solver of `grass_wind::batch` and the winds of `grass_wind::world`, reading the
// frame's winds as `grass_wind::gpu::GpuWinds` packs them.
//
// The shader never evaluates Hash and never sees the absolute time: each layer carries
// x0 = t/Δt − j0 (`whole_steps` + `time_in_steps`) and its table Hash(j0), Hash(j0 + 1),
// … (built on the CPU in f64), x0 taken from a local origin near the blades (docs/model.md's
// GPU section) where the field pass sets `grass_layer_base`.
// Sine and cosine come from the fast solver's polynomial (only +, −, ×), not WGSL's
// `sin`/`cos`, whose error bound is too loose to match the CPU.
//
// The winds are at bindings 100 to 103 of the material's bind group, or of the group the
// shader def GRASS_WIND_GROUP names (a compute pass of its own).
#define_import_path bevy_grass_wind::model

const HALF_PI: f32 = 1.5707963267948966;
const TAU: f32 = 6.283185307179586;

// A wind resolved for the frame (grass_wind::gpu::GpuWind).
struct GpuWind {
    origin: vec3<f32>,
    region: u32,
    direction: vec3<f32>,
    strength: f32,
    extents: vec3<f32>,
    falloff: f32,
    mean: f32,
    wave_speed: f32,
    radial: u32,
    first_layer: u32,
    layer_count: u32,
    pad_x: u32,
    pad_y: u32,
    pad_z: u32,
}

// One layer of a wind with the frame's time in it (grass_wind::gpu::GpuLayer): a point
// r feels x = whole_steps + time_in_steps − ((r − o)·d)/(c·Δt), o = (origin_x, 0,
// origin_z), steps from the table's first.
struct GpuLayer {
    weight: f32,
    step: f32,
    time_in_steps: f32,
    first_hash: u32,
    hash_count: u32,
    whole_steps: i32,
    origin_x: f32,
    origin_z: f32,
}

// One cell of the trample map (grass_wind::trample::gpu::record): times relative to
// the view's reference time, the cut as its depth 1 − κ, so zeros are untouched grass.
struct TrampleRecord {
    i: i32,
    k: i32,
    depth: f32,
    dx: f32,
    dz: f32,
    stamped: f32,
    cut: f32,
    cut_at: f32,
}

// A window of cells around a camera: its first cell and that cell's corner (X, Z).
struct TrampleWindow {
    origin: vec2<i32>,
    corner: vec2<f32>,
}

// The map's settings, the time and the windows (grass_wind::trample::gpu::TrampleView).
struct TrampleView {
    time: f32,
    cell_size: f32,
    recovery: f32,
    regrow: f32,
    flatten: f32,
    side: u32,
    windows: u32,
    pad: u32,
    origins: array<TrampleWindow, 8>,
}

// The trample map on the GPU, in one buffer (a shader stage may bind only 8): the view,
// then the windows' records.
struct TrampleBuffer {
    view: TrampleView,
    cells: array<TrampleRecord>,
}

// Where the layers this invocation reads start in `grass_layers`: 0 for the frame's own
// (taken from the world origin); the field pass points it at its chunk's copies, taken
// from the chunk's local origin (GpuWinds::local_layers).
var<private> grass_layer_base: u32 = 0u;

const REGION_NONE: u32 = 0u;
const REGION_SPHERE: u32 = 1u;

#ifdef GRASS_WIND_GROUP
@group(#{GRASS_WIND_GROUP}) @binding(100) var<storage, read> grass_winds: array<GpuWind>;
@group(#{GRASS_WIND_GROUP}) @binding(101) var<storage, read> grass_layers: array<GpuLayer>;
@group(#{GRASS_WIND_GROUP}) @binding(102) var<storage, read> grass_hashes: array<f32>;
// x: how many winds of `grass_winds` are in use.
@group(#{GRASS_WIND_GROUP}) @binding(103) var<uniform> grass_wind_count: vec4<u32>;
@group(#{GRASS_WIND_GROUP}) @binding(106) var<storage, read> trample: TrampleBuffer;
#else
@group(#{MATERIAL_BIND_GROUP}) @binding(106) var<storage, read> trample: TrampleBuffer;
@group(#{MATERIAL_BIND_GROUP}) @binding(100) var<storage, read> grass_winds: array<GpuWind>;
@group(#{MATERIAL_BIND_GROUP}) @binding(101) var<storage, read> grass_layers: array<GpuLayer>;
@group(#{MATERIAL_BIND_GROUP}) @binding(102) var<storage, read> grass_hashes: array<f32>;
@group(#{MATERIAL_BIND_GROUP}) @binding(103) var<uniform> grass_wind_count: vec4<u32>;
#endif

// sin θ and cos θ for θ ∈ [−π/4, π/4]: batch's Horner forms of the Taylor series.
fn sin_cos_half(theta: f32) -> vec2<f32> {
    let x2 = theta * theta;
    let s = theta
        * (1.0
            + x2 * (-0.16666667
                + x2 * (0.008333334 + x2 * (-0.0001984127 + x2 * 2.7557319e-6))));
    let c = 1.0 + x2 * (-0.5 + x2 * (0.041666668 + x2 * (-0.0013888889 + x2 * 2.4801588e-5)));
    return vec2<f32>(s, c);
}

// sin α and cos α for α ∈ [−π/2, π/2], from the half angle; cos α ≥ 0.
fn sin_cos_clamped(alpha: f32) -> vec2<f32> {
    let h = sin_cos_half(0.5 * alpha);
    return vec2<f32>(2.0 * h.x * h.y, max(1.0 - 2.0 * h.x * h.x, 0.0));
}

// A segment's step (sin α, cos α) for its coefficient c on a blade of k · b = kb.
fn segment_step(c: f32, kb: f32) -> vec2<f32> {
    return sin_cos_clamped(clamp(c * kb, -HALF_PI, HALF_PI));
}

// (π/2) · Influence(i/N) for segment i (1 … N): curve 0 linear, 1 S^p, 2 S^p + S.
fn influence_coefficient(i: u32, n: u32, curve: u32, p: f32) -> f32 {
    let s = f32(i) / f32(n);
    var influence = s;
    if curve == 1u {
        influence = pow(s, p);
    } else if curve == 2u {
        influence = pow(s, p) + s;
    }
    return HALF_PI * influence;
}

// One layer's term weight · F at `shift` seconds before the layer's time (for a point
// `shift` · c along the wind from the layer's origin).
//
// The CPU's table covers every felt time of every field with a step of margin at each
// end, so x stays inside it. A range wider than a table holds (MAX_TABLE_STEPS) is held
// at the table's edge: x is clamped to it, as `WindTable` does on the CPU, so F is held
// at the end value, never read with a fraction from another step. The whole steps are
// added as integers, so a long table loses no precision at its far end.
fn layer_term(layer: GpuLayer, shift: f32) -> f32 {
    if layer.hash_count < 2u {
        return 0.0;
    }
    let top = i32(layer.hash_count) - 1;
    let y = layer.time_in_steps - shift / layer.step;
    let below = floor(y);
    // Clamped before the conversion to what an i32 holds beside whole_steps (which the
    // CPU keeps within ±2^30): the sum cannot overflow, and past the table either way
    // is its edge.
    var k = layer.whole_steps + i32(clamp(below, -1e9, 1e9));
    var u = y - below;
    if k < 0 {
        k = 0;
        u = 0.0;
    } else if k >= top {
        k = top - 1;
        u = 1.0;
    }
    let a = grass_hashes[layer.first_hash + u32(k)];
    let b = grass_hashes[layer.first_hash + u32(k) + 1u];
    let s = u * u * (3.0 - 2.0 * u);
    return layer.weight * (a + (b - a) * s);
}

// The horizontal wind vector one wind gives a point at `position`.
fn wind_vector(wind: GpuWind, position: vec3<f32>) -> vec3<f32> {
    var direction = wind.direction;
    var weight = 1.0;
    let offset = position - wind.origin;
    if wind.region != REGION_NONE {
        var depth: f32;
        if wind.region == REGION_SPHERE {
            depth = wind.extents.x - length(offset);
        } else {
            let d = wind.extents - abs(offset);
            depth = min(d.x, min(d.y, d.z));
        }
        if depth < 0.0 {
            return vec3<f32>(0.0);
        }
        if wind.falloff > 0.0 {
            weight = min(depth / wind.falloff, 1.0);
        }
        if weight == 0.0 {
            return vec3<f32>(0.0);
        }
        if wind.radial != 0u {
            let across = vec3<f32>(offset.x, 0.0, offset.z);
            let length_squared = dot(across, across);
            direction = vec3<f32>(0.0);
            if length_squared > 0.0 {
                direction = across * inverseSqrt(length_squared);
            }
        }
    }
    // Spatial waves: the point feels the wind of (r·d)/c seconds ago, the (o·d)/c of its
    // layers' origin o already in their time, so only the small r − o is formed here.
    var omega = 0.0;
    for (var l = 0u; l < wind.layer_count; l++) {
        let layer = grass_layers[grass_layer_base + wind.first_layer + l];
        var shift = 0.0;
        if wind.wave_speed > 0.0 {
            var along: f32;
            if wind.radial != 0u {
                along = length(vec3<f32>(offset.x, 0.0, offset.z));
            } else {
                let from_origin = position - vec3<f32>(layer.origin_x, 0.0, layer.origin_z);
                along = dot(from_origin, wind.direction);
            }
            shift = along / wind.wave_speed;
        }
        omega += layer_term(layer, shift);
    }
    omega = clamp(omega, -1.0, 1.0);
    let value = wind.strength * clamp(wind.mean + omega, -1.0, 1.0);
    return direction * (value * weight);
}

// The bend a blade rooted at `root` feels: every wind's vector added, the sum's length
// clamped to 1.
fn wind_at(root: vec3<f32>) -> vec3<f32> {
    var sum = vec3<f32>(0.0);
    let count = min(grass_wind_count.x, arrayLength(&grass_winds));
    for (var w = 0u; w < count; w++) {
        sum += wind_vector(grass_winds[w], root);
    }
    let length_squared = dot(sum, sum);
    if length_squared > 1.0 {
        sum = sum / sqrt(length_squared);
    }
    return sum;
}

// A blade's bending plane under `wind`: the unit direction it bends toward, and k · b.
struct Bend {
    across: vec3<f32>,
    kb: f32,
}

fn blade_bend(wind: vec3<f32>, up: vec3<f32>, x_axis: vec3<f32>, stiffness: f32) -> Bend {
    let across_wind = wind - up * dot(wind, up);
    let length_squared = dot(across_wind, across_wind);
    if length_squared > 1e-18 {
        let l = sqrt(length_squared);
        return Bend(across_wind / l, stiffness * min(l, 1.0));
    }
    return Bend(x_axis, 0.0);
}

// The step from joint i − 1 to joint i (i = 1 … N) of a blade of segment length
// `length`, bent by `bend`, standing along `up`.
fn segment_offset(bend: Bend, up: vec3<f32>, length: f32, c: f32) -> vec3<f32> {
    let step = segment_step(c, bend.kb);
    return (bend.across * length) * step.x + (up * length) * step.y;
}

// One blade of a GPU field (grass_wind::gpu::FieldBlade), as bevy_grass_wind::field
// makes it from the seed, with its X axis.
struct FieldBlade {
    root: vec3<f32>,
    up: vec3<f32>,
    x_axis: vec3<f32>,
    height: f32,
    width: f32,
    stiffness: f32,
    exponent: f32,
    shade: f32,
}

// `v` turned by the shortest arc that takes +Y to the unit `up` (up.y > 0).
fn arc_from_y(v: vec3<f32>, up: vec3<f32>) -> vec3<f32> {
    let q = normalize(vec4<f32>(up.z, 0.0, -up.x, 1.0 + up.y));
    let t = 2.0 * cross(q.xyz, v);
    return v + q.w * t + cross(q.xyz, t);
}

// R(Δ) = 1 − Smooth(clamp(Δ / period, 0, 1)).
fn trample_recovery(elapsed: f32, period: f32) -> f32 {
    let u = clamp(elapsed / period, 0.0, 1.0);
    return 1.0 - u * u * (3.0 - 2.0 * u);
}

// T(t) · e (X, Z) and h of the cell at (li, lk) in window w (counted from its first
// cell): untouched grass, (0, 0, 1), where the window's record names another cell.
fn trample_cell(w: u32, li: i32, lk: i32) -> vec3<f32> {
    let side = i32(trample.view.side);
    let window = trample.view.origins[w];
    let i = window.origin.x + li;
    let k = window.origin.y + lk;
    let slot = w * u32(side * side) + u32(((i % side) + side) % side) * u32(side)
        + u32(((k % side) + side) % side);
    let r = trample.cells[slot];
    if r.i != i || r.k != k {
        return vec3<f32>(0.0, 0.0, 1.0);
    }
    var a = vec2<f32>(0.0);
    if r.depth != 0.0 {
        a = vec2<f32>(r.dx, r.dz) * (r.depth * trample_recovery(trample.view.time - r.stamped, trample.view.recovery));
    }
    var share = 1.0;
    if r.cut > 0.0 {
        share = 1.0 - r.cut * trample_recovery(trample.view.time - r.cut_at, trample.view.regrow);
    }
    return vec3<f32>(a, share);
}

// The trample vector a⃗ (X, Z) and the height share h at ground point `p`, bilinear
// over the four cell centers around it, from the first window that holds all four;
// untouched grass, (0, 0, 1), outside every window.
fn trample_at(p: vec3<f32>) -> vec3<f32> {
    let count = min(trample.view.windows, 8u);
    let top = f32(trample.view.side) - 1.0;
    for (var w = 0u; w < count; w++) {
        // From the window's corner, so the cell and its fraction keep their precision
        // far from the origin.
        let local = (p.xz - trample.view.origins[w].corner) / trample.view.cell_size - 0.5;
        if !(all(local >= vec2<f32>(0.0)) && all(local < vec2<f32>(top))) {
            continue;
        }
        let c = floor(local);
        let f = local - c;
        let li = i32(c.x);
        let lk = i32(c.y);
        return trample_cell(w, li, lk) * ((1.0 - f.x) * (1.0 - f.y))
            + trample_cell(w, li + 1, lk) * (f.x * (1.0 - f.y))
            + trample_cell(w, li, lk + 1) * ((1.0 - f.x) * f.y)
            + trample_cell(w, li + 1, lk + 1) * (f.x * f.y);
    }
    return vec3<f32>(0.0, 0.0, 1.0);
}

// A trampled blade's bend (docs/model.md's β⃗_i): β⃗_i = c_i · wind + lean, c_i =
// (π/2) · Influence(S_i).
struct TrampleBend {
    wind: vec3<f32>,
    lean: vec3<f32>,
}

// The bend of a blade of stiffness `stiffness` standing along `up` under the wind
// vector `wind` and the trample vector `push` (horizontal), flattened by `flatten`.
fn trample_bend(wind: vec3<f32>, push: vec3<f32>, up: vec3<f32>, stiffness: f32, flatten: f32) -> TrampleBend {
    let w = wind - up * dot(wind, up);
    let t = push - up * dot(push, up);
    let wl = length(w);
    let tl = length(t);
    var w_dir = vec3<f32>(0.0);
    if wl > 0.0 {
        w_dir = w / wl;
    }
    var t_dir = vec3<f32>(0.0);
    if tl > 0.0 {
        t_dir = t / tl;
    }
    // docs/model.md: a = min(‖a⃗‖, 1), the trample's own length, before the projection.
    let a = min(length(push), 1.0);
    return TrampleBend(w_dir * ((1.0 - a) * stiffness * min(wl, 1.0)), t_dir * (a * flatten * HALF_PI));
}

// The step from joint i − 1 to joint i of a trampled blade: the angle from `up` is
// α = min(‖β⃗‖, π/2), toward β⃗.
fn trampled_offset(bend: TrampleBend, up: vec3<f32>, segment: f32, c: f32) -> vec3<f32> {
    let beta = bend.wind * c + bend.lean;
    let magnitude = length(beta);
    var g = vec3<f32>(0.0);
    if magnitude > 0.0 {
        g = beta / magnitude;
    }
    let step = sin_cos_clamped(min(magnitude, HALF_PI));
    return (g * segment) * step.x + (up * segment) * step.y;
}
