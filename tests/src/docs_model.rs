//! `docs/model.md` is the model's public definition: its test vectors are read from the
//! page itself and held against the crates, so the page and the code cannot drift
//! apart. Every number the page gives is checked to the digits it gives.

use bevy::math::{DVec2, Vec2, Vec3};
use grass_wind::trample::{TrampleCells, TrampleParams, trampled_joints};
use grass_wind::{BladeShape, Influence, WindNoise, hash, noise};

/// The page, as the repository has it.
const PAGE: &str = include_str!("../../docs/model.md");

/// The page's "Test vectors" section, its Unicode minus signs made ASCII.
fn vectors() -> String {
    let start = PAGE
        .find("## Test vectors")
        .expect("docs/model.md has a \"Test vectors\" section");
    let rest = &PAGE[start + 3..];
    let end = rest.find("\n## ").map_or(rest.len(), |e| e);
    rest[..end].replace('−', "-")
}

fn number(s: &str) -> f64 {
    s.trim()
        .parse()
        .unwrap_or_else(|_| panic!("docs/model.md: {s:?} is not a number"))
}

/// The rows of the table whose header row is `header`, as numbers.
fn table(text: &str, header: &str) -> Vec<Vec<f64>> {
    let at = text
        .find(header)
        .unwrap_or_else(|| panic!("docs/model.md: no table {header}"));
    text[at..]
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.trim_matches('|').split('|').map(number).collect())
        .collect()
}

/// Every parenthesised list of numbers in `text`, in order.
fn tuples(text: &str) -> Vec<Vec<f64>> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(open) = rest.find('(') {
        let Some(close) = rest[open..].find(')') else {
            break;
        };
        let inner = &rest[open + 1..open + close];
        if !inner.is_empty()
            && inner
                .chars()
                .all(|c| c.is_ascii_digit() || ", .-".contains(c))
        {
            out.push(inner.split(',').map(number).collect());
        }
        rest = &rest[open + close + 1..];
    }
    out
}

/// The text of `text` between `from` and `to`.
fn between<'a>(text: &'a str, from: &str, to: &str) -> &'a str {
    let a = text
        .find(from)
        .unwrap_or_else(|| panic!("docs/model.md: no {from:?}"))
        + from.len();
    let b = text[a..]
        .find(to)
        .unwrap_or_else(|| panic!("docs/model.md: no {to:?} after {from:?}"));
    &text[a..a + b]
}

/// The text of `text` after `from`.
fn after<'a>(text: &'a str, from: &str) -> &'a str {
    let a = text
        .find(from)
        .unwrap_or_else(|| panic!("docs/model.md: no {from:?}"));
    &text[a + from.len()..]
}

/// Whether `got` rounds to `want`, given to `digits` decimals.
fn agrees(got: f64, want: f64, digits: usize) -> bool {
    (got - want).abs() <= 0.5 * 10f64.powi(-(digits as i32)) + 1e-13
}

#[test]
fn the_pages_hash_and_wind_vectors_are_the_crates() {
    let text = vectors();
    let hashes = table(&text, "| j | Hash(j) |");
    assert_eq!(hashes.len(), 7, "docs/model.md's Hash table");
    for row in hashes {
        let (j, want) = (row[0] as i64, row[1]);
        assert!(
            agrees(hash(j), want, 12),
            "Hash({j}) = {}, the page says {want}",
            hash(j)
        );
    }
    let winds = table(&text, "| t | F(t, 0.8) | F(t, 0.15) | ω(t) |");
    assert_eq!(winds.len(), 6, "docs/model.md's wind table");
    let wind = WindNoise::default();
    for row in winds {
        let t = row[0];
        for (got, want, what) in [
            (noise(t, 0.8), row[1], "F(t, 0.8)"),
            (noise(t, 0.15), row[2], "F(t, 0.15)"),
            (wind.omega(t), row[3], "ω(t)"),
        ] {
            assert!(
                agrees(got, want, 12),
                "{what} at t = {t}: {got}, the page says {want}"
            );
        }
    }
}

#[test]
fn the_pages_blades_are_the_crates() {
    let text = vectors();
    let mut seen = 0;
    for paragraph in text.split("\n\n") {
        let paragraph = paragraph.trim();
        let Some(head) = paragraph.strip_prefix("Joints, t = ") else {
            continue;
        };
        let (head, joints) = head.split_once(':').expect("a blade's joints after ':'");
        let parts: Vec<&str> = head.split(", ").collect();
        let t = number(parts[0]);
        let h = number(parts[1].trim_start_matches("H = "));
        let n = number(parts[2].trim_start_matches("N = ")) as u32;
        let curve = parts[3].split(" (").next().unwrap_or_default();
        let influence = match curve.split_once('(') {
            None if curve == "Linear" => Influence::Linear,
            Some(("Power", p)) => Influence::Power(number(p.trim_end_matches(')')) as f32),
            Some(("PowerPlusLinear", p)) => {
                Influence::PowerPlusLinear(number(p.trim_end_matches(')')) as f32)
            }
            _ => panic!("docs/model.md: unknown curve {curve:?}"),
        };
        let shape = BladeShape::new(h as f32, n)
            .and_then(|s| s.with_influence(influence))
            .expect("the page's blade is valid");
        let got = shape.reference_joints(WindNoise::default().omega(t));
        let want = tuples(joints);
        assert_eq!(got.len(), want.len(), "blade at t = {t}: its joints");
        assert_eq!(got.len() as u32, n + 1);
        for (i, (g, w)) in got.iter().zip(&want).enumerate() {
            let w = DVec2::new(w[0], w[1]);
            assert!(
                agrees(g.x, w.x, 9) && agrees(g.y, w.y, 9),
                "blade at t = {t}, joint {i}: {g}, the page says {w}"
            );
        }
        seen += 1;
    }
    assert_eq!(seen, 3, "docs/model.md gives three blades");
}

/// The page's walk, stamped as the page says.
fn walked() -> TrampleCells {
    let mut map = TrampleCells::new(TrampleParams::default()).expect("the default map");
    map.stamp(Vec2::ZERO, Vec2::ZERO, 0.4, 1.0, 0.0);
    for n in 1..=60 {
        let from = Vec2::new((n - 1) as f32 / 30.0, 0.0);
        let to = Vec2::new(n as f32 / 30.0, 0.0);
        map.stamp(from, to, 0.4, 1.0, f64::from(n) / 60.0);
    }
    map
}

fn assert_vec(got: Vec3, want: &[f64], what: &str) {
    for (i, (g, w)) in got.to_array().iter().zip(want).enumerate() {
        // f32 arithmetic: the 9th decimal is not held, the 6th is.
        assert!(
            (f64::from(*g) - w).abs() <= 2e-6,
            "{what}, coordinate {i}: {got}, the page says {want:?}"
        );
    }
}

#[test]
fn the_pages_trampled_blades_are_the_crates() {
    let text = vectors();
    let walk = between(&text, "Trampling (", "(relative to its root)");
    // The map's settings the page names are the crate's defaults.
    let params = TrampleParams::default();
    assert!(walk.starts_with("h = 0.25, T_r = 3, λ = 0.8)"), "{walk}");
    assert_eq!(
        (params.cell_size, params.recovery, params.flatten),
        (0.25, 3.0, 0.8)
    );
    let map = walked();
    let mut depths = 0;
    for part in walk.split("a⃗(").skip(1) {
        let (at, rest) = part.split_once(") at t = ").expect("a⃗(x, z) at t = T");
        let (t, value) = rest.split_once(": ").expect("': (a_x, a_z)'");
        let at: Vec<f64> = at.split(',').map(number).collect();
        let value = &tuples(value)[0];
        let got = map.trample_at(Vec3::new(at[0] as f32, 0.0, at[1] as f32), number(t));
        assert_vec(
            Vec3::new(got.x, got.z, 0.0),
            &[value[0], value[1], 0.0],
            &format!("a⃗({}, {}) at t = {t}", at[0], at[1]),
        );
        depths += 1;
    }
    assert_eq!(depths, 4, "the page's four trample vectors");

    let blade = after(walk, "has joints (x, y, z):").trim();
    let want = tuples(blade);
    let root = Vec3::new(1.0, 0.0, 0.1);
    let shape = BladeShape::new(1.0, 4).expect("valid");
    let mut got = vec![Vec3::ZERO];
    trampled_joints(
        &shape,
        Vec3::ZERO,
        Vec3::Y,
        Vec3::new(0.6, 0.0, 0.0),
        map.trample_at(root, 1.0),
        1.0,
        0.8,
        |_, j, _| got.push(j),
    );
    assert_eq!(got.len(), want.len(), "the trampled blade's joints");
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        assert_vec(*g, w, &format!("trampled blade, joint {i}"));
    }

    let tilted = between(&text, "A tilted trampled blade", "Taking a from");
    let joints = tuples(after(tilted, "the root:"));
    let up = Vec3::new(0.4, 1.0, 0.0).normalize();
    let mut got = Vec::new();
    trampled_joints(
        &shape,
        Vec3::ZERO,
        up,
        Vec3::new(0.5, 0.0, 0.0),
        Vec3::new(0.3, 0.0, 0.4),
        1.0,
        0.8,
        |_, j, _| got.push(j),
    );
    assert_eq!(got.len(), 4);
    assert_eq!(joints.len(), 4, "the tilted blade's four joints");
    for (i, (g, w)) in got.iter().zip(&joints).enumerate() {
        assert_vec(*g, w, &format!("tilted blade, joint {i}"));
    }
    // The reading the page warns of is not the crate's.
    let wrong = tuples(between(&text, "instead gives a tip of", "\n"));
    let tip = got[3].as_dvec3();
    assert!(
        (tip - bevy::math::DVec3::from_slice(&wrong[0])).length() > 1e-3,
        "the tip {tip} is the ‖a⃗⊥‖ reading's"
    );
}

#[test]
fn the_pages_numbers_are_read_as_given() {
    // The parser's own edges: a minus sign, a table's rows, nested text.
    assert_eq!(
        tuples("(0, −1.5) x (a) (2,3)".replace('−', "-").as_str()),
        vec![vec![0.0, -1.5], vec![2.0, 3.0]]
    );
    assert!(agrees(0.1234567894, 0.123456789, 9));
    assert!(!agrees(0.123456791, 0.123456789, 9));
}
