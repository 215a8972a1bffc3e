//! A field's shadows (`FieldShadows`): `Off` draws its chunks in no shadow view, `Near`
//! thins the shadows out between 3/4 of its distance and all of it (the field's settings
//! say where, for the shader), `Full` keeps them all, and a bad distance is reported and
//! every blade casts.

use bevy::light::NotShadowCaster;
use bevy::prelude::*;
use bevy_grass_wind::field::{FieldChunkOf, FieldLayout, FieldMaterial, FieldShadows, GrassField};
use bevy_grass_wind::grass_wind::scatter::FieldSpec;

use crate::field::app;

fn field(shadows: FieldShadows, x: f32) -> (GrassField, Transform) {
    (
        GrassField {
            spec: FieldSpec {
                half_extents: Vec2::splat(3.0),
                density: 10.0,
                chunk_size: 2.0,
                ..FieldSpec::default()
            },
            shadows,
            ..GrassField::default()
        },
        Transform::from_xyz(x, 0.0, 0.0),
    )
}

#[test]
fn shadows_off_near_and_full_reach_the_chunks_and_the_shader() {
    let cases = [
        (FieldShadows::Off, None, true),
        (FieldShadows::Near(40.0), Some((30.0, 40.0)), false),
        (FieldShadows::Full, None, false),
        // Refused: every blade casts.
        (FieldShadows::Near(f32::NAN), None, false),
        (FieldShadows::Near(-5.0), None, false),
        (FieldShadows::Near(f32::INFINITY), None, false),
    ];
    let mut app = app(1.0);
    let fields: Vec<Entity> = cases
        .iter()
        .enumerate()
        .map(|(i, (shadows, _, _))| app.world_mut().spawn(field(*shadows, 10.0 * i as f32)).id())
        .collect();
    app.update();
    let world = app.world_mut();
    let mut chunks = world.query::<(&FieldChunkOf, Has<NotShadowCaster>)>();
    let chunks: Vec<(Entity, bool)> = chunks.iter(world).map(|(of, no)| (of.0, no)).collect();
    for (&entity, (shadows, range, off)) in fields.iter().zip(cases) {
        let mine: Vec<bool> = chunks
            .iter()
            .filter(|(of, _)| *of == entity)
            .map(|(_, no)| *no)
            .collect();
        assert_eq!(mine.len(), 9, "{shadows:?}: 3 × 3 chunks");
        assert!(
            mine.iter().all(|&no| no == off),
            "{shadows:?}: every chunk casts {}",
            !off
        );
        let layout = world.get::<FieldLayout>(entity).expect("built");
        assert!(
            layout.valid,
            "{shadows:?}: the field is drawn whatever its shadows"
        );
        let material = world
            .resource::<Assets<FieldMaterial>>()
            .get(&layout.material)
            .expect("its material");
        let params = material.extension.params;
        let want = range.unwrap_or((f32::MAX, f32::MAX));
        assert_eq!(
            (params.shadow_start, params.shadow_end),
            want,
            "{shadows:?}: the shader's shadow range"
        );
    }
    for bad in [f32::NAN, -5.0, 0.0, f32::INFINITY] {
        let e = FieldShadows::Near(bad).range().expect_err("refused");
        let text = e.to_string();
        assert!(
            text.contains("shadows") && text.contains("> 0"),
            "{bad}: {text}"
        );
    }
    assert_eq!(FieldShadows::default(), FieldShadows::Full);
}
