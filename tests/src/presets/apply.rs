//! Applying presets: the winds and blades a preset names, a broken asset that keeps the
//! settings, and a preset that follows its file on disk.

use super::*;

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
