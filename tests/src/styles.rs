//! Field styles: the shipped styles read and check, each is its own look, and a field
//! follows its style's file on disk (a broken change is reported on the field and
//! changes nothing; fixed, it applies again).

use std::path::PathBuf;
use std::time::{Duration, Instant};

use bevy::prelude::*;
use bevy_grass_wind::field::{
    FieldGround, FieldGroundMaterial, FieldGroundOf, FieldStyle, FieldStyleError, GrassField,
    GrassFieldStyle,
};

/// A default field in `style`.
fn styled_field(style: &FieldStyle) -> GrassField {
    let mut field = GrassField::default();
    style.apply(&mut field);
    field
}

fn styles_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/styles")
}

const SHIPPED: [&str; 6] = [
    "meadow",
    "lawn",
    "wheat",
    "dry_savanna",
    "wildflowers",
    "tall_prairie",
];

#[test]
fn the_shipped_styles_read_check_and_differ() {
    let styles: Vec<FieldStyle> = SHIPPED
        .iter()
        .map(|name| {
            FieldStyle::load_file(styles_dir().join(format!("{name}.style.ron")))
                .unwrap_or_else(|e| panic!("{name}: {e}"))
        })
        .collect();
    for (name, style) in SHIPPED.iter().zip(&styles) {
        assert_eq!(style.name.replace(' ', "_"), *name);
        style.validate().expect("checked");
        // A field dressed in it draws blades.
        let mut field = GrassField::default();
        style.apply(&mut field);
        field.spec.validate().expect("a valid field");
        assert!(field.spec.blades_per_chunk() > 0, "{name}");
    }
    for (i, a) in styles.iter().enumerate() {
        for b in &styles[i + 1..] {
            assert_ne!(
                (a.height, a.root_color, a.tip_color),
                (b.height, b.root_color, b.tip_color),
                "{} and {} look alike",
                a.name,
                b.name
            );
        }
    }
    // The sandbox's meadow is the meadow style.
    let meadow = &styles[0];
    assert_eq!(
        (meadow.density, meadow.height, meadow.width),
        (Some(250.0), (0.3, 0.75), (0.02, 0.035))
    );
}

/// A headless app with the field plugin whose assets are in `dir`, watched.
fn style_app(dir: &std::path::Path) -> App {
    crate::field::windless_app_with(
        1.0,
        (),
        AssetPlugin {
            file_path: dir.to_string_lossy().into_owned(),
            watch_for_changes_override: Some(true),
            ..default()
        },
    )
}

fn until(app: &mut App, what: &str, done: &dyn Fn(&App) -> bool) {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(20) {
        app.update();
        if done(app) {
            return;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    panic!("{what} within 20 s");
}

#[test]
fn a_field_follows_its_style_on_disk() {
    let dir = std::env::temp_dir().join(format!("grass-wind-style-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temp dir");
    let read = |name: &str| std::fs::read(styles_dir().join(format!("{name}.style.ron")));
    let (wheat, lawn) = (read("wheat").expect("wheat"), read("lawn").expect("lawn"));
    let wheat_style = FieldStyle::from_bytes(&wheat, "wheat").expect("wheat");
    let lawn_style = FieldStyle::from_bytes(&lawn, "lawn").expect("lawn");
    let live = dir.join("live.style.ron");
    std::fs::write(&live, &wheat).expect("write");

    let mut app = style_app(&dir);
    let handle = app
        .world()
        .resource::<AssetServer>()
        .load::<FieldStyle>("live.style.ron");
    let mut start = GrassField::default();
    start.spec.seed = 99;
    start.spec.half_extents = Vec2::splat(3.0);
    let field = app.world_mut().spawn((start, GrassFieldStyle(handle))).id();
    // A ground that follows the field.
    let soil = StandardMaterial {
        base_color: Color::srgb(0.2, 0.1, 0.0),
        ..default()
    };
    let ground = app
        .world_mut()
        .resource_mut::<Assets<FieldGroundMaterial>>()
        .add(FieldGroundMaterial {
            base: soil.clone(),
            extension: FieldGround::for_field(&GrassField::default(), Vec3::ZERO),
        });
    app.world_mut()
        .spawn((MeshMaterial3d(ground.clone()), FieldGroundOf(field)));
    let ground_follows = |app: &App, what: &str| {
        let world = app.world();
        let material = world
            .resource::<Assets<FieldGroundMaterial>>()
            .get(&ground)
            .expect("the ground");
        let field = world.get::<GrassField>(field).expect("a field");
        assert_eq!(
            material.extension,
            FieldGround::for_field(field, Vec3::ZERO),
            "{what}: the ground follows the field"
        );
        assert_eq!(
            material.base.base_color, soil.base_color,
            "{what}: the soil kept"
        );
    };
    let look = |app: &App| FieldStyle::of(app.world().get::<GrassField>(field).expect("a field"));
    let same = |a: &FieldStyle, b: &FieldStyle| {
        FieldStyle {
            name: String::new(),
            ..a.clone()
        } == FieldStyle {
            name: String::new(),
            ..b.clone()
        }
    };
    until(&mut app, "wheat applied", &|app| {
        same(&look(app), &wheat_style)
    });
    app.update();
    ground_follows(&app, "wheat");
    // The style sets the look and leaves the rest of the field.
    let now = app.world().get::<GrassField>(field).expect("a field");
    assert_eq!(now.spec.seed, 99);
    assert_eq!(now.spec.half_extents, Vec2::splat(3.0));

    // Changed on disk: the field follows.
    std::fs::write(&live, &lawn).expect("write");
    until(&mut app, "lawn applied", &|app| {
        same(&look(app), &lawn_style)
    });
    app.update();
    ground_follows(&app, "lawn");
    assert_ne!(
        FieldGround::for_field(&styled_field(&wheat_style), Vec3::ZERO),
        FieldGround::for_field(&styled_field(&lawn_style), Vec3::ZERO),
        "the two styles' grounds differ"
    );

    // Broken on disk: reported on the field, the look kept.
    std::fs::write(&live, "(\n  name: \"bad\",\n  width: (0.01, -3.0),\n)\n").expect("write");
    until(&mut app, "the broken style reported", &|app| {
        app.world().get::<FieldStyleError>(field).is_some()
    });
    let error = app
        .world()
        .get::<FieldStyleError>(field)
        .expect("an error")
        .0
        .clone();
    assert!(
        error.contains("live.style.ron:3:3") && error.contains("width"),
        "{error}"
    );
    for _ in 0..20 {
        app.update();
    }
    assert!(same(&look(&app), &lawn_style), "the look kept");

    // Fixed: applied again, the error gone.
    std::fs::write(&live, &wheat).expect("write");
    until(&mut app, "wheat applied again", &|app| {
        same(&look(app), &wheat_style) && app.world().get::<FieldStyleError>(field).is_none()
    });
    let _ = std::fs::remove_dir_all(&dir);
}
