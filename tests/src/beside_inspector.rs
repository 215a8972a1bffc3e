//! The panel beside bevy-inspector-egui 0.37, the world inspector games already run:
//! both draw into one `Ui` of one egui (a second egui in the build would not compile
//! here), and this crate's components are edited through that inspector as a person
//! does it, by typing into its boxes.

use crate::common::init_pools;
use bevy::prelude::*;
use bevy_egui::egui;
use bevy_egui::egui::accesskit;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind_inspector::{InspectorState, PickedBlade, PluginTiming, panel_ui};
use bevy_inspector_egui::DefaultInspectorConfigPlugin;
use bevy_inspector_egui::bevy_inspector;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};

use crate::panel::{box_beside, type_into};

/// What the harness draws: the world inspector on the left, this crate's panel on the
/// right, over one app.
struct Both {
    app: App,
    state: InspectorState,
}

const WIDTH: f32 = 1000.0;

fn harness() -> (Harness<'static, Both>, Entity, Entity) {
    init_pools();
    let mut app = App::new();
    // The inspector's impls need `Uuid` registered, as a game's `AssetPlugin` does.
    app.add_plugins((MinimalPlugins, TransformPlugin))
        .register_type::<bevy::asset::uuid::Uuid>()
        .add_plugins((GrassWindPlugin::default(), DefaultInspectorConfigPlugin));
    app.finish();
    app.cleanup();
    app.init_resource::<PickedBlade>()
        .init_resource::<PluginTiming>();
    let wind = app
        .world_mut()
        .spawn((Name::new("meadow wind"), Wind::default()))
        .id();
    let blade = app
        .world_mut()
        .spawn((
            Name::new("a blade"),
            Blade::new(1.0, 8),
            Transform::default(),
        ))
        .id();
    app.update();
    let state = InspectorState::new(std::env::temp_dir().join("grass-wind-beside"));
    let harness = Harness::builder()
        .with_size(egui::vec2(WIDTH, 3000.0))
        .build_ui_state(
            |ui, both: &mut Both| {
                ui.columns(2, |columns| {
                    bevy_inspector::ui_for_world(both.app.world_mut(), &mut columns[0]);
                    panel_ui(&mut columns[1], both.app.world_mut(), &mut both.state);
                });
            },
            Both { app, state },
        );
    (harness, wind, blade)
}

/// Clicks the node labelled `label` in the inspector's (left) column.
fn click_left(h: &mut Harness<'_, Both>, label: &str) {
    h.get_all_by_label(label)
        .find(|n| n.rect().center().x < WIDTH / 2.0)
        .unwrap_or_else(|| panic!("no {label:?} in the inspector"))
        .click();
    h.run();
}

/// Opens the inspector's entry for the entity named `name` (it adds the entity's id).
fn open_entity(h: &mut Harness<'_, Both>, name: &str) {
    h.get_all_by_label_contains(name)
        .find(|n| n.rect().center().x < WIDTH / 2.0)
        .unwrap_or_else(|| panic!("no entity {name:?} in the inspector"))
        .click();
    h.run();
}

/// Types `text` into the inspector's number box for the field `field` (the box on the
/// row of the field's name), the first below `below` on the page.
fn type_field(h: &mut Harness<'_, Both>, field: &str, below: f32, text: &str) {
    let find = |h: &Harness<'_, Both>| {
        let row = h
            .get_all_by_label(field)
            .map(|n| n.rect())
            .find(|r| r.center().x < WIDTH / 2.0 && r.center().y > below)
            .unwrap_or_else(|| panic!("no field {field:?} in the inspector"));
        box_beside(h, row, field)
    };
    type_into(h, find, text);
}

#[test]
fn the_world_inspector_edits_winds_and_blades_beside_the_panel() {
    let (mut h, wind, blade) = harness();
    h.run();
    // Both are drawn: the world inspector lists the named entities, the panel its winds.
    open_entity(&mut h, "meadow wind");
    click_left(&mut h, "Wind");
    let top = |h: &Harness<'_, Both>, label: &str| {
        h.get_all_by_label(label)
            .find(|n| n.rect().center().x < WIDTH / 2.0)
            .map(|n| n.rect().top())
            .expect("a header")
    };
    let wind_top = top(&h, "Wind");
    type_field(&mut h, "strength", wind_top, "0.3");
    type_field(&mut h, "wave_speed", wind_top, "4");
    let world = h.state().app.world();
    let model = &world.get::<Wind>(wind).expect("the wind").0;
    assert_eq!((model.strength, model.wave_speed), (0.3, 4.0));

    // The panel beside it shows the inspector's edit.
    h.get_by_label("meadow wind (global)").click();
    h.run();
    let panel_strength = h
        .get_by_role_and_label(accesskit::Role::Slider, "strength")
        .accesskit_node()
        .numeric_value();
    assert_eq!(
        panel_strength,
        Some(0.3),
        "the panel sees the inspector's edit"
    );

    open_entity(&mut h, "a blade");
    click_left(&mut h, "Blade");
    let blade_top = top(&h, "Blade");
    type_field(&mut h, "height", blade_top, "0.5");
    type_field(&mut h, "segments", blade_top, "5");
    let edited = h
        .state()
        .app
        .world()
        .get::<Blade>(blade)
        .expect("the blade");
    assert_eq!((edited.height, edited.segments), (0.5, 5));

    // And the plugin poses the edited blade on the next tick: five segments of 0.1.
    h.state_mut().app.update();
    let pose = h
        .state()
        .app
        .world()
        .get::<BladePose>(blade)
        .expect("a pose");
    assert_eq!(pose.segment_count(), 5);
    for pair in pose.joints().windows(2) {
        assert!((pair[0].distance(pair[1]) - 0.1).abs() < 1e-6, "{pair:?}");
    }
}

/// What `cargo tree ARGS` prints for this workspace (offline, from the lock file).
fn cargo_tree(args: &[&str]) -> String {
    let out = std::process::Command::new(env!("CARGO"))
        .arg("tree")
        .arg("--offline")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo tree runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Each line of a `cargo tree --prefix depth --format {p}` listing as (depth, name,
/// version).
fn tree_lines(tree: &str) -> Vec<(u32, &str, &str)> {
    tree.lines()
        .filter_map(|line| {
            let digits = line.len() - line.trim_start_matches(|c: char| c.is_ascii_digit()).len();
            let depth = line[..digits].parse().ok()?;
            let mut words = line[digits..].split_whitespace();
            Some((depth, words.next()?, words.next()?))
        })
        .collect()
}

/// `cargo tree` over the whole workspace, dev-dependencies included, finds one egui and
/// one bevy_egui: the panel and bevy-inspector-egui share them.
#[test]
fn one_egui_in_the_build() {
    let args = [
        "--workspace",
        "--edges",
        "normal,dev,build",
        "--prefix",
        "depth",
        "--format",
        "{p}",
    ];
    // The positive control: read the same way, the whole tree names each of them, at
    // one version; so a change in `cargo tree`'s output cannot make the check below
    // pass on nothing.
    let whole = cargo_tree(&args);
    let lines = tree_lines(&whole);
    for name in [
        "egui",
        "bevy_egui",
        "epaint",
        "emath",
        "bevy-inspector-egui",
    ] {
        let versions: std::collections::BTreeSet<&str> = lines
            .iter()
            .filter(|(_, n, _)| *n == name)
            .map(|(_, _, v)| *v)
            .collect();
        assert_eq!(versions.len(), 1, "{name} at {versions:?} in:\n{whole}");
    }
    let tree = cargo_tree(&[&["--duplicates"][..], &args].concat());
    // With depth prefixes, the packages found twice are the lines at depth 0; the
    // workspace has some (of Bevy's own dependencies), which shows they are read.
    let duplicated: Vec<&str> = tree_lines(&tree)
        .into_iter()
        .filter(|(depth, _, _)| *depth == 0)
        .map(|(_, name, _)| name)
        .collect();
    assert!(!duplicated.is_empty(), "no duplicate read from:\n{tree}");
    for name in [
        "egui",
        "bevy_egui",
        "epaint",
        "emath",
        "bevy-inspector-egui",
    ] {
        assert!(
            !duplicated.contains(&name),
            "{name} is in the build twice:\n{tree}"
        );
    }
    // And it is there at all: the tree of the tests names it once.
    let egui = cargo_tree(&[
        "-p",
        "grass_wind_tests",
        "--edges",
        "normal,dev",
        "--invert",
        "egui",
        "--depth",
        "0",
    ]);
    assert!(egui.starts_with("egui v0.34"));
}
