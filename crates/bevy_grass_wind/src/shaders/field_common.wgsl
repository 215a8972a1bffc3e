// A GPU grass field's blades and its vertices: each vertex of a chunk's mesh names its
// blade (position.x, counted from the chunk's first blade, the mesh tag) and its place
// on the ribbon (position.y: two vertices a joint, 2 × joint + side, so a far mesh drawn
// through fewer joints names the same ones) and its level of detail (position.z: 0 near,
// 1 far); the blade is bent by the model here.
#define_import_path bevy_grass_wind::field

#import bevy_grass_wind::model::{
    FieldBladeRaw, unpack_field_blade, wind_at, blade_bend, segment_offset, influence_coefficient,
    trample_at, trample_bend, trampled_offset, trample
}

// The field's settings (bevy_grass_wind::field::FieldParams).
struct FieldParams {
    root_color: vec4<f32>,
    tip_color: vec4<f32>,
    segments: u32,
    curve: u32,
    tip_width: f32,
    lod: u32,
    lod_start: f32,
    lod_end: f32,
    fade_start: f32,
    fade_end: f32,
}

@group(#{MATERIAL_BIND_GROUP}) @binding(104) var<storage, read> field_blades: array<FieldBladeRaw>;
@group(#{MATERIAL_BIND_GROUP}) @binding(105) var<uniform> field: FieldParams;

struct FieldVertex {
    position: vec3<f32>,
    normal: vec3<f32>,
    color: vec4<f32>,
    // The blade's root, which its dither is measured from.
    root: vec3<f32>,
    level: u32,
}

// How far into a fade from `start` to `end` the distance `d` is, in Bevy's 16 dither
// steps: 0 before it, 16 past it.
fn fade_steps(d: f32, start: f32, end: f32) -> i32 {
    if end <= start {
        return select(0, 16, d >= start);
    }
    return clamp(i32(round((d - start) / (end - start) * 16.0)), 0, 16);
}

// The dither level of a blade whose root is `d` from the camera, in Bevy's terms
// (pbr_functions::visibility_range_dither): 0 drawn, 1 to 15 fading out, 16 gone, −16 to
// −1 fading in. The near level fades out over the LOD margin while the far one fades in
// with the complementary pattern, so a blade both draw stays whole; both fade out with
// the field's fade.
fn field_dither(d: f32, level: u32) -> i32 {
    let out = fade_steps(d, field.fade_start, field.fade_end);
    if field.lod == 0u {
        return out;
    }
    let lod = fade_steps(d, field.lod_start, field.lod_end);
    if level == 0u {
        return max(out, lod);
    }
    if lod < 16 {
        return lod - 16;
    }
    return out;
}

fn field_vertex(first_blade: u32, place: vec3<f32>) -> FieldVertex {
    let blade = unpack_field_blade(field_blades[first_blade + u32(place.x)]);
    let k = u32(place.y);
    let joint = k / 2u;
    let side = f32(k % 2u) * 2.0 - 1.0;
    let n = field.segments;
    let wind = wind_at(blade.root);
    let bend = blade_bend(wind, blade.up, blade.x_axis, blade.stiffness);
    // Trampled or cut (MODEL.md's Interaction): each segment bends by its own β⃗_i.
    let pressed = trample_at(blade.root);
    let trampled = pressed.x != 0.0 || pressed.y != 0.0 || pressed.z != 1.0;
    let lean = trample_bend(wind, vec3<f32>(pressed.x, 0.0, pressed.y), blade.up, blade.stiffness, trample.view.flatten);
    let length = blade.height * pressed.z / f32(n);
    // The joints up to this one, from the root, as the CPU sums them; and the segments
    // on either side of it, for the ribbon's direction there.
    var offset = vec3<f32>(0.0);
    var before = vec3<f32>(0.0);
    var after = vec3<f32>(0.0);
    for (var s = 1u; s <= n; s++) {
        let c = influence_coefficient(s, n, field.curve, blade.exponent);
        var step: vec3<f32>;
        if trampled {
            step = trampled_offset(lean, blade.up, length, c);
        } else {
            step = segment_offset(bend, blade.up, length, c);
        }
        if s <= joint {
            offset += step;
            before = step;
        } else {
            after = step;
            break;
        }
    }
    var along = before + after;
    if dot(along, along) <= 0.0 {
        along = blade.up;
    }
    along = normalize(along);
    var across = blade.x_axis - along * dot(blade.x_axis, along);
    if dot(across, across) <= 1e-12 {
        across = cross(along, vec3<f32>(0.0, 0.0, 1.0));
    }
    across = normalize(across);
    let s = f32(joint) / f32(n);
    let half = blade.width * 0.5 * (1.0 - s * (1.0 - field.tip_width));
    var out: FieldVertex;
    out.position = blade.root + offset + across * (side * half);
    out.normal = cross(across, along);
    out.color = mix(field.root_color, field.tip_color, s) * vec4<f32>(vec3<f32>(blade.shade), 1.0);
    out.root = blade.root;
    out.level = u32(place.z);
    return out;
}
