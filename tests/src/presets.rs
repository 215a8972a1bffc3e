//! Presets: the shipped files load and round-trip, broken files name their line and
//! change nothing, and applying a preset sets the winds and blades it names.

use std::path::PathBuf;

use crate::common::{headless_app, init_pools};
use bevy::prelude::*;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::presets::{ActivePreset, GrassPreset, GrassPresetPlugin, PresetError};

fn presets_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/presets")
}

const SHIPPED: [&str; 4] = ["calm", "breeze", "gusty", "storm"];

/// An app whose assets are in `dir` (watched as `watch` says, or Bevy's default), with
/// the preset plugin, one global wind (returned) and `file` as the active preset.
fn preset_app(dir: &std::path::Path, watch: Option<bool>, file: &str) -> (App, Entity) {
    init_pools();
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        TransformPlugin,
        AssetPlugin {
            file_path: dir.to_string_lossy().into_owned(),
            watch_for_changes_override: watch,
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
        .load::<GrassPreset>(file.to_owned());
    app.world_mut().resource_mut::<ActivePreset>().handle = Some(handle);
    (app, wind)
}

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

    let (mut app, wind) = preset_app(&dir, None, "broken.ron");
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

/// What any bytes given to the loader must come to: a valid preset, or an error that
/// names the file and a line within the text.
fn assert_valid_or_placed(bytes: &[u8], what: &str) {
    match GrassPreset::from_bytes(bytes, "fuzz.ron") {
        Ok(preset) => {
            preset
                .validate()
                .unwrap_or_else(|e| panic!("{what}: read but invalid: {e}"));
            // What reads, saves and reads back the same.
            let again = GrassPreset::from_ron(&preset.to_ron(), "again.ron");
            assert_eq!(again.ok().as_ref(), Some(&preset), "{what}: round trip");
        }
        Err(e) => {
            let lines = bytes.iter().filter(|&&b| b == b'\n').count() + 1;
            let line = match &e {
                PresetError::Parse { line, .. }
                | PresetError::Invalid { line, .. }
                | PresetError::NotText { line, .. } => *line,
                other => panic!("{what}: not a placed error: {other:?}"),
            };
            assert_eq!(e.file(), "fuzz.ron", "{what}");
            assert!(
                (1..=lines).contains(&line),
                "{what}: line {line} of {lines}: {e}"
            );
            let message = e.to_string();
            assert!(
                message.starts_with(&format!("fuzz.ron:{line}:")),
                "{what}: {message}"
            );
        }
    }
}

fn shipped_bytes() -> Vec<Vec<u8>> {
    SHIPPED
        .iter()
        .map(|name| std::fs::read(presets_dir().join(format!("{name}.ron"))).expect("shipped"))
        .collect()
}

/// One edit of a file's bytes.
#[derive(Debug, Clone)]
enum Edit {
    Delete(usize, usize),
    Duplicate(usize, usize),
    Swap(usize, usize),
    Flip(usize, u8),
    Truncate(usize),
    Insert(usize, Vec<u8>),
}

fn edit(bytes: &mut Vec<u8>, e: &Edit) {
    if bytes.is_empty() {
        return;
    }
    let at = |i: usize| i % bytes.len();
    match e {
        Edit::Delete(i, n) => {
            let i = at(*i);
            let end = (i + n % 16).min(bytes.len());
            bytes.drain(i..end);
        }
        Edit::Duplicate(i, n) => {
            let i = at(*i);
            let end = (i + 1 + n % 32).min(bytes.len());
            let copy = bytes[i..end].to_vec();
            bytes.splice(end..end, copy);
        }
        Edit::Swap(i, j) => {
            let (i, j) = (at(*i), at(*j));
            bytes.swap(i, j);
        }
        Edit::Flip(i, bit) => {
            let i = at(*i);
            bytes[i] ^= 1 << (bit % 8);
        }
        Edit::Truncate(i) => bytes.truncate(at(*i)),
        Edit::Insert(i, text) => {
            let i = at(*i);
            bytes.splice(i..i, text.iter().copied());
        }
    }
}

fn edits() -> impl proptest::strategy::Strategy<Value = Vec<Edit>> {
    use proptest::prelude::*;
    let one = prop_oneof![
        (any::<usize>(), any::<usize>()).prop_map(|(i, n)| Edit::Delete(i, n)),
        (any::<usize>(), any::<usize>()).prop_map(|(i, n)| Edit::Duplicate(i, n)),
        (any::<usize>(), any::<usize>()).prop_map(|(i, j)| Edit::Swap(i, j)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Flip(i, b)),
        any::<usize>().prop_map(Edit::Truncate),
        // Numbers and words a person might type over a value.
        (
            any::<usize>(),
            prop::sample::select(vec![
                "NaN",
                "inf",
                "-inf",
                "-0.0",
                "1e30",
                "1e-30",
                "0",
                "-1",
                "1000000",
                "true",
                "None",
                "Some(",
                "\"x\"",
                "[",
                "]",
                "(",
                ")",
                ",",
                ":",
                "//",
                "/*",
                "\n",
                "layers: []",
                "direction: (0.0, 1.0, 0.0)",
                "radial: true",
            ])
        )
            .prop_map(|(i, t)| Edit::Insert(i, t.as_bytes().to_vec())),
    ];
    prop::collection::vec(one, 1..6)
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(600))]

    /// Every shipped preset, edited at random, reads as a valid preset or fails with an
    /// error that names the file and a line of it: never a panic.
    #[test]
    fn edited_presets_read_or_fail_at_a_line(which in 0usize..4, edits in edits()) {
        let mut bytes = shipped_bytes()[which].clone();
        for e in &edits {
            edit(&mut bytes, e);
        }
        assert_valid_or_placed(&bytes, &format!("{} after {edits:?}", SHIPPED[which]));
    }

    /// So do random bytes.
    #[test]
    fn random_bytes_fail_at_a_line(bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..400)) {
        assert_valid_or_placed(&bytes, "random bytes");
    }
}

#[test]
fn huge_and_wrongly_typed_files_fail_at_a_line() {
    // 10 MB: a deep nest, a long run of one value, and a valid preset padded with a
    // comment.
    let deep = "(".repeat(10 << 20);
    assert_valid_or_placed(deep.as_bytes(), "10 MB of (");
    let long = format!(
        "(winds: [{}(mean: 7.0)])",
        "(mean: 0.1),".repeat((10 << 20) / 12)
    );
    assert_valid_or_placed(long.as_bytes(), "10 MB of winds, the last out of range");
    let padded = format!(
        "{}\n// {}\n",
        String::from_utf8(shipped_bytes()[0].clone()).expect("text"),
        "x".repeat(10 << 20)
    );
    assert_valid_or_placed(padded.as_bytes(), "a preset and 10 MB of comment");
    // The wrong RON types where a preset's values go.
    for (text, line) in [
        ("[1, 2, 3]", 1),
        ("\"a string\"", 1),
        ("(winds: 3)", 1),
        ("(winds: [(strength: \"strong\")])", 1),
        ("(\n winds: [],\n blades: (segments: -4),\n)", 3),
        ("(\n winds: [],\n blades: (height: Some(true)),\n)", 3),
        (
            "(\n winds: [(noise: (layers: [(weight: 1.0, step: (1, 2))]))],\n)",
            2,
        ),
        (
            "(\n  blades: (),\n  winds: [\n    (strength: 0.5),\n    (direction: (0.0, 0.0, 0.0)),\n  ],\n)",
            5,
        ),
    ] {
        assert_valid_or_placed(text.as_bytes(), text);
        let e = GrassPreset::from_ron(text, "typed.ron").expect_err(text);
        let got = match e {
            PresetError::Parse { line, .. } | PresetError::Invalid { line, .. } => line,
            other => panic!("{text}: {other:?}"),
        };
        assert_eq!(got, line, "{text}");
    }
    // Not UTF-8: the first bad byte's place.
    let e = GrassPreset::from_bytes(b"(winds: [\n  (mean: 0.\xff5)])", "bytes.ron")
        .expect_err("not text");
    assert!(
        matches!(
            e,
            PresetError::NotText {
                line: 2,
                column: 12,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn saving_is_atomic_and_refuses_names_that_are_not_plain() {
    let dir = std::env::temp_dir().join(format!("grass-wind-save-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temp dir");
    let gusty = GrassPreset::load_file(presets_dir().join("gusty.ron")).expect("gusty");
    let path = gusty.save(&dir, "mine.ron").expect("saved");
    assert_eq!(path, dir.join("mine.ron"));
    assert_eq!(GrassPreset::load_file(&path).expect("reads back"), gusty);
    // Saved over: the file is whole, and no temporary file is left.
    let calm = GrassPreset::load_file(presets_dir().join("calm.ron")).expect("calm");
    calm.save(&dir, "mine").expect("saved over");
    assert_eq!(GrassPreset::load_file(&path).expect("reads back"), calm);
    let names: Vec<String> = std::fs::read_dir(&dir)
        .expect("list")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, vec!["mine.ron".to_owned()]);
    // Really atomic: a hard link to the target made before a save still reads the old
    // text after it, and the target is a new file (another inode), never rewritten in
    // place.
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        let link = dir.join("link-to-mine");
        std::fs::hard_link(&path, &link).expect("a hard link");
        let old_text = std::fs::read_to_string(&path).expect("the old text");
        let old_inode = std::fs::metadata(&path).expect("metadata").ino();
        gusty
            .save(&dir, "mine")
            .expect("saved over the link's file");
        assert_eq!(std::fs::read_to_string(&link).expect("the link"), old_text);
        assert_ne!(std::fs::metadata(&path).expect("metadata").ino(), old_inode);
        assert_eq!(GrassPreset::load_file(&path).expect("reads back"), gusty);
        std::fs::remove_file(&link).expect("the link removed");
        // The temporary path blocked (a folder stands there): the save fails, and the
        // preset that was there survives whole.
        let before = std::fs::read_to_string(&path).expect("the text");
        let blocked = dir.join(format!(".mine.ron.{}.tmp", std::process::id()));
        std::fs::create_dir(&blocked).expect("a folder at the temporary path");
        assert!(matches!(
            calm.save(&dir, "mine"),
            Err(PresetError::Io { .. })
        ));
        assert_eq!(std::fs::read_to_string(&path).expect("the text"), before);
        assert_eq!(GrassPreset::load_file(&path).expect("reads back"), gusty);
        std::fs::remove_dir(&blocked).expect("unblocked");
        calm.save(&dir, "mine").expect("saved once unblocked");
    }
    // A write that fails (the target is a folder) leaves what was there and no
    // temporary file.
    std::fs::create_dir_all(dir.join("folder.ron")).expect("a folder");
    assert!(matches!(
        calm.save(&dir, "folder"),
        Err(PresetError::Io { .. })
    ));
    assert!(dir.join("folder.ron").is_dir());
    assert_eq!(std::fs::read_dir(&dir).expect("list").count(), 2);
    // Names that would write elsewhere, or nowhere, are refused before anything is
    // written.
    for name in [
        "",
        "  ",
        ".ron",
        "../up",
        "a/b",
        "a\\b",
        "..",
        ".hidden",
        "C:evil",
        "c:\\x",
        "x\u{0}y",
        &"n".repeat(101),
    ] {
        match calm.save(&dir, name) {
            Err(PresetError::Name { name: got, reason }) => {
                assert_eq!(got, name);
                assert!(!reason.is_empty());
            }
            other => panic!("{name:?}: {other:?}"),
        }
    }
    assert_eq!(std::fs::read_dir(&dir).expect("list").count(), 2);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_preset_follows_its_file_on_disk() {
    let dir = std::env::temp_dir().join(format!("grass-wind-watch-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temp dir");
    let calm = GrassPreset::load_file(presets_dir().join("calm.ron")).expect("calm");
    let storm = GrassPreset::load_file(presets_dir().join("storm.ron")).expect("storm");
    calm.save_file(dir.join("live.ron")).expect("write");

    let (mut app, wind) = preset_app(&dir, Some(true), "live.ron");
    let wind_of = |app: &App| app.world().get::<Wind>(wind).map(|w| w.0.clone());
    let until = |app: &mut App, what: &str, done: &dyn Fn(&App) -> bool| {
        let start = std::time::Instant::now();
        while start.elapsed() < std::time::Duration::from_secs(20) {
            app.update();
            if done(app) {
                return;
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        panic!("{what} within 20 s");
    };
    until(&mut app, "calm applied", &|app| {
        wind_of(app) == Some(calm.winds[0].clone())
    });
    // Changed on disk: the settings follow.
    storm.save_file(dir.join("live.ron")).expect("write");
    until(&mut app, "storm applied", &|app| {
        wind_of(app) == Some(storm.winds[0].clone())
    });
    // Broken on disk: reported, and the settings kept.
    std::fs::write(dir.join("live.ron"), "(\n  winds: [(strength: -1.0)],\n)\n").expect("write");
    until(&mut app, "the broken file reported", &|app| {
        app.world().resource::<ActivePreset>().error.is_some()
    });
    let error = app
        .world()
        .resource::<ActivePreset>()
        .error
        .clone()
        .unwrap_or_default();
    assert!(
        error.contains("live.ron:2:") && error.contains("strength"),
        "{error}"
    );
    for _ in 0..20 {
        app.update();
    }
    assert_eq!(wind_of(&app), Some(storm.winds[0].clone()), "settings kept");
    // Fixed: applied again, the error cleared.
    calm.save_file(dir.join("live.ron")).expect("write");
    until(&mut app, "calm applied again", &|app| {
        wind_of(app) == Some(calm.winds[0].clone())
            && app.world().resource::<ActivePreset>().error.is_none()
    });
    let _ = std::fs::remove_dir_all(&dir);
}
