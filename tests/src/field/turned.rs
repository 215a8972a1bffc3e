//! A field turned and scaled by its entity's transform, without a renderer: its blades
//! are the same field's unturned blades carried through the transform (roots, ups and
//! yaws), its chunk boxes hold them, `nearest` and the lasting edits work in the world
//! and turn with it, and its chunks stream round a camera in its own frame.

use super::*;
use bevy_grass_wind::field::{EditAction, FieldChunks, GrassBrush, GrassEdit};

/// Where the fields stand.
const AT: Vec3 = Vec3::new(3.0, 0.4, -2.0);

fn field() -> GrassField {
    GrassField {
        spec: FieldSpec {
            half_size: Vec2::new(6.0, 4.0),
            density: 20.0,
            chunk_size: 2.0,
            seed: 77,
            ..FieldSpec::default()
        },
        ..GrassField::default()
    }
    .with_heights(|p| 0.1 * p.x + 0.05 * p.y * p.y)
}

/// The layout a field at `AT` placed by `turn` builds.
fn built(app: &mut App, turn: Transform) -> (Entity, FieldLayout) {
    let entity = app.world_mut().spawn((field(), turn)).id();
    for _ in 0..3 {
        app.update();
    }
    let layout = app
        .world()
        .get::<FieldLayout>(entity)
        .expect("built")
        .clone();
    (entity, layout)
}

#[test]
fn a_turned_or_scaled_fields_blades_are_its_unturned_ones_carried_through_its_transform() {
    let mut app = app(1.0);
    let (_, plain) = built(&mut app, Transform::from_translation(AT));
    assert!(!plain.is_turned());
    let plain_blades = plain.blades();
    assert!(plain_blades.len() > 1500, "{}", plain_blades.len());
    for (yaw, scale) in [(30f32, Vec3::ONE), (-115.0, Vec3::new(1.5, 2.0, 0.8))] {
        let turn = Transform::from_translation(AT)
            .with_rotation(Quat::from_rotation_y(yaw.to_radians()))
            .with_scale(scale);
        let (entity, layout) = built(&mut app, turn);
        assert!(layout.is_turned());
        assert!(
            (layout.yaw() - yaw.to_radians()).abs() < 1e-6,
            "{}",
            layout.yaw()
        );
        let m = turn.compute_affine();
        // The normal's transform: the inverse transpose.
        let n = Mat3::from(m.matrix3).inverse().transpose();
        let turned = layout.blades();
        assert_eq!(turned.len(), plain_blades.len(), "the same blades");
        for ((id, a), (tid, b)) in plain_blades.iter().zip(&turned) {
            assert_eq!(id, tid);
            let want = m.transform_point3(a.root - AT);
            assert!(
                (b.root - want).length() < 1e-5,
                "{id:?}: {} not {want}",
                b.root
            );
            let up = (n * a.up).normalize();
            assert!((b.up - up).length() < 1e-6, "{id:?}: up {} not {up}", b.up);
            let dyaw = (b.yaw - a.yaw - yaw.to_radians()).abs();
            assert!(dyaw < 1e-5, "{id:?}: yaw {} from {}", b.yaw, a.yaw);
            // Blades keep their own sizes whatever the scale.
            assert_eq!((a.height, a.width), (b.height, b.width));
        }
        // Each chunk's box holds its blades, bent any way.
        let (cx, cz) = layout.spec.grid();
        for z in 0..cz {
            for x in 0..cx {
                let (lo, hi) = layout.chunk_box((x, z));
                for blade in layout.chunk((x, z)).blades {
                    let reach = Vec3::splat(blade.height);
                    assert!(
                        (blade.root - reach).cmpge(lo).all()
                            && (blade.root + reach).cmple(hi).all(),
                        "a blade at {} out of its chunk's box {lo}..{hi}",
                        blade.root
                    );
                }
            }
        }
        // The blade nearest a world point is the unturned field's nearest to the point
        // carried back.
        for q in [Vec3::new(4.0, 0.0, -1.0), Vec3::new(0.5, 1.0, -4.5), AT] {
            let back = m.inverse().transform_point3(q) + AT;
            let mine = layout.nearest(q).map(|(id, _)| id);
            let theirs = plain
                .nearest(Vec3::new(back.x, q.y, back.z))
                .map(|(id, _)| id);
            assert!(mine.is_some());
            assert_eq!(mine, theirs, "nearest {q}");
        }
        app.world_mut().despawn(entity);
    }
}

#[test]
fn edits_on_a_turned_field_clear_the_blades_under_the_brush_in_the_world() {
    let mut app = app(1.0);
    let yaw = 30f32.to_radians();
    let turn = Transform::from_translation(AT).with_rotation(Quat::from_rotation_y(yaw));
    let (entity, before) = built(&mut app, turn);
    // A rectangle turned by 50° in the world, and a circle.
    let rect = GrassBrush::Rect {
        center: AT + Vec3::new(1.0, 0.0, 0.5),
        half_size: Vec2::new(2.0, 0.7),
        yaw: 50f32.to_radians(),
    };
    let circle = GrassBrush::Circle {
        center: AT + Vec3::new(-3.0, 0.0, -1.0),
        radius: 1.2,
        falloff: 0.0,
    };
    for brush in [rect, circle] {
        app.world_mut().write_message(GrassEdit {
            field: entity,
            brush,
            action: EditAction::Clear,
        });
    }
    for _ in 0..3 {
        app.update();
    }
    let after = app
        .world()
        .get::<FieldLayout>(entity)
        .expect("built")
        .clone();
    // In the world: inside the rectangle's own axes, or within the circle.
    let under = |p: Vec3| {
        let d = (p - (AT + Vec3::new(1.0, 0.0, 0.5))).xz();
        let (s, c) = 50f32.to_radians().sin_cos();
        let local = Vec2::new(c * d.x - s * d.y, s * d.x + c * d.y);
        let in_rect = local.x.abs() <= 2.0 && local.y.abs() <= 0.7;
        let in_circle = (p - (AT + Vec3::new(-3.0, 0.0, -1.0))).xz().length() <= 1.2;
        in_rect || in_circle
    };
    // A blade within a mask cell (0.25 m) of an outline may go either way.
    let near_edge = |p: Vec3| {
        [-0.25f32, 0.25].iter().any(|&dx| {
            [-0.25f32, 0.25]
                .iter()
                .any(|&dz| under(p + Vec3::new(dx, 0.0, dz)) != under(p))
        })
    };
    let (mut cleared, mut kept) = (0, 0);
    for (id, blade) in before.blades() {
        let now = after.blade(id);
        if near_edge(blade.root) {
            continue;
        }
        if under(blade.root) {
            assert!(
                now.is_none(),
                "{id:?} at {} under the brush stands",
                blade.root
            );
            cleared += 1;
        } else {
            assert_eq!(
                now,
                Some(blade),
                "{id:?} at {} away from the brush",
                blade.root
            );
            kept += 1;
        }
    }
    assert!(
        cleared > 100 && kept > 500,
        "{cleared} cleared, {kept} kept"
    );
}

#[test]
fn a_turned_fields_chunks_stream_round_a_camera_in_its_own_frame() {
    let mut app = app(1.0);
    let wide = FieldSpec {
        half_size: Vec2::splat(40.0),
        density: 1.0,
        chunk_size: 4.0,
        ..FieldSpec::default()
    };
    app.world_mut().spawn((
        Camera3d::default(),
        Transform::from_xyz(20.0, 2.0, 10.0).looking_at(Vec3::new(20.0, 0.0, 0.0), Vec3::Y),
    ));
    let entity = app
        .world_mut()
        .spawn((
            GrassField {
                spec: wide,
                fade_start: Some(6.0),
                fade_distance: 2.0,
                ..GrassField::default()
            },
            Transform::from_rotation(Quat::from_rotation_y(0.6)),
        ))
        .id();
    for _ in 0..4 {
        app.update();
    }
    let layout = app
        .world()
        .get::<FieldLayout>(entity)
        .expect("built")
        .clone();
    let chunks = app
        .world()
        .get::<FieldChunks>(entity)
        .expect("chunks near the camera")
        .entities()
        .to_vec();
    assert!(
        !chunks.is_empty() && chunks.len() < 60,
        "{} chunks",
        chunks.len()
    );
    // Every chunk streamed is within the draw range of the camera (8 m, the fade's end)
    // and a chunk of it, in the world; every chunk the range reaches is streamed.
    let eye = Vec2::new(20.0, 10.0);
    let cells: Vec<(u32, u32)> = chunks
        .iter()
        .map(|&c| {
            app.world()
                .get::<FieldChunkCell>(c)
                .expect("a chunk's cell")
                .0
        })
        .collect();
    let (cx, cz) = layout.spec.grid();
    for z in 0..cz {
        for x in 0..cx {
            // The chunk's own rectangle's box, in the world: its box less the room for
            // its blades.
            let (lo, hi) = layout.chunk_box((x, z));
            let tall = Vec2::splat(2.0 * layout.spec.tallest());
            let (lo, hi) = (lo.xz() + tall, hi.xz() - tall);
            let d = eye.clamp(lo, hi).distance(eye);
            let streamed = cells.contains(&(x, z));
            assert!(
                !streamed || d < 8.0 + 2.0 * 4.0,
                "chunk {x}, {z} streamed {d} m away"
            );
            assert!(
                streamed || d > 8.0,
                "chunk {x}, {z} {d} m away not streamed"
            );
        }
    }
}
