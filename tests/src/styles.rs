//! Field styles: the shipped styles read and check, each is its own look, and a field
//! follows its style's file on disk (a broken change is reported on the field and
//! changes nothing; fixed, it applies again).

use std::path::PathBuf;
use std::time::{Duration, Instant};

use bevy::prelude::*;
use bevy_grass_wind::field::{
    FieldGroundExtension, FieldGroundMaterial, FieldGroundOf, FieldStyle, FieldStyleError,
    FieldStyleHandle, GrassField,
};

/// A default field in `style`.
fn styled_field(style: &FieldStyle) -> GrassField {
    let mut field = GrassField::default();
    style.apply(&mut field);
    field
}

/// Whether two styles are the same look, whatever their names.
fn same(a: &FieldStyle, b: &FieldStyle) -> bool {
    FieldStyle {
        name: String::new(),
        ..a.clone()
    } == FieldStyle {
        name: String::new(),
        ..b.clone()
    }
}

fn styles_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/styles")
}

const SHIPPED: [&str; 12] = [
    "meadow",
    "lawn",
    "wheat",
    "tall_prairie",
    "dry_savanna",
    "wildflowers",
    "clover_lawn",
    "alpine_meadow",
    "reeds",
    "autumn_grass",
    "moss",
    "dune_grass",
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
    start.spec.half_size = Vec2::splat(3.0);
    let field = app
        .world_mut()
        .spawn((start, FieldStyleHandle(handle)))
        .id();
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
            extension: FieldGroundExtension::for_field(&GrassField::default(), Vec3::ZERO),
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
            FieldGroundExtension::for_field(field, Vec3::ZERO),
            "{what}: the ground follows the field"
        );
        assert_eq!(
            material.base.base_color, soil.base_color,
            "{what}: the soil kept"
        );
    };
    let look = |app: &App| FieldStyle::of(app.world().get::<GrassField>(field).expect("a field"));
    until(&mut app, "wheat applied", &|app| {
        same(&look(app), &wheat_style)
    });
    app.update();
    ground_follows(&app, "wheat");
    // The style sets the look and leaves the rest of the field.
    let now = app.world().get::<GrassField>(field).expect("a field");
    assert_eq!(now.spec.seed, 99);
    assert_eq!(now.spec.half_size, Vec2::splat(3.0));

    // Changed on disk: the field follows.
    std::fs::write(&live, &lawn).expect("write");
    until(&mut app, "lawn applied", &|app| {
        same(&look(app), &lawn_style)
    });
    app.update();
    ground_follows(&app, "lawn");
    assert_ne!(
        FieldGroundExtension::for_field(&styled_field(&wheat_style), Vec3::ZERO),
        FieldGroundExtension::for_field(&styled_field(&lawn_style), Vec3::ZERO),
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

/// A style is checked against the field it dresses, not the default one: its density of
/// 2,000 a unit² suits the default field's 8 m chunks (128,000 blades a chunk) but not a
/// field of 16 m chunks (512,000, past the limit), which is kept as it was, with the
/// error on it; and a density of 0 is refused when the style is read.
#[test]
fn a_style_is_checked_against_the_field_it_dresses() {
    let dense = FieldStyle {
        density: Some(2_000.0),
        ..FieldStyle::default()
    };
    dense.validate().expect("valid on the default field");
    let mut app = crate::field::windless_app(1.0, ());
    let handle = app
        .world_mut()
        .resource_mut::<Assets<FieldStyle>>()
        .add(dense.clone());
    let mut wide = GrassField::default();
    wide.spec.chunk_size = 16.0;
    wide.spec.half_size = Vec2::splat(16.0);
    let before = wide.clone();
    let field = app
        .world_mut()
        .spawn((wide, FieldStyleHandle(handle.clone())))
        .id();
    let fits = app
        .world_mut()
        .spawn((GrassField::default(), FieldStyleHandle(handle)))
        .id();
    for _ in 0..3 {
        app.update();
    }
    let world = app.world();
    assert_eq!(
        world.get::<GrassField>(field),
        Some(&before),
        "the 16 m field is kept as it was"
    );
    let error = &world
        .get::<FieldStyleError>(field)
        .expect("said on the field")
        .0;
    assert!(
        error.contains("blades a chunk") && error.contains("262144"),
        "{error}"
    );
    assert_eq!(
        world.get::<GrassField>(fits).expect("a field").spec.density,
        2_000.0,
        "the 8 m field takes it"
    );
    assert!(world.get::<FieldStyleError>(fits).is_none());

    let error =
        FieldStyle::from_ron("(name: \"bare\", density: Some(0.0))", "bare").expect_err("refused");
    assert!(
        error.to_string().contains("density") && error.to_string().contains("> 0"),
        "{error}"
    );
}

/// The panel's style action, in an app with a `styles` asset source (as the sandbox
/// has): the field takes the file at once, then follows it as it changes on disk,
/// because the style is loaded by its path there, not added as an asset with none.
#[test]
fn a_style_the_panel_applies_follows_its_file() {
    use bevy::asset::io::AssetSourceBuilder;
    use bevy_grass_wind_inspector::{STYLES_SOURCE, apply_field_style};
    let dir = std::env::temp_dir().join(format!("grass-wind-panel-style-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temp dir");
    let read = |name: &str| std::fs::read(styles_dir().join(format!("{name}.style.ron")));
    let (wheat, lawn) = (read("wheat").expect("wheat"), read("lawn").expect("lawn"));
    let lawn_style = FieldStyle::from_bytes(&lawn, "lawn").expect("lawn");
    let live = dir.join("live.style.ron");
    std::fs::write(&live, &wheat).expect("write");
    let source = dir.to_string_lossy().into_owned();
    let mut app = crate::field::windless_app_before(
        1.0,
        (),
        AssetPlugin {
            watch_for_changes_override: Some(true),
            ..default()
        },
        move |app| {
            app.register_asset_source(
                STYLES_SOURCE,
                AssetSourceBuilder::platform_default(&source, None),
            );
        },
    );
    let field = app.world_mut().spawn(GrassField::default()).id();
    apply_field_style(app.world_mut(), field, &live).expect("applied");
    let handle = app
        .world()
        .get::<FieldStyleHandle>(field)
        .expect("the field's style")
        .0
        .clone();
    assert_eq!(
        handle.path().map(|p| p.to_string()),
        Some(format!("{STYLES_SOURCE}://live.style.ron")),
        "loaded by its path"
    );
    until(&mut app, "the style loaded", &|app| {
        app.world()
            .resource::<AssetServer>()
            .is_loaded_with_dependencies(&handle)
    });
    std::fs::write(&live, &lawn).expect("write");
    until(&mut app, "the change on disk applied", &|app| {
        let field = app.world().get::<GrassField>(field).expect("a field");
        same(&FieldStyle::of(field), &lawn_style)
    });
    let _ = std::fs::remove_dir_all(&dir);
}
