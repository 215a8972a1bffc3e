//! Reading presets: the shipped files load and round-trip, a bad value names its line,
//! and errors keep their cause.

use super::*;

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

#[test]
fn a_preset_of_more_winds_than_max_preset_winds_is_refused_at_the_first_too_many() {
    use bevy_grass_wind::presets::MAX_PRESET_WINDS;
    let wind = "(direction: (1.0, 0.0, 0.0), strength: 1.0, mean: 0.5, noise: (layers: \
                [(weight: 1.0, step: 1.0)]), wave_speed: 0.0, region: None)";
    let preset = |n: usize| format!("(winds: [{}], blades: ())", vec![wind; n].join(", "));
    let most = GrassPreset::from_ron(&preset(MAX_PRESET_WINDS), "most.ron").expect("at the bound");
    assert_eq!(most.winds.len(), MAX_PRESET_WINDS);
    // One more, and 870k more: refused, naming the bound, and the big one costs no more
    // than reading up to it and the text.
    for n in [MAX_PRESET_WINDS + 1, 870_000] {
        let text = preset(n);
        match GrassPreset::from_ron(&text, "many.ron") {
            Err(PresetError::Invalid { source, .. }) => {
                assert_eq!(source.field, "winds");
                assert!(source.limit.contains("MAX_PRESET_WINDS"), "{source}");
            }
            other => panic!("{n} winds: {other:?}"),
        }
    }
}
