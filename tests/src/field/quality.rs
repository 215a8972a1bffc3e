//! Quality tiers: a field with a `FieldQuality` is drawn at its tier's values, worked out
//! here from the tier table of docs/fields.md (not from the code's own), and gets its own
//! values back when the tier goes; a value set while a tier holds is kept as set; a
//! style applied under a tier dresses the field's own values; a camera's tier is its
//! detail.

use super::*;
use bevy_grass_wind::field::{FieldCamera, FieldQuality, FieldShadows, FieldStyle};

/// A field whose tier-scaled values are all set: 100 blades a unit², 6 segments, a far
/// level from 8 units over 4 (3 segments), a fade from 30 units over 10, full shadows.
fn tiered_field() -> GrassField {
    GrassField {
        spec: FieldSpec {
            density: 100.0,
            ..small_field().spec
        },
        lod: Some(FieldLod {
            distance: 8.0,
            margin: 4.0,
            blades: 0.4,
            segments: 3,
        }),
        fade_start: Some(30.0),
        fade_distance: 10.0,
        shadows: FieldShadows::Full,
        ..small_field()
    }
}

/// (density, segments, far level's distance, margin and segments, fade start and length,
/// shadows) of `field`.
fn scaled(field: &GrassField) -> (f32, u32, f32, f32, u32, Option<f32>, f32, FieldShadows) {
    let lod = field.lod.expect("a far level");
    (
        field.spec.density,
        field.spec.segments,
        lod.distance,
        lod.margin,
        lod.segments,
        field.fade_start,
        field.fade_distance,
        field.shadows,
    )
}

fn tier_of(app: &mut App, field: Entity, quality: FieldQuality) -> GrassField {
    app.world_mut().entity_mut(field).insert(quality);
    app.update();
    app.update();
    app.world()
        .get::<GrassField>(field)
        .expect("a field")
        .clone()
}

#[test]
fn a_field_is_drawn_at_its_tiers_values_and_gets_its_own_back() {
    let mut app = app(1.0);
    let own = tiered_field();
    let field = app.world_mut().spawn(own.clone()).id();
    app.update();
    // docs/fields.md's table: Low keeps 40% of the blades, half the segments (rounded
    // up), a far level of 1 segment, half the distances, no shadows.
    let low = tier_of(&mut app, field, FieldQuality::Low);
    assert_eq!(
        scaled(&low),
        (40.0, 3, 4.0, 2.0, 1, Some(15.0), 5.0, FieldShadows::Off)
    );
    // What is built (and so drawn and answered) is the tier's field.
    app.update();
    let layout = app.world().get::<FieldLayout>(field).expect("built");
    assert_eq!((layout.spec.density, layout.spec.segments), (40.0, 3));
    // Medium: 65%, two thirds of the segments (4), a far level of at most 2, three
    // quarters of the distances, shadows to 12 units at most, scaled too (9).
    let medium = tier_of(&mut app, field, FieldQuality::Medium);
    assert_eq!(
        scaled(&medium),
        (
            65.0,
            4,
            6.0,
            3.0,
            2,
            Some(22.5),
            7.5,
            FieldShadows::Near(9.0)
        )
    );
    // Ultra: every blade and segment, the distances half as far again, full shadows.
    let ultra = tier_of(&mut app, field, FieldQuality::Ultra);
    assert_eq!(
        scaled(&ultra),
        (100.0, 6, 12.0, 6.0, 3, Some(45.0), 15.0, FieldShadows::Full)
    );
    // High is the field as given, and so is the field once its tier is taken away.
    assert_eq!(tier_of(&mut app, field, FieldQuality::High), own);
    tier_of(&mut app, field, FieldQuality::Low);
    app.world_mut().entity_mut(field).remove::<FieldQuality>();
    app.update();
    assert_eq!(app.world().get::<GrassField>(field), Some(&own));
    // Everything else is left alone at every tier.
    for field in [&low, &medium, &ultra] {
        assert_eq!(
            (field.root_color, field.spec.half_size, field.spec.seed),
            (own.root_color, own.spec.half_size, own.spec.seed)
        );
    }
}

#[test]
fn a_value_set_under_a_tier_is_kept_as_set_and_a_style_dresses_the_fields_own() {
    let mut app = app(1.0);
    let field = app
        .world_mut()
        .spawn((tiered_field(), FieldQuality::Low))
        .id();
    app.update();
    app.update();
    // A panel sets the density Low shows to 50, and a colour.
    {
        let mut f = app
            .world_mut()
            .get_mut::<GrassField>(field)
            .expect("a field");
        f.spec.density = 50.0;
        f.root_color = Color::srgb(0.3, 0.1, 0.1);
    }
    app.update();
    app.update();
    let now = app
        .world()
        .get::<GrassField>(field)
        .expect("a field")
        .clone();
    assert_eq!(now.spec.density, 50.0, "kept as set, not scaled again");
    assert_eq!(now.root_color, Color::srgb(0.3, 0.1, 0.1));
    assert_eq!(now.spec.segments, 3, "the rest still the tier's");
    // Its own density is then 50 / 0.4: High shows 125.
    let high = tier_of(&mut app, field, FieldQuality::High);
    assert_eq!(high.spec.density, 125.0);
    assert_eq!(high.spec.segments, 6);

    // A style under Low: the style's density (250) scaled by the tier, its colours as
    // the style gives them.
    let style = FieldStyle {
        density: Some(250.0),
        root_color: (0.2, 0.4, 0.1),
        ..FieldStyle::default()
    };
    let handle = app
        .world_mut()
        .resource_mut::<Assets<FieldStyle>>()
        .add(style);
    tier_of(&mut app, field, FieldQuality::Low);
    app.world_mut()
        .entity_mut(field)
        .insert(bevy_grass_wind::field::FieldStyleHandle(handle));
    for _ in 0..4 {
        app.update();
    }
    let styled = app
        .world()
        .get::<GrassField>(field)
        .expect("a field")
        .clone();
    assert_eq!(styled.spec.density, 100.0, "250 at Low's 40%");
    assert_eq!(styled.root_color, Color::srgb(0.2, 0.4, 0.1));
    assert_eq!(
        tier_of(&mut app, field, FieldQuality::High).spec.density,
        250.0
    );
}

#[test]
fn a_cameras_tier_is_the_detail_it_draws_the_fields_at() {
    let mut app = app(1.0);
    let camera = app
        .world_mut()
        .spawn((Camera3d::default(), FieldQuality::Low))
        .id();
    app.update();
    assert_eq!(
        app.world().get::<FieldCamera>(camera),
        Some(&FieldCamera { detail: 0.5 })
    );
    for (tier, detail) in [
        (FieldQuality::Medium, 0.75),
        (FieldQuality::High, 1.0),
        (FieldQuality::Ultra, 1.0),
    ] {
        app.world_mut().entity_mut(camera).insert(tier);
        app.update();
        assert_eq!(
            app.world().get::<FieldCamera>(camera),
            Some(&FieldCamera { detail }),
            "{tier:?}"
        );
    }
    // Names as `--quality` and the panel spell them.
    for tier in FieldQuality::ALL {
        assert_eq!(FieldQuality::from_name(tier.name()), Some(tier));
    }
    assert_eq!(FieldQuality::from_name("ULTRA"), Some(FieldQuality::Ultra));
    assert_eq!(FieldQuality::from_name("epic"), None);
}
