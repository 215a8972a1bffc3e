//! Presets: the shipped files load and round-trip, broken files name their line and
//! change nothing, and applying a preset sets the winds and blades it names.

use std::path::PathBuf;

use bevy::prelude::*;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::presets::{ActivePreset, GrassPreset, GrassPresetPlugin, PresetError};
use grass_wind_tests::{headless_app, init_pools};

fn presets_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/presets")
}

const SHIPPED: [&str; 4] = ["calm", "breeze", "gusty", "storm"];

#[test]
fn shipped_presets_load_and_round_trip() {
    let mut loaded = Vec::new();
    for name in SHIPPED {
        let preset = GrassPreset::load_file(presets_dir().join(format!("{name}.ron")))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let again = GrassPreset::from_ron(&preset.to_ron(), name).expect("saved text reads back");
        assert_eq!(again, preset, "{name} round-trips");
        loaded.push(preset);
    }
    // breeze is the seed's wind exactly.
    assert_eq!(loaded[1].winds, vec![WindModel::default()]);
    // gusty has spatial waves; the four differ from each other.
    assert!(loaded[2].winds.iter().any(|w| w.wave_speed > 0.0));
    for i in 0..4 {
        for j in i + 1..4 {
            assert_ne!(
                loaded[i], loaded[j],
                "{} and {} differ",
                SHIPPED[i], SHIPPED[j]
            );
        }
    }
}

#[test]
fn a_value_out_of_range_names_its_line() {
    let text = "(\n    winds: [\n        (\n            strength: 2.5,\n        ),\n    ],\n)\n";
    match GrassPreset::from_ron(text, "bad.ron") {
        Err(PresetError::Parse {
            file, line, source, ..
        }) => {
            let message = source.to_string();
            assert_eq!(file, "bad.ron");
            assert_eq!(line, 4, "{message}");
            assert!(
                message.contains("strength")
                    && message.contains("2.5")
                    && message.contains("[0, 1]"),
                "{message}"
            );
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
    let text = "(\n    winds: [(noise: (layers: [(weight: 0.5, step: 0.0)]))],\n)\n";
    match GrassPreset::from_ron(text, "step.ron") {
        Err(PresetError::Parse { line, source, .. }) => {
            let message = source.to_string();
            assert_eq!(line, 2);
            assert!(message.contains("step"), "{message}");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
    let text = "(\n    winds: [],\n    blades: (segments: Some(0)),\n)\n";
    match GrassPreset::from_ron(text, "n.ron") {
        Err(PresetError::Parse { line, source, .. }) => {
            let message = source.to_string();
            assert_eq!(line, 3);
            assert!(message.contains("segments"), "{message}");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
    let text = "(\n    winds: [\n        (strength: 0.5,, ),\n    ],\n)\n";
    match GrassPreset::from_ron(text, "syntax.ron") {
        Err(PresetError::Parse { line, .. }) => assert_eq!(line, 3),
        other => panic!("expected a parse error, got {other:?}"),
    }
    let text = "(winds: [(direction: (0.0, 1.0, 0.0))])";
    assert!(matches!(
        GrassPreset::from_ron(text, "dir.ron"),
        Err(PresetError::Invalid { .. })
    ));
}

#[test]
fn applying_a_preset_sets_global_winds_and_blades_and_leaves_local_winds() {
    let mut app = headless_app(1.0 / 60.0, GrassWindPlugin::default());
    let fan = Wind::steady(0.8).with_region(WindRegion::sphere(2.0, 0.5));
    let fan_id = app.world_mut().spawn(fan.clone()).id();
    app.world_mut().spawn(Wind::default());
    let blade = app.world_mut().spawn(Blade::new(1.0, 8)).id();
    let storm = GrassPreset::load_file(presets_dir().join("storm.ron")).expect("storm loads");
    storm.apply(app.world_mut());
    app.update();
    let mut q = app.world_mut().query::<&Wind>();
    let globals: Vec<WindModel> = q
        .iter(app.world())
        .filter(|w| w.region.is_none())
        .map(|w| w.0.clone())
        .collect();
    assert_eq!(globals, storm.winds);
    assert_eq!(app.world().get::<Wind>(fan_id), Some(&fan));
    assert_eq!(
        app.world().get::<Blade>(blade).map(|b| b.stiffness),
        Some(0.85)
    );
    assert_eq!(
        app.world().get::<Blade>(blade).map(|b| b.height),
        Some(1.0),
        "height not in the preset"
    );
}

#[test]
fn a_broken_preset_asset_keeps_the_settings_and_reports_the_line() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("preset-assets");
    std::fs::create_dir_all(&dir).expect("a folder");
    std::fs::write(
        dir.join("broken.ron"),
        "(\n    winds: [\n        (mean: 7.0),\n    ],\n)\n",
    )
    .expect("write");
    std::fs::copy(presets_dir().join("gusty.ron"), dir.join("gusty.ron")).expect("copy");

    init_pools();

    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        TransformPlugin,
        AssetPlugin {
            file_path: dir.to_string_lossy().into_owned(),
            ..default()
        },
        GrassWindPlugin::default(),
        GrassPresetPlugin,
    ));
    app.finish();
    app.cleanup();
    let wind = app.world_mut().spawn(Wind::default()).id();
    let handle = app
        .world()
        .resource::<AssetServer>()
        .load::<GrassPreset>("broken.ron");
    app.world_mut().resource_mut::<ActivePreset>().handle = Some(handle);
    let mut error = None;
    for _ in 0..500 {
        app.update();
        error = app.world().resource::<ActivePreset>().error.clone();
        if error.is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let error = error.expect("the broken preset is reported");
    assert!(
        error.contains("broken.ron") && error.contains(":3:") && error.contains("mean"),
        "{error}"
    );
    assert_eq!(
        app.world().get::<Wind>(wind).map(|w| w.0.clone()),
        Some(WindModel::default()),
        "settings kept"
    );

    // A good preset then applies.
    let handle = app
        .world()
        .resource::<AssetServer>()
        .load::<GrassPreset>("gusty.ron");
    app.world_mut().resource_mut::<ActivePreset>().handle = Some(handle);
    let gusty = GrassPreset::load_file(dir.join("gusty.ron")).expect("gusty");
    for _ in 0..500 {
        app.update();
        if app.world().get::<Wind>(wind).map(|w| w.0.clone()) == Some(gusty.winds[0].clone()) {
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    panic!("gusty was not applied");
}

#[test]
fn errors_keep_their_cause() {
    use std::error::Error as _;
    match GrassPreset::load_file("no/such/preset.ron") {
        Err(PresetError::Io { file, source }) => {
            assert_eq!(file, "no/such/preset.ron");
            assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
        }
        other => panic!("expected an io error, got {other:?}"),
    }
    let e = GrassPreset::from_ron("(winds: [(direction: (0.0, 1.0, 0.0))])", "dir.ron")
        .expect_err("a vertical wind");
    assert_eq!(e.file(), "dir.ron");
    let cause = e.source().expect("the model's error is kept");
    let model = cause
        .downcast_ref::<grass_wind::ModelError>()
        .expect("a ModelError");
    assert_eq!(model.field, "winds[0].direction");
}
