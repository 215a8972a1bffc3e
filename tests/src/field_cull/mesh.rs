//! A field standing on a mesh, through the real renderer: a slope with a bump on it,
//! a mesh of its own entity, turned and moved, covering most of the field's rectangle.
//! Every blade the camera drew stands on the mesh's triangles, as this test finds them
//! from the mesh's corners in f64, within 1e-4 m, along the triangle's normal; no blade
//! stands where the mesh is not; and the drawn set and roots are the CPU's
//! (`FieldBlades`), blade for blade.

use bevy::mesh::{Indices, PrimitiveTopology};

use super::drawn::{cpu_and_drawn, read_after};
use super::*;
use bevy_grass_wind::field::ReadDrawnBlades;

/// Quads along each side of the test's mesh.
const QUADS: usize = 20;

/// The ground in the mesh's own frame: a slope along X with a bump.
fn height(x: f64, z: f64) -> f64 {
    0.15 * x + 0.8 * (-((x - 1.0).powi(2) + (z + 1.0).powi(2)) / 3.0).exp()
}

/// The mesh's corners in its own frame (X from −6 to 4, Z from −6 to 6), row by row.
fn corners() -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    for k in 0..=QUADS {
        for i in 0..=QUADS {
            let x = -6.0 + 10.0 * i as f64 / QUADS as f64;
            let z = -6.0 + 12.0 * k as f64 / QUADS as f64;
            out.push([x, height(x, z), z]);
        }
    }
    out
}

/// Two triangles a quad, wound counter-clockwise seen from above.
fn indices() -> Vec<u32> {
    let n = QUADS as u32 + 1;
    let mut out = Vec::new();
    for k in 0..QUADS as u32 {
        for i in 0..QUADS as u32 {
            let a = k * n + i;
            out.extend([a, a + n, a + 1, a + 1, a + n, a + n + 1]);
        }
    }
    out
}

/// Where the mesh's entity stands, and how it is turned.
fn placement(at: Vec3) -> Transform {
    Transform::from_translation(at + Vec3::new(0.4, 0.25, -0.3))
        .with_rotation(Quat::from_rotation_y(0.3))
}

/// The mesh's triangles in the world, in f64.
fn world_triangles(at: Vec3) -> Vec<[[f64; 3]; 3]> {
    let t = placement(at);
    let (s, c) = (0.3f64.sin(), 0.3f64.cos());
    let p = t.translation.as_dvec3();
    let to_world = |v: [f64; 3]| {
        // A turn about +Y by 0.3: x' = c x + s z, z' = −s x + c z.
        [
            p.x + c * v[0] + s * v[2],
            p.y + v[1],
            p.z - s * v[0] + c * v[2],
        ]
    };
    let corners = corners();
    indices()
        .chunks_exact(3)
        .map(|t| [0, 1, 2].map(|k| to_world(corners[t[k] as usize])))
        .collect()
}

/// The height and upward unit normal of the highest triangle under (x, z), if any, a
/// point `slack` outside a triangle (in its barycentric coordinates) still on it.
fn ground_at(
    triangles: &[[[f64; 3]; 3]],
    (x, z): (f64, f64),
    slack: f64,
) -> Option<(f64, [f64; 3])> {
    under(triangles, (x, z), slack)
        .into_iter()
        .max_by(|a, b| a.0.total_cmp(&b.0))
}

/// The height and upward unit normal of each triangle under (x, z), as [`ground_at`]
/// takes them.
fn under(triangles: &[[[f64; 3]; 3]], (x, z): (f64, f64), slack: f64) -> Vec<(f64, [f64; 3])> {
    let mut all = Vec::new();
    for [a, b, c] in triangles {
        let (e1, e2) = ([b[0] - a[0], b[2] - a[2]], [c[0] - a[0], c[2] - a[2]]);
        let det = e1[0] * e2[1] - e2[0] * e1[1];
        let (dx, dz) = (x - a[0], z - a[2]);
        let u = (dx * e2[1] - e2[0] * dz) / det;
        let v = (e1[0] * dz - dx * e1[1]) / det;
        if u < -slack || v < -slack || u + v > 1.0 + slack {
            continue;
        }
        let y = a[1] + u * (b[1] - a[1]) + v * (c[1] - a[1]);
        let (f, g) = (
            [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
            [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
        );
        let mut n = [
            f[1] * g[2] - f[2] * g[1],
            f[2] * g[0] - f[0] * g[2],
            f[0] * g[1] - f[1] * g[0],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt() * n[1].signum();
        n = n.map(|v| v / len);
        all.push((y, n));
    }
    all
}

#[test]
fn a_field_on_a_mesh_stands_every_drawn_root_on_its_triangles() {
    let test = "field_cull::mesh::a_field_on_a_mesh_stands_every_drawn_root_on_its_triangles";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    let at = Vec3::new(1.0, 0.5, -1.0);
    let mut t = 3.0;
    // No wind: each blade stands straight along its up, so its drawn tip shows it.
    let mut app = render_app(t);
    let target = grass_wind_tests::render_target(app.world_mut(), 96, 64);
    let camera = app
        .world_mut()
        .spawn((
            Camera3d::default(),
            RenderTarget::Image(target.into()),
            Transform::from_translation(at + Vec3::new(-5.0, 3.0, 6.0))
                .looking_at(at + Vec3::new(2.0, 0.0, -2.0), Vec3::Y),
            ReadDrawnBlades,
        ))
        .id();
    let mut mesh = Mesh::new(
        PrimitiveTopology::TriangleList,
        bevy::asset::RenderAssetUsages::default(),
    );
    let positions: Vec<[f32; 3]> = corners().iter().map(|c| c.map(|v| v as f32)).collect();
    mesh.insert_attribute(Mesh::ATTRIBUTE_POSITION, positions);
    mesh.insert_indices(Indices::U32(indices()));
    mesh.compute_normals();
    let mesh = app.world_mut().resource_mut::<Assets<Mesh>>().add(mesh);
    let material = app
        .world_mut()
        .resource_mut::<Assets<StandardMaterial>>()
        .add(StandardMaterial::default());
    let ground = app
        .world_mut()
        .spawn((
            Mesh3d(mesh.clone()),
            MeshMaterial3d(material),
            placement(at),
        ))
        .id();
    let field = app
        .world_mut()
        .spawn((
            GrassField {
                spec: FieldSpec {
                    half_size: Vec2::splat(6.0),
                    density: 30.0,
                    chunk_size: 2.0,
                    seed: 909,
                    segments: 4,
                    follow_normal: true,
                    ..FieldSpec::default()
                },
                ..GrassField::default()
            }
            .with_mesh_ground(mesh, Some(ground)),
            Transform::from_translation(at),
        ))
        .id();
    app.finish();
    app.cleanup();
    let drawn = read_after(&mut app, camera, &mut t, 2, 0.0);
    let (cpu, gpu) = cpu_and_drawn(&mut app, camera, field, &drawn);
    let (missing, extra, edges) = differences(&cpu, &gpu);
    assert!(
        missing.is_empty() && extra.is_empty(),
        "{} blades the CPU keeps were not drawn ({:?}), {} drawn that it does not keep ({:?})",
        missing.len(),
        missing.iter().take(4).collect::<Vec<_>>(),
        extra.len(),
        extra.iter().take(4).collect::<Vec<_>>()
    );
    assert!(drawn.blades.len() > 300, "{} drawn", drawn.blades.len());
    let triangles = world_triangles(at);
    let ids: Vec<BladeId> = drawn.blades.iter().map(|b| b.id).collect();
    let world = app.world_mut();
    let answers = super::drawn::answers_of(world, field, ids);
    let (mut worst_y, mut worst_up) = (0.0f64, 0.0f64);
    for (b, answer) in drawn.blades.iter().zip(answers) {
        let blade = answer.unwrap_or_else(|| panic!("FieldBlades knows {:?}", b.id));
        assert!(
            (b.root - blade.root).length() <= 1e-5,
            "blade {:?}: drawn root {}, the CPU's {}",
            b.id,
            b.root,
            blade.root
        );
        let (x, z) = (f64::from(b.root.x), f64::from(b.root.z));
        let (y, n) = ground_at(&triangles, (x, z), 1e-6)
            .unwrap_or_else(|| panic!("blade {:?} drawn at {} off the mesh", b.id, b.root));
        let dy = (f64::from(b.root.y) - y).abs();
        worst_y = worst_y.max(dy);
        assert!(
            dy <= 1e-4,
            "blade {:?}: drawn at height {}, the mesh is at {y} ({dy:e} m off)",
            b.id,
            b.root.y
        );
        // Along the triangle's normal: the CPU's up, and the GPU's (its straight tip). A
        // root on an edge stands on either triangle that meets there (the first in the
        // mesh's order, both sides alike): its up is the normal of one of them.
        let tip = b.joints.last().expect("a tip").normalize().as_dvec3();
        let up = blade.up.as_dvec3();
        let normals: Vec<bevy::math::DVec3> = under(&triangles, (x, z), 1e-4)
            .into_iter()
            .map(|(_, n)| n.into())
            .collect();
        let off = |v: bevy::math::DVec3| {
            normals
                .iter()
                .map(|n| (v - *n).length())
                .fold(f64::INFINITY, f64::min)
        };
        worst_up = worst_up.max(off(tip));
        assert!(off(up) < 1e-5, "blade {:?}: up {up}, normal {n:?}", b.id);
        assert!(
            off(tip) < 1e-3,
            "blade {:?}: drawn along {tip}, normal {n:?}",
            b.id
        );
    }
    // Where the mesh is not, no blade stands: of the blades a flat field would have in
    // the field's rectangle, those off the mesh are none of the CPU's either.
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    assert!(layout.mesh.is_some(), "built on the mesh");
    let flat = FieldLayout {
        mesh: None,
        ..layout.clone()
    };
    let (mut off, mut on, mut rim) = (0, 0, 0);
    for (id, blade) in flat.blades() {
        let p = (f64::from(blade.root.x), f64::from(blade.root.z));
        let covered = ground_at(&triangles, p, -1e-4).is_some();
        let kept = layout.blade(id).is_some();
        if covered != ground_at(&triangles, p, 1e-4).is_some() {
            // Within a hair of the mesh's rim: either way.
            rim += 1;
        } else if covered {
            on += 1;
            assert!(
                kept,
                "blade {id:?} on the mesh at {} has no blade",
                blade.root
            );
        } else {
            off += 1;
            assert!(!kept, "blade {id:?} off the mesh at {} stands", blade.root);
        }
    }
    assert!(off > 100 && on > 1000, "{off} off the mesh, {on} on it");
    eprintln!(
        "{test}: {} blades drawn on the mesh, the CPU's own ({edges} at the frustum's edge); \
         worst root {worst_y:e} m off the mesh, worst drawn up {worst_up:e} off its normal; \
         {off} of the rectangle's {} blades off the mesh stand nowhere ({rim} at its rim)",
        drawn.blades.len(),
        off + on + rim
    );
}
