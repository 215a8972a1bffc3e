//! Any bytes given to the loader: the shipped presets edited at random, random bytes,
//! huge and wrongly typed files give a valid preset or an error at a line.

use super::*;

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
