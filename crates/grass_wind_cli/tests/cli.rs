//! The `grass-wind` command, run as a user runs it, held to an independent
//! implementation of docs/model.md.

use std::process::{Command, Output};

use grass_wind_oracle::{Rng, joints_2d, omega};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_grass-wind"))
        .args(args)
        .output()
        .expect("grass-wind runs")
}

fn stdout(out: &Output) -> String {
    assert!(
        out.status.success(),
        "status {:?}: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).expect("utf-8")
}

#[test]
fn pose_agrees_with_the_formulas_on_random_inputs() {
    let mut rng = Rng(2024);
    for _ in 0..60 {
        let times: Vec<f64> = (0..3).map(|_| rng.range(-1e4, 1e7)).collect();
        let h = rng.range(0.05, 20.0);
        let n = rng.range(1.0, 65.0) as u32;
        let p = rng.range(0.2, 5.0);
        let s = rng.unit();
        let (curve, inf): (String, Box<dyn Fn(f64) -> f64>) = match (rng.unit() * 3.0) as u32 {
            0 => ("linear".into(), Box::new(|x| x)),
            1 => (format!("power:{p}"), Box::new(move |x: f64| x.powf(p))),
            _ => (
                format!("power-linear:{p}"),
                Box::new(move |x: f64| x.powf(p) + x),
            ),
        };
        let time_arg = times
            .iter()
            .map(|t| t.to_string())
            .collect::<Vec<_>>()
            .join(",");
        let out = run(&[
            "pose",
            "--time",
            &time_arg,
            "--height",
            &h.to_string(),
            "--segments",
            &n.to_string(),
            "--influence",
            &curve,
            "--strength",
            &s.to_string(),
        ]);
        let text = stdout(&out);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), times.len());
        for (line, &t) in lines.iter().zip(&times) {
            let v: serde_json::Value = serde_json::from_str(line).expect("JSON");
            assert_eq!(v["time"].as_f64(), Some(t), "time round-trips");
            let w = v["omega"].as_f64().expect("omega");
            assert!(
                (w - omega(t)).abs() < 1e-9,
                "ω({t}) = {w}, want {}",
                omega(t)
            );
            let want = joints_2d(h, n, &*inf, 1.0, s * omega(t));
            let got = v["joints"].as_array().expect("joints");
            assert_eq!(got.len(), n as usize + 1);
            for (g, &(x, y)) in got.iter().zip(&want) {
                let (gx, gy) = (g[0].as_f64().expect("x"), g[1].as_f64().expect("y"));
                assert!(
                    (gx - x).abs() <= 1e-5 * h && (gy - y).abs() <= 1e-5 * h,
                    "{curve} t={t}: ({gx}, {gy}) vs ({x}, {y})"
                );
            }
        }
    }
}

#[test]
fn pose_defaults_and_model_vectors() {
    let text = stdout(&run(&["pose", "--time", "1.25"]));
    let v: serde_json::Value = serde_json::from_str(text.trim()).expect("JSON");
    let joints = v["joints"].as_array().expect("joints");
    assert_eq!(joints.len(), 9, "N = 8 by default");
    let tip = &joints[8];
    assert!((tip[0].as_f64().expect("x") - 0.127395817).abs() < 1e-9);
    assert!((tip[1].as_f64().expect("y") - 0.989711413).abs() < 1e-9);
    assert!((v["omega"].as_f64().expect("ω") - 0.144884739272).abs() < 1e-12);
}

#[test]
fn negative_times_are_values_not_flags() {
    let text = stdout(&run(&["pose", "--time", "-2.5,3", "--segments", "3"]));
    assert_eq!(text.lines().count(), 2);
    let text = stdout(&run(&[
        "wind", "--from", "-3", "--to", "-2", "--step", "0.5",
    ]));
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "t,omega");
    assert_eq!(lines.len(), 4);
}

#[test]
fn wind_csv_agrees_with_the_formulas() {
    let text = stdout(&run(&[
        "wind", "--from", "-10", "--to", "86400.5", "--step", "617.3",
    ]));
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,omega"));
    let mut rows = 0;
    for line in lines {
        let (t, w) = line.split_once(',').expect("two columns");
        let (t, w): (f64, f64) = (t.parse().expect("t"), w.parse().expect("ω"));
        assert!((t - (-10.0 + rows as f64 * 617.3)).abs() < 1e-6);
        assert!((w - omega(t)).abs() < 1e-9, "ω({t})");
        rows += 1;
    }
    assert_eq!(rows, 140);
}

#[test]
fn bad_values_exit_2_with_one_line_naming_value_and_limit() {
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["pose", "--time", "1", "--segments", "0"],
            &["segments", "0", "1..=1024"],
        ),
        (
            &["pose", "--time", "1", "--segments", "1025"],
            &["segments", "1025", "1..=1024"],
        ),
        (
            &["pose", "--time", "1", "--height", "0"],
            &["height", "0", "> 0"],
        ),
        (
            &["pose", "--time", "1", "--height", "-2"],
            &["height", "-2", "> 0"],
        ),
        (
            &["pose", "--time", "1", "--height", "inf"],
            &["height", "inf", "finite"],
        ),
        (&["pose", "--time", "nan"], &["time", "nan", "finite"]),
        (&["pose", "--time", "1,inf"], &["time", "inf", "finite"]),
        (
            &["pose", "--time", "1", "--strength", "1.5"],
            &["strength", "1.5", "[0, 1]"],
        ),
        (
            &["pose", "--time", "1", "--strength", "-0.1"],
            &["strength", "-0.1", "[0, 1]"],
        ),
        (
            &["pose", "--time", "1", "--strength", "nan"],
            &["strength", "nan", "[0, 1]"],
        ),
        (
            &["pose", "--time", "1", "--influence", "cubic"],
            &["influence", "cubic", "linear"],
        ),
        (
            &["pose", "--time", "1", "--influence", "power:-1"],
            &["-1", "> 0"],
        ),
        (
            &["pose", "--time", "1", "--influence", "power:nan"],
            &["nan", "> 0"],
        ),
        (
            &["wind", "--from", "0", "--to", "1", "--step", "0"],
            &["step", "0", "> 0"],
        ),
        (
            &["wind", "--from", "0", "--to", "1", "--step", "-1"],
            &["step", "-1", "> 0"],
        ),
        (
            &["wind", "--from", "nan", "--to", "1", "--step", "1"],
            &["nan", "finite"],
        ),
        (
            &["wind", "--from", "0", "--to", "inf", "--step", "1"],
            &["inf", "finite"],
        ),
        // Each count is accepted alone; their product passes the memory budget
        // (10,240,000,000 segments: about 123 GB), and nothing is built.
        (
            &["bench", "--blades", "10000000", "--segments", "1024"],
            &["blades × segments", "10240000000", "100000000"],
        ),
    ];
    for (args, words) in cases {
        let out = run(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        for w in *words {
            assert!(err.contains(w), "{args:?}: {err:?} should name {w:?}");
        }
        assert!(!err.contains("panicked") && !err.contains("backtrace"));
        assert!(out.stdout.is_empty(), "{args:?}");
    }
}

#[test]
fn help_documents_every_flag() {
    let text = stdout(&run(&["pose", "--help"]));
    for flag in [
        "--time",
        "--height",
        "--segments",
        "--influence",
        "--strength",
    ] {
        assert!(text.contains(flag), "{flag}");
    }
    let text = stdout(&run(&["wind", "--help"]));
    for flag in ["--from", "--to", "--step"] {
        assert!(text.contains(flag), "{flag}");
    }
}

fn preset(name: &str) -> String {
    format!(
        "{}/../../assets/presets/{name}.ron",
        env!("CARGO_MANIFEST_DIR")
    )
}

#[test]
fn the_breeze_preset_is_the_seed() {
    let plain = stdout(&run(&["pose", "--time", "-2.3,1.25,86400.5"]));
    let breeze = stdout(&run(&[
        "pose",
        "--time",
        "-2.3,1.25,86400.5",
        "--preset",
        &preset("breeze"),
    ]));
    assert_eq!(plain, breeze);
    let plain = stdout(&run(&[
        "wind", "--from", "0", "--to", "5", "--step", "0.25",
    ]));
    let breeze = stdout(&run(&[
        "wind",
        "--from",
        "0",
        "--to",
        "5",
        "--step",
        "0.25",
        "--preset",
        &preset("breeze"),
    ]));
    assert_eq!(plain, breeze);
}

#[test]
fn flags_override_the_preset() {
    let calm = stdout(&run(&["pose", "--time", "2", "--preset", &preset("calm")]));
    let v: serde_json::Value = serde_json::from_str(calm.trim()).expect("JSON");
    assert_eq!(v["joints"].as_array().map(Vec::len), Some(9));
    let overridden = stdout(&run(&[
        "pose",
        "--time",
        "2",
        "--preset",
        &preset("calm"),
        "--segments",
        "3",
        "--strength",
        "0",
    ]));
    let v: serde_json::Value = serde_json::from_str(overridden.trim()).expect("JSON");
    let joints = v["joints"].as_array().expect("joints");
    assert_eq!(joints.len(), 4);
    for j in joints {
        assert_eq!(j[0].as_f64(), Some(0.0), "strength 0 stands straight");
    }
    // The calm wind's own ω differs from the seed's.
    let seed = stdout(&run(&["wind", "--from", "0", "--to", "3", "--step", "0.5"]));
    let calm = stdout(&run(&[
        "wind",
        "--from",
        "0",
        "--to",
        "3",
        "--step",
        "0.5",
        "--preset",
        &preset("calm"),
    ]));
    assert_ne!(seed, calm);
}

#[test]
fn a_broken_or_missing_preset_exits_2_naming_file_and_line() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let bad = dir.join("broken-preset.ron");
    std::fs::write(
        &bad,
        "(\n    winds: [\n        (strength: 3.0),\n    ],\n)\n",
    )
    .expect("write");
    let bad = bad.to_str().expect("utf-8").to_owned();
    let missing = dir
        .join("no-such-preset.ron")
        .to_str()
        .expect("utf-8")
        .to_owned();
    for (args, words) in [
        (
            vec!["pose", "--time", "1", "--preset", bad.as_str()],
            vec!["broken-preset.ron", ":3:", "strength"],
        ),
        (
            vec![
                "wind",
                "--from",
                "0",
                "--to",
                "1",
                "--step",
                "1",
                "--preset",
                bad.as_str(),
            ],
            vec!["broken-preset.ron", ":3:"],
        ),
        (
            vec!["pose", "--time", "1", "--preset", missing.as_str()],
            vec!["no-such-preset.ron"],
        ),
    ] {
        let out = run(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        for w in words {
            assert!(err.contains(w), "{err:?} should name {w:?}");
        }
    }
}

/// The command line, a preset and the API refuse the same bad value under the same
/// field name and limit: the rule and its name are written once, in `grass_wind::check`.
#[test]
fn the_cli_a_preset_and_the_api_name_a_field_alike() {
    use bevy_grass_wind::presets::GrassPreset;
    use grass_wind::{BladeShape, Influence, WindModel};

    let cases: [(&[&str], &str, grass_wind::ModelError); 4] = [
        (
            &["--strength", "1.5"],
            "(winds: [(strength: 1.5)])",
            WindModel::default()
                .with_strength(1.5)
                .validate()
                .expect_err("strength 1.5"),
        ),
        (
            &["--segments", "0"],
            "(blades: (segments: Some(0)))",
            BladeShape::new(1.0, 0).expect_err("0 segments"),
        ),
        (
            &["--height", "0"],
            "(blades: (height: Some(0.0)))",
            BladeShape::new(0.0, 8).expect_err("height 0"),
        ),
        (
            &["--influence", "power:0"],
            "(blades: (influence: Some(Power(0.0))))",
            Influence::Power(0.0).validate().expect_err("p = 0"),
        ),
    ];
    for (flags, preset, api) in cases {
        let named = format!("{} = ", api.field);
        let mut args = vec!["pose", "--time", "1"];
        args.extend_from_slice(flags);
        let out = run(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let cli = String::from_utf8_lossy(&out.stderr);
        let preset = GrassPreset::from_ron(preset, "p.ron")
            .expect_err(preset)
            .to_string();
        for (what, message) in [("the CLI", cli.as_ref()), ("a preset", preset.as_str())] {
            assert!(
                message.contains(&named) && message.contains(&api.limit),
                "{what} says {message:?}; the API names {:?} with {:?}",
                api.field,
                api.limit
            );
        }
    }
}
