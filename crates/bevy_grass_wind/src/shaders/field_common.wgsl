// A GPU grass field's blades and its vertices: each vertex of a chunk's mesh names its
// blade (position.x, counted from the chunk's first blade, the mesh tag) and its place
// on the ribbon (position.y: two vertices a joint); the blade is bent by the model here.
#define_import_path bevy_grass_wind::field

#import bevy_grass_wind::model::{
    FieldBladeRaw, unpack_field_blade, wind_at, blade_bend, segment_offset, influence_coefficient
}

// The field's settings (bevy_grass_wind::field::FieldParams).
struct FieldParams {
    root_color: vec4<f32>,
    tip_color: vec4<f32>,
    segments: u32,
    curve: u32,
    tip_width: f32,
    pad_x: u32,
}

@group(#{MATERIAL_BIND_GROUP}) @binding(104) var<storage, read> field_blades: array<FieldBladeRaw>;
@group(#{MATERIAL_BIND_GROUP}) @binding(105) var<uniform> field: FieldParams;

struct FieldVertex {
    position: vec3<f32>,
    normal: vec3<f32>,
    color: vec4<f32>,
}

fn field_vertex(first_blade: u32, place: vec3<f32>) -> FieldVertex {
    let blade = unpack_field_blade(field_blades[first_blade + u32(place.x)]);
    let k = u32(place.y);
    let joint = k / 2u;
    let side = f32(k % 2u) * 2.0 - 1.0;
    let n = field.segments;
    let bend = blade_bend(wind_at(blade.root), blade.up, blade.x_axis, blade.stiffness);
    let length = blade.height / f32(n);
    // The joints up to this one, from the root, as the CPU sums them; and the segments
    // on either side of it, for the ribbon's direction there.
    var offset = vec3<f32>(0.0);
    var before = vec3<f32>(0.0);
    var after = vec3<f32>(0.0);
    for (var s = 1u; s <= n; s++) {
        let step = segment_offset(bend, blade.up, length, influence_coefficient(s, n, field.curve, blade.exponent));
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
    return out;
}
