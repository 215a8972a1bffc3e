//! The panel's apply functions, as plain calls on a headless app's world.

use std::path::PathBuf;

use crate::common::{headless_app, init_pools};
use bevy::prelude::*;
use bevy_grass_wind::patch::InPatch;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::presets::{BladeSettings, GrassPreset};
use bevy_grass_wind_inspector::{
    BladeTarget, GrassWindInspectorPlugin, apply_blade_settings, direction_degrees, load_preset,
    ron_text, rust_code, save_preset, scrub_to, set_direction_degrees, step_time, wind_time,
};

fn app() -> App {
    headless_app(1.0 / 60.0, GrassWindPlugin::default())
}

#[test]
fn blade_settings_reach_all_a_field_or_the_picked_blade() {
    let mut app = app();
    let (field_a, field_b) = (
        app.world_mut().spawn_empty().id(),
        app.world_mut().spawn_empty().id(),
    );
    let a: Vec<Entity> = (0..3)
        .map(|_| {
            app.world_mut()
                .spawn((Blade::new(1.0, 8), InPatch(field_a)))
                .id()
        })
        .collect();
    let b: Vec<Entity> = (0..2)
        .map(|_| {
            app.world_mut()
                .spawn((Blade::new(1.0, 8), InPatch(field_b)))
                .id()
        })
        .collect();
    let settings = Blade::new(0.5, 4)
        .with_influence(Influence::Power(2.0))
        .with_stiffness(0.7);

    assert_eq!(
        apply_blade_settings(app.world_mut(), BladeTarget::Picked, Some(a[1]), &settings),
        1
    );
    assert_eq!(app.world().get::<Blade>(a[1]), Some(&settings));
    assert_eq!(app.world().get::<Blade>(a[0]).map(|b| b.segments), Some(8));

    let other = Blade::new(2.0, 3);
    assert_eq!(
        apply_blade_settings(app.world_mut(), BladeTarget::FieldPatch, Some(b[0]), &other),
        2
    );
    for &e in &b {
        assert_eq!(app.world().get::<Blade>(e), Some(&other));
    }
    assert_ne!(app.world().get::<Blade>(a[0]), Some(&other));

    assert_eq!(
        apply_blade_settings(app.world_mut(), BladeTarget::All, None, &other),
        3,
        "the two of field b already match"
    );
    app.update();
    // The poses follow the same tick.
    for e in a.iter().chain(&b) {
        assert_eq!(
            app.world()
                .get::<BladePose>(*e)
                .map(BladePose::segment_count),
            Some(3)
        );
    }
}

#[test]
fn direction_is_a_compass_angle() {
    let mut wind = WindModel::default();
    assert!(direction_degrees(&wind).abs() < 1e-9);
    set_direction_degrees(&mut wind, 90.0);
    assert!((wind.direction - Vec3::Z).length() < 1e-6);
    set_direction_degrees(&mut wind, -135.0);
    assert!((direction_degrees(&wind) + 135.0).abs() < 1e-4);
    assert_eq!(wind.direction.y, 0.0);
}

#[test]
fn scrubbing_and_stepping_move_the_wind_time() {
    let mut app = app();
    app.world_mut().spawn(Wind::default());
    let blade = app.world_mut().spawn(Blade::new(1.0, 8)).id();
    app.update();
    scrub_to(app.world_mut(), 1000.0);
    assert!((wind_time(app.world()) - 1000.0).abs() < 1e-9);
    app.world_mut().resource_mut::<Time<Virtual>>().pause();
    app.update();
    let t = app.world().resource::<WindFrame>().time();
    assert!((t - 1000.0).abs() < 1e-6, "{t}");
    assert!(
        (app.world()
            .get::<BladePose>(blade)
            .map(BladePose::time)
            .unwrap_or_default()
            - t)
            .abs()
            < 1e-12
    );
    step_time(app.world_mut(), 0.5);
    app.update();
    let t2 = app.world().resource::<WindFrame>().time();
    assert!((t2 - (t + 0.5)).abs() < 1e-6, "{t2}");
}

#[test]
fn presets_load_save_and_revert_and_broken_files_change_nothing() {
    let mut app = app();
    app.world_mut().spawn(Wind::default());
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("inspector-presets");
    std::fs::create_dir_all(&dir).expect("a folder");
    let shipped = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/presets");

    let before = load_preset(app.world_mut(), &shipped.join("gusty.ron")).expect("gusty loads");
    assert_eq!(before.winds, vec![WindModel::default()]);
    let gusty = GrassPreset::load_file(shipped.join("gusty.ron")).expect("gusty");
    let mut q = app.world_mut().query::<&Wind>();
    assert_eq!(
        q.iter(app.world()).map(|w| w.0.clone()).collect::<Vec<_>>(),
        gusty.winds
    );

    let broken = dir.join("broken.ron");
    std::fs::write(&broken, "(winds: [(wave_speed: -3.0)])").expect("write");
    let err = load_preset(app.world_mut(), &broken).expect_err("a broken preset fails");
    assert!(err.to_string().contains("broken.ron:1:"), "{err}");
    let mut q = app.world_mut().query::<&Wind>();
    assert_eq!(
        q.iter(app.world()).map(|w| w.0.clone()).collect::<Vec<_>>(),
        gusty.winds,
        "settings kept"
    );

    let saved = save_preset(
        app.world_mut(),
        &dir,
        "saved",
        BladeSettings {
            stiffness: Some(0.5),
            ..default()
        },
    )
    .expect("saves");
    assert_eq!(saved, dir.join("saved.ron"));
    let back = GrassPreset::load_file(&saved).expect("loads back");
    assert_eq!(back.winds, gusty.winds);
    assert_eq!(back.blades.stiffness, Some(0.5));

    before.apply(app.world_mut());
    let mut q = app.world_mut().query::<&Wind>();
    assert_eq!(
        q.iter(app.world()).map(|w| w.0.clone()).collect::<Vec<_>>(),
        vec![WindModel::default()],
        "reverted"
    );
}

#[test]
fn a_missing_egui_plugin_is_named_at_start_up() {
    let result = std::panic::catch_unwind(|| {
        init_pools();
        let mut app = App::new();
        app.add_plugins((
            MinimalPlugins,
            GrassWindPlugin::default(),
            GrassWindInspectorPlugin::default(),
        ));
        app.finish();
    });
    let err = result.expect_err("start-up fails without EguiPlugin");
    let text = err
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| err.downcast_ref::<&str>().map(|s| (*s).to_owned()))
        .unwrap_or_default();
    assert!(text.contains("EguiPlugin::default()"), "{text}");
}

#[test]
fn copy_as_rust_names_every_changed_value_and_copy_as_ron_reads_back() {
    let mut app = app();
    let mut gusty = Wind::default()
        .with_direction(Vec3::new(0.6, 0.0, -0.8))
        .with_strength(0.75)
        .with_mean(0.25)
        .with_wave_speed(6.5);
    gusty.noise.layers = vec![
        NoiseLayer::new(0.6, 0.5).expect("a layer"),
        NoiseLayer::new(-0.3, 0.125).expect("a layer"),
    ];
    app.world_mut().spawn(gusty.clone());
    app.world_mut().spawn(Wind::default());
    app.world_mut().spawn((
        Wind::steady(0.9).with_region(WindRegion::sphere(3.5, 1.25).with_radial(true)),
        Transform::from_xyz(2.0, 0.0, -1.5),
    ));
    app.world_mut().spawn((
        Wind::steady(0.4)
            .with_direction(Vec3::Z)
            .with_region(WindRegion::cuboid(Vec3::new(3.0, 6.0, 10.0), 0.5)),
        Transform::from_xyz(-4.0, 0.0, 2.0).with_rotation(Quat::from_rotation_y(0.5)),
    ));
    app.update();
    let blade = Blade::new(0.7, 6)
        .with_influence(Influence::PowerPlusLinear(2.5))
        .with_stiffness(0.4);
    let rust = rust_code(app.world_mut(), &blade);
    for expected in [
        "Wind::default()",
        ".with_direction(Vec3::new(0.6, 0.0, -0.8))",
        ".with_strength(0.75)",
        ".with_mean(0.25)",
        ".with_wave_speed(6.5)",
        "NoiseLayer::new(0.6, 0.5)",
        "NoiseLayer::new(-0.3, 0.125)",
        ".with_noise(WindNoise::none())",
        ".with_mean(0.9)",
        "WindRegion::sphere(3.5, 1.25).with_radial(true)",
        "Transform::from_xyz(2.0, 0.0, -1.5)",
        ".with_direction(Vec3::new(0.0, 0.0, 1.0))",
        "WindRegion::cuboid(Vec3::new(3.0, 6.0, 10.0), 0.5)",
        "Transform::from_xyz(-4.0, 0.0, 2.0)",
        ".with_mean(0.4)",
        "Blade::new(0.7, 6)",
        ".with_influence(Influence::PowerPlusLinear(2.5))",
        ".with_stiffness(0.4)",
    ] {
        assert!(rust.contains(expected), "{expected} missing from:\n{rust}");
    }
    // The turned box keeps its rotation (0.5 rad about +Y); nothing else is turned.
    let quat = rust
        .split(".with_rotation(Quat::from_xyzw(")
        .nth(1)
        .and_then(|rest| rest.split("))").next())
        .expect("a rotation");
    let q: Vec<f32> = quat
        .split(", ")
        .map(|v| v.parse().expect("a number"))
        .collect();
    let turned = Quat::from_xyzw(q[0], q[1], q[2], q[3]);
    assert!(
        turned.angle_between(Quat::from_rotation_y(0.5)) < 1e-5,
        "{quat}"
    );
    assert_eq!(rust.matches(".with_rotation(").count(), 1, "{rust}");
    // Four winds, each spawned once; the default wind writes no setting.
    assert_eq!(rust.matches("Wind::default()").count(), 4, "{rust}");
    assert!(
        rust.contains("commands.spawn(\n        Wind::default(),\n    );"),
        "{rust}"
    );
    assert_eq!(rust.matches(".with_strength(").count(), 1, "{rust}");
    // It is Rust: it parses, and every call in it is one of this API's.
    let calls = rust_calls(&rust);
    for call in [
        "spawn_winds",
        "spawn",
        "with_direction",
        "with_region",
        "with_rotation",
        "with_radial",
        "with_influence",
    ] {
        assert!(calls.contains(call), "{call} not called in:\n{rust}");
    }
    let api = [
        "spawn_winds",
        "grass_blade",
        "spawn",
        "default",
        "new",
        "none",
        "steady",
        "expect",
        "from_xyz",
        "from_xyzw",
        "with_direction",
        "with_strength",
        "with_mean",
        "with_wave_speed",
        "with_noise",
        "with_region",
        "with_rotation",
        "with_radial",
        "sphere",
        "cuboid",
        "with_influence",
        "with_stiffness",
        "PowerPlusLinear",
        "Power",
    ];
    let unknown: Vec<_> = calls
        .iter()
        .filter(|c| !api.contains(&c.as_str()))
        .collect();
    assert!(
        unknown.is_empty(),
        "calls {unknown:?} are not the API's:\n{rust}"
    );
    // A default blade writes no curve or stiffness.
    let plain = rust_code(app.world_mut(), &Blade::new(1.0, 8));
    assert!(
        !plain.contains("with_influence") && !plain.contains("with_stiffness"),
        "{plain}"
    );

    // The RON reads back to the world's global winds and the blade settings given.
    let settings = BladeSettings {
        segments: Some(6),
        stiffness: Some(0.4),
        ..default()
    };
    let ron = ron_text(app.world_mut(), settings.clone());
    let back = GrassPreset::from_ron(&ron, "copied.ron").expect("the copied RON reads back");
    assert_eq!(back.winds, vec![gusty.0.clone(), WindModel::default()]);
    assert_eq!(back.blades, settings);
}

/// Every function and method named in `rust`, which must parse as a Rust file.
fn rust_calls(rust: &str) -> std::collections::BTreeSet<String> {
    use syn::visit::Visit;
    struct Calls(std::collections::BTreeSet<String>);
    impl<'a> Visit<'a> for Calls {
        fn visit_item_fn(&mut self, f: &'a syn::ItemFn) {
            self.0.insert(f.sig.ident.to_string());
            syn::visit::visit_item_fn(self, f);
        }
        fn visit_expr_method_call(&mut self, call: &'a syn::ExprMethodCall) {
            self.0.insert(call.method.to_string());
            syn::visit::visit_expr_method_call(self, call);
        }
        fn visit_expr_call(&mut self, call: &'a syn::ExprCall) {
            if let syn::Expr::Path(path) = &*call.func
                && let Some(last) = path.path.segments.last()
            {
                self.0.insert(last.ident.to_string());
            }
            syn::visit::visit_expr_call(self, call);
        }
    }
    let file = syn::parse_file(rust).unwrap_or_else(|e| panic!("not Rust ({e}):\n{rust}"));
    let mut calls = Calls(Default::default());
    calls.visit_file(&file);
    calls.0
}
