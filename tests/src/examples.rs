//! The crate's examples, run: each example file is compiled into this binary as a
//! module, so the code a user copies is the code tested. The headless ones run to their
//! end and are held to the oracle; the windowed ones render offscreen on the Vulkan
//! driver for a few frames and must show grass, and the `trample` example's walker
//! must leave a trail.

use std::time::Duration;

use bevy::camera::RenderTarget;
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_grass_wind::field::GrassField;
use bevy_grass_wind::prelude::*;

use crate::common::render_env::{NO_DRIVER, not_run, vulkan_driver};
use crate::common::*;

#[allow(dead_code)]
#[path = "../../crates/bevy_grass_wind/examples/minimal.rs"]
mod minimal;

#[allow(dead_code)]
#[path = "../../crates/bevy_grass_wind/examples/server.rs"]
mod server;

#[allow(dead_code)]
#[path = "../../crates/bevy_grass_wind/examples/network_clock.rs"]
mod network_clock;

#[allow(dead_code)]
#[path = "../../crates/bevy_grass_wind/examples/field.rs"]
mod field;

#[allow(dead_code)]
#[path = "../../crates/bevy_grass_wind/examples/attachments.rs"]
mod attachments;

#[allow(dead_code)]
#[path = "../../crates/bevy_grass_wind/examples/local_winds.rs"]
mod local_winds;

#[allow(dead_code)]
#[path = "../../crates/bevy_grass_wind/examples/trample.rs"]
mod trample;

#[allow(dead_code)]
#[path = "../../crates/bevy_grass_wind/examples/styles.rs"]
mod styles;

#[allow(dead_code)]
#[path = "../../crates/bevy_grass_wind/examples/terrain.rs"]
mod terrain;

#[allow(dead_code)]
#[path = "../../crates/bevy_grass_wind/examples/edits.rs"]
mod edits;

#[allow(dead_code)]
#[path = "../../crates/bevy_grass_wind/examples/mesh_ground.rs"]
mod mesh_ground;

#[allow(dead_code)]
#[path = "../../crates/bevy_grass_wind/examples/bodies_avian.rs"]
mod bodies_avian;

#[allow(dead_code)]
#[path = "../../crates/bevy_grass_wind/examples/bodies_rapier.rs"]
mod bodies_rapier;

#[allow(dead_code)]
#[path = "../../crates/bevy_grass_wind/examples/multiplayer.rs"]
mod multiplayer;

#[allow(dead_code)]
#[path = "../../crates/bevy_grass_wind_inspector/examples/own_panel.rs"]
mod own_panel;

#[allow(dead_code)]
#[path = "../../crates/grass_sandbox/examples/beside_world_inspector.rs"]
mod beside_world_inspector;

// The README's first field: the `first_field` crate's main.rs, which is the README's
// snippet byte for byte (checked below).
#[allow(dead_code)]
mod first_field {
    include!("../first_field/src/main.rs");

    /// What the snippet's `main` adds to `app` beside Bevy's plugins: the plugin and its
    /// `setup`.
    pub(super) fn readme(app: &mut App) {
        app.add_plugins(GrassWindPlugin::default())
            .add_systems(Startup, setup);
    }
}

/// Updates until the app asks to exit; the seconds of `Time` it ran.
fn run_to_exit(app: &mut App, most: u32) -> f64 {
    for _ in 0..most {
        app.update();
        if let Some(exit) = app.should_exit() {
            assert_eq!(exit, AppExit::Success);
            return elapsed(app);
        }
    }
    panic!("the example did not exit within {most} updates");
}

#[test]
fn minimal_poses_its_blade_as_the_model_and_exits_after_five_seconds() {
    let step = 1.0 / 60.0;
    let mut app = headless_app(step, minimal::MinimalExample);
    let ran = run_to_exit(&mut app, 400);
    assert!(
        (minimal::RUN_FOR..minimal::RUN_FOR + 1.5 * step).contains(&ran),
        "exited after {ran} s"
    );
    let world = app.world_mut();
    let pose = world
        .query_filtered::<&BladePose, With<minimal::Watched>>()
        .single(world)
        .expect("one watched blade");
    // The model: 1 unit in 8 segments, linear, k = 1, b = ω(t) along +X, rooted at
    // (2, 0, 3).
    let t = pose.time();
    assert!(t > 4.9, "posed at {t}");
    let want = oracle::joints_2d(1.0, 8, &|s| s, 1.0, oracle::omega(t));
    let want: Vec<Vec3> = want
        .iter()
        .map(|&(x, y)| Vec3::new(2.0 + x as f32, y as f32, 3.0))
        .collect();
    assert_joints(pose.joints(), &want, 1e-5, "minimal's blade");
    assert!((want[8].x - 2.0).abs() > 1e-3, "the blade bends");
}

#[test]
fn the_server_answers_gameplay_with_the_models_wind_and_pose() {
    let mut app = headless_app(1.0 / 30.0, server::ServerExample);
    run_to_exit(&mut app, 300);
    let world = app.world_mut();
    let feet = world
        .query_filtered::<&Transform, With<server::Player>>()
        .single(world)
        .expect("one player")
        .translation;
    let report = world.resource::<server::Report>();
    let t = report.time;
    assert!(t > 2.5, "asked at {t}");
    assert!(report.ticks >= 145, "{} ticks", report.ticks);
    assert!(feet.x > 15.0, "the player walked to x = {}", feet.x);
    // The same winds as docs/model.md has them: waves at 6 m/s, and the pad's radial
    // downwash (sphere of 6 m, 2 m falloff, steady 0.9, strength 0.8).
    let winds = [
        oracle::ModelWind {
            wave_speed: 6.0,
            ..oracle::ModelWind::default()
        },
        oracle::ModelWind {
            strength: 0.8,
            mean: 0.9,
            layers: Vec::new(),
            origin: [20.0, 0.0, 0.0],
            region: Some(oracle::ModelRegion {
                shape: oracle::ModelShape::Sphere(6.0),
                falloff: 2.0,
                radial: true,
            }),
            ..oracle::ModelWind::default()
        },
    ];
    let downwash = winds[1].vector(oracle_point(feet), t);
    assert!(
        downwash[0] < -0.5,
        "the pad's downwash reaches the player: {downwash:?}"
    );
    let w = oracle::wind_sum(&winds, oracle_point(feet), t);
    let wind = Vec3::new(w[0] as f32, w[1] as f32, w[2] as f32);
    assert!(
        (report.wind - wind).abs().max_element() < 1e-5,
        "wind at the player: {} against the model's {wind}",
        report.wind
    );
    let (h, n) = server::TALL_GRASS;
    let joints = oracle::joints_3d(
        oracle_point(feet),
        [0.0, 1.0, 0.0],
        f64::from(h),
        n,
        &|s| s,
        1.0,
        w,
    );
    let tip = joints[n as usize];
    let tip = Vec3::new(tip[0] as f32, tip[1] as f32, tip[2] as f32);
    assert!(
        (report.tip - tip).abs().max_element() < 1e-5 * h,
        "tip {} against the model's {tip}",
        report.tip
    );
}

#[test]
fn two_clients_on_the_servers_clock_pose_every_blade_alike() {
    let ticks = 60;
    let compared = network_clock::run(ticks).expect("identical poses");
    assert_eq!(
        compared,
        ticks as usize * 64,
        "every blade of every tick compared"
    );

    // The control: on their own `Time`s (60 and 45 frames a second) the two clients
    // disagree, so the comparison above can fail.
    let mut a = network_clock::client(Duration::from_secs_f64(1.0 / 60.0), false);
    let mut b = network_clock::client(Duration::from_secs_f64(1.0 / 45.0), true);
    for app in [&mut a, &mut b] {
        app.insert_resource(GrassClock::Game);
        for _ in 0..10 {
            app.update();
        }
    }
    let (pa, pb) = (network_clock::poses(&mut a), network_clock::poses(&mut b));
    assert_eq!(pa.len(), 64);
    assert!(
        pa.iter().zip(&pb).any(|(x, y)| x.1 != y.1),
        "on their own clocks the clients differ"
    );
}

const WIDTH: u32 = 320;
const HEIGHT: u32 = 180;

/// Runs a windowed example offscreen: its plugin on Bevy's renderer without a window,
/// its fields thinned to `density` (lavapipe rasterises on the CPU), its camera drawing
/// into an image. The share of pixels that are grass green, in the first picture that
/// shows any, and how many pixels a picture 20 frames later (a third of a second of
/// wind) has changed: a field the wind moves is not a still picture.
fn green_share<M>(
    example: impl bevy::app::Plugins<M>,
    density: f32,
    assets: Option<&str>,
) -> (f32, usize) {
    green_share_with(example, density, assets, false)
}

/// [`green_share`]; where `without_egui_context`, bevy_egui makes no context on the
/// example's camera (an egui drawn over an image target covers it here), so the example's
/// plugins run, their egui systems finding no context, and its grass is what is drawn.
fn green_share_with<M>(
    example: impl bevy::app::Plugins<M>,
    density: f32,
    assets: Option<&str>,
    without_egui_context: bool,
) -> (f32, usize) {
    pictures(example, density, assets, without_egui_context)
        .map_or((0.0, 0), |(first, later)| share_and_change(&first, &later))
}

/// The grass's share of two pictures 20 frames apart, and how many pixels changed
/// between them. The first picture may be drawn while pipelines are still being made (a
/// chunk or two of grass): the later one is the whole field.
fn share_and_change(first: &[u8], later: &[u8]) -> (f32, usize) {
    let changed = first
        .chunks_exact(4)
        .zip(later.chunks_exact(4))
        .filter(|(a, b)| a != b)
        .count();
    (green(first).max(green(later)), changed)
}

/// The share of a picture's pixels that are grass green.
fn green(data: &[u8]) -> f32 {
    let green = data
        .chunks_exact(4)
        .filter(|px| px[1] > px[0] + 10 && px[1] > px[2] + 10)
        .count();
    green as f32 / (WIDTH * HEIGHT) as f32
}

/// [`green_share_with`]'s two pictures (RGBA): the first that shows any grass, and one 20
/// frames later; `None` where none showed grass.
fn pictures<M>(
    example: impl bevy::app::Plugins<M>,
    density: f32,
    assets: Option<&str>,
    without_egui_context: bool,
) -> Option<(Vec<u8>, Vec<u8>)> {
    let mut app = App::new();
    let plugins = windowless_plugins();
    let plugins = match assets {
        Some(path) => plugins.set(AssetPlugin {
            file_path: path.into(),
            ..default()
        }),
        None => plugins,
    };
    app.add_plugins(plugins)
        .add_plugins(example)
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(
            16,
        )))
        .add_systems(
            Update,
            // Also once a style has set its own density.
            move |mut fields: Query<&mut GrassField, Changed<GrassField>>| {
                for mut field in &mut fields {
                    if field.spec.density > density {
                        field.spec.density = density;
                    }
                }
            },
        );
    if without_egui_context {
        app.insert_resource(bevy_egui::EguiGlobalSettings {
            auto_create_primary_context: false,
            ..default()
        });
    }
    let target = grass_wind_tests::render_target(app.world_mut(), WIDTH, HEIGHT);
    app.finish();
    app.cleanup();
    // Startup spawns the example's camera: draw it into the image.
    app.update();
    let world = app.world_mut();
    let cameras: Vec<Entity> = world
        .query_filtered::<Entity, With<Camera3d>>()
        .iter(world)
        .collect();
    assert_eq!(cameras.len(), 1, "the example has one camera");
    world
        .entity_mut(cameras[0])
        .insert(RenderTarget::Image(target.clone().into()));

    let first = first_screenshot(&mut app, &target, 300, 15, |data| {
        (green(data) > 0.0).then(|| data.to_vec())
    })?;
    let later =
        first_screenshot(&mut app, &target, 40, 20, |data| Some(data.to_vec())).unwrap_or_default();
    Some((first, later))
}

/// A UDP port on localhost that was free a moment ago.
fn free_udp_port() -> u16 {
    std::net::UdpSocket::bind((std::net::Ipv4Addr::LOCALHOST, 0))
        .and_then(|s| s.local_addr())
        .map_or(5000, |a| a.port())
}

/// An app of a windowed example's plugin on Bevy's plugins without a renderer (no GPU
/// backend), 16 ms a frame: its main world alone.
fn example_without_renderer(example: impl Plugin) -> App {
    crate::common::init_pools();
    let mut app = App::new();
    app.add_plugins(
        windowless_plugins().set(bevy::render::RenderPlugin {
            render_creation: bevy::render::settings::WgpuSettings {
                backends: None,
                ..default()
            }
            .into(),
            ..default()
        }),
    )
    .add_plugins(example)
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(
        16,
    )));
    app.finish();
    app.cleanup();
    app
}

#[test]
fn the_windowed_examples_draw_grass_offscreen() {
    if !vulkan_driver() {
        not_run(
            "examples::the_windowed_examples_draw_grass_offscreen",
            NO_DRIVER,
        );
        return;
    }
    for (name, share) in [
        ("field", green_share(field::FieldExample, 15.0, None)),
        (
            "attachments",
            green_share(attachments::AttachmentsExample, 100.0, None),
        ),
        (
            "local_winds",
            green_share(local_winds::LocalWindsExample, 15.0, None),
        ),
        ("trample", green_share(trample::TrampleExample, 15.0, None)),
        ("terrain", green_share(terrain::TerrainExample, 15.0, None)),
        ("edits", green_share(edits::EditsExample, 15.0, None)),
        (
            "mesh_ground",
            green_share(mesh_ground::MeshGroundExample, 40.0, None),
        ),
        (
            "bodies_avian",
            green_share(bodies_avian::AvianBodiesExample, 15.0, None),
        ),
        (
            "bodies_rapier",
            green_share(bodies_rapier::RapierBodiesExample, 15.0, None),
        ),
        (
            "styles",
            green_share(styles::StylesExample, 15.0, Some(&styles::assets())),
        ),
        // The multiplayer example's server with its window (its own walkers walk).
        (
            "multiplayer server",
            green_share(
                multiplayer::Multiplayer(multiplayer::Args {
                    server: true,
                    headless: false,
                    ticks: None,
                    port: free_udp_port(),
                }),
                15.0,
                None,
            ),
        ),
    ] {
        shows_moving_grass(name, share);
    }
}

/// An example's [`green_share`]: some grass, and the wind moving it.
fn shows_moving_grass(name: &str, (share, changed): (f32, usize)) {
    println!(
        "{name}: {:.1}% of the picture is grass; {changed} pixels changed 20 frames on",
        share * 100.0
    );
    assert!(share > 0.02, "{name}: {:.2}% grass", share * 100.0);
    assert!(
        changed > 50,
        "{name}: a still picture ({changed} pixels changed)"
    );
}

#[test]
fn the_trample_examples_walker_lays_the_grass_it_crossed() {
    let mut app = example_without_renderer(trample::TrampleExample);
    for _ in 0..120 {
        app.update();
    }
    let world = app.world_mut();
    assert!(
        !world
            .resource::<bevy_grass_wind::trample::TrampleMap>()
            .is_empty()
    );
    let (mut laid, mut laid_far) = (0, 0);
    for (blade, pose) in world.query::<(&Blade, &BladePose)>().iter(world) {
        let (root, tip) = (pose.joints()[0], pose.tip().expect("a tip"));
        let lean = Vec2::new(tip.x - root.x, tip.z - root.z).length() / blade.height;
        // The wind alone (strength 0.4) leans a tip by at most about 0.35 H.
        if lean > 0.45 {
            laid += 1;
            // Only along the circle it walked.
            let off_path = (Vec2::new(root.x, root.z).length() - trample::CIRCLE).abs();
            if off_path > 0.6 {
                laid_far += 1;
            }
        }
    }
    assert!(laid > 20, "{laid} blades laid down");
    assert_eq!(laid_far, 0, "{laid_far} blades laid away from the path");
}

/// The `styles` example dresses its field in the first shipped style once it loads, and
/// Space turns it to the next: the field then has that style's look.
#[test]
fn the_styles_example_steps_through_the_shipped_styles() {
    crate::common::init_pools();
    let mut app = App::new();
    app.add_plugins(
        windowless_plugins()
            .set(bevy::render::RenderPlugin {
                render_creation: bevy::render::settings::WgpuSettings {
                    backends: None,
                    ..default()
                }
                .into(),
                ..default()
            })
            .set(AssetPlugin {
                file_path: styles::assets(),
                ..default()
            }),
    )
    .add_plugins(styles::StylesExample);
    app.finish();
    app.cleanup();
    let file = |n: usize| {
        let path = format!(
            "{}/styles/{}.style.ron",
            styles::assets(),
            styles::STYLES[n]
        );
        bevy_grass_wind::field::FieldStyle::load_file(path).expect("a shipped style")
    };
    // Each style dresses the example's 16 m field as the plugin does.
    let dressed = |n: usize| GrassField::from_style(Vec2::splat(16.0), &file(n)).expect("it suits");
    let wait_for = |app: &mut App, want: &GrassField, what: &str| {
        for _ in 0..600 {
            app.update();
            let world = app.world_mut();
            let field = world
                .query::<&GrassField>()
                .single(world)
                .expect("one field");
            if field.spec == want.spec && field.tip_color == want.tip_color {
                return;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        panic!("the field never took the {what} style");
    };
    assert_ne!(dressed(0).spec, dressed(1).spec, "two styles that differ");
    wait_for(&mut app, &dressed(0), styles::STYLES[0]);
    // Space, as the window would send it: pressed for one frame, then released.
    for state in [
        bevy::input::ButtonState::Pressed,
        bevy::input::ButtonState::Released,
    ] {
        app.world_mut()
            .write_message(bevy::input::keyboard::KeyboardInput {
                key_code: KeyCode::Space,
                logical_key: bevy::input::keyboard::Key::Space,
                state,
                text: None,
                repeat: false,
                window: Entity::PLACEHOLDER,
            });
        app.update();
    }
    wait_for(&mut app, &dressed(1), styles::STYLES[1]);
}

/// The `terrain` example's blades stand on its terrain: each root's height is the
/// terrain's at the root (the noise's formula, evaluated here), to within what sampling
/// the height function on its grid (1/32 of a chunk) can lose on hills of this size
/// (away from the rim, where the grid's last row is clamped), and `FieldBlades` answers
/// the same roots.
#[test]
fn the_terrain_examples_blades_stand_on_its_terrain() {
    use bevy::ecs::system::RunSystemOnce;
    use bevy_grass_wind::field::{FieldBlades, FieldLayout};
    let mut app = crate::field::windless_app(1.0, ());
    let field = app.world_mut().spawn(terrain::field()).id();
    app.update();
    let blades = app
        .world()
        .get::<FieldLayout>(field)
        .expect("built")
        .blades();
    assert!(blades.len() > 50_000, "{} blades", blades.len());
    // Within a quarter metre of the field's rim the grid's last row is clamped, and the
    // blades there read it (the GPU reads the same grid): held apart, and reported.
    let (mut worst, mut rim, mut sum, mut inner) = (0.0f32, 0.0f32, 0.0f32, 0usize);
    let (mut low, mut high) = (f32::MAX, f32::MIN);
    for (_, blade) in &blades {
        let want = terrain::TERRAIN.height(blade.root.xz());
        let error = (blade.root.y - want).abs();
        if (blade.root - terrain::CENTER).xz().abs().max_element() > 14.75 {
            rim = rim.max(error);
            continue;
        }
        worst = worst.max(error);
        sum += error;
        inner += 1;
        (low, high) = (low.min(want), high.max(want));
    }
    let mean = sum / inner as f32;
    assert!(
        high - low > 2.0,
        "hills {low} to {high}: no terrain to follow"
    );
    assert!(
        worst < 0.01 && mean < 0.002,
        "worst {worst} m, mean {mean} m off the terrain"
    );
    // The CPU's answers stand on the same ground.
    let ids: Vec<_> = blades
        .iter()
        .step_by(997)
        .map(|(id, b)| (*id, b.root))
        .collect();
    let answers = app
        .world_mut()
        .run_system_once(move |fields: FieldBlades| {
            ids.iter()
                .map(|(id, root)| (fields.blade(field, *id).expect("a blade").data.root, *root))
                .collect::<Vec<_>>()
        })
        .expect("FieldBlades runs");
    for (answer, root) in answers {
        assert_eq!(answer, root);
    }
    println!(
        "terrain: {} blades on hills from {low:.2} to {high:.2} m, worst {worst:.4} m and \
         mean {mean:.5} m off the terrain ({inner} inside the rim's quarter metre; at the \
         rim, {rim:.4} m)",
        blades.len()
    );
}

#[test]
fn the_mesh_ground_examples_blades_stand_on_its_meadow_and_its_boulder() {
    use bevy_grass_wind::field::FieldLayout;
    let mut app = example_without_renderer(mesh_ground::MeshGroundExample);
    for _ in 0..3 {
        app.update();
    }
    let world = app.world_mut();
    let mut fields = world.query::<(&GrassField, &FieldLayout)>();
    let fields: Vec<(GrassField, FieldLayout)> = fields
        .iter(world)
        .map(|(f, l)| (f.clone(), l.clone()))
        .collect();
    assert_eq!(fields.len(), 2, "the meadow's field and the boulder's");
    let (mut meadow, mut boulder) = (0, 0);
    for (field, layout) in &fields {
        assert!(layout.mesh.is_some(), "built on its mesh");
        let blades = layout.blades();
        let flat = FieldLayout {
            mesh: None,
            ..layout.clone()
        };
        if field.spec.half_size.x < 5.0 {
            // On the boulder's top: the unit sphere in its frame, within the chord's sag.
            let to_local = mesh_ground::boulder_place().compute_affine().inverse();
            for (_, b) in &blades {
                let p = to_local.transform_point3(b.root);
                assert!(
                    (p.length() - 1.0).abs() < 0.01 && p.y > -0.01,
                    "{p}: root {}",
                    b.root
                );
                // Along the rock's normal: outward.
                let out = (p / mesh_ground::boulder_place().scale).normalize();
                assert!(b.up.dot(out) > 0.95, "up {} at {p}", b.up);
            }
            boulder = blades.len();
        } else {
            // On the meadow, within its mesh's square, at its height (the triangles
            // between its corners' heights, within their sag).
            let to_local = mesh_ground::meadow_place().compute_affine().inverse();
            let half = mesh_ground::MEADOW_HALF + 1e-3;
            for (_, b) in &blades {
                let p = to_local.transform_point3(b.root);
                assert!(p.x.abs() <= half && p.z.abs() <= half, "{p} off the mesh");
                let want = mesh_ground::meadow_height(p.x, p.z);
                assert!((p.y - want).abs() < 0.01, "{p}: the meadow is at {want}");
            }
            meadow = blades.len();
            // The rectangle past the mesh's rim has no grass: a flat field there would.
            assert!(
                flat.blades().len() > blades.len() * 3 / 2,
                "{} of {}",
                blades.len(),
                flat.blades().len()
            );
        }
    }
    assert!(meadow > 20_000 && boulder > 5_000, "{meadow}, {boulder}");
    println!("mesh_ground: {meadow} blades on the meadow's mesh, {boulder} on the boulder");
}

/// Runs a bodies example's plugin without a renderer for two seconds; returns the
/// trample map's cells trampled along the ball's line (z = −1.5) and the crate's
/// (z = 1.5), as the share of points of each line's first 2 m that are trampled.
fn bodies_trails(example: impl Plugin) -> (f32, f32) {
    let mut app = example_without_renderer(example);
    for _ in 0..120 {
        app.update();
    }
    let map = app
        .world()
        .resource::<bevy_grass_wind::trample::TrampleMap>();
    let share = |z: f32| {
        let points = (0..20).map(|i| bodies_avian::START + 0.5 + i as f32 * 0.1);
        // The cell under each point: its depth (on a footprint's centre line the
        // pushes either side cancel in a⃗).
        let h = map.cells().params().cell_size;
        let cell = |v: f32| (v / h).floor() as i32;
        points
            .filter(|&x| {
                map.cells()
                    .cell(cell(x), cell(z))
                    .is_some_and(|c| c.depth > 0.0)
            })
            .count() as f32
            / 20.0
    };
    (share(-1.5), share(1.5))
}

/// Both bodies examples' ball and crate trample their lines through the grass, with
/// either engine.
#[test]
fn the_bodies_examples_ball_and_crate_trample_their_lines() {
    for (name, (ball, crate_)) in [
        (
            "bodies_avian",
            bodies_trails(bodies_avian::AvianBodiesExample),
        ),
        (
            "bodies_rapier",
            bodies_trails(bodies_rapier::RapierBodiesExample),
        ),
    ] {
        println!("{name}: the ball's line {ball:.2} trampled, the crate's {crate_:.2}");
        assert!(ball > 0.9, "{name}: the ball's line {ball}");
        assert!(crate_ > 0.9, "{name}: the crate's line {crate_}");
    }
}

/// The `edits` example's edits hold on the CPU as its comments say, a mask cell (0.25 m)
/// in from each brush's rim: no blade on the building's pad (but on the path painted back across its corner), the lawn's blades
/// at a fifth of their height (to the mask's 1/255), and their own height elsewhere.
#[test]
fn the_edits_examples_pad_is_bare_and_its_lawn_mown() {
    use bevy_grass_wind::field::{FieldLayout, GrassField};
    let mut app = example_without_renderer(edits::EditsExample);
    for _ in 0..5 {
        app.update();
    }
    let world = app.world_mut();
    let (layout, field) = world
        .query_filtered::<(&FieldLayout, &GrassField), With<edits::Meadow>>()
        .single(world)
        .expect("the meadow");
    let spec = &layout.spec;
    let _ = field;
    let inside = |(c, h): (Vec3, Vec2), p: Vec3, by: f32| {
        (p.x - c.x).abs() < h.x - by && (p.z - c.z).abs() < h.y - by
    };
    let path = edits::PAD.0 + Vec3::new(-2.6, 0.0, 2.0);
    let (mut on_pad, mut mown, mut tall) = (0, 0, 0);
    let (cx, cz) = spec.grid();
    for z in 0..cz {
        for x in 0..cx {
            // The same chunk unedited: each blade's height before the edits.
            let plain = spec.chunk(
                (x, z),
                layout.center,
                &bevy_grass_wind::grass_wind::scatter::Ground::Flat,
            );
            let before: std::collections::HashMap<u32, f32> = plain
                .indices
                .iter()
                .zip(&plain.blades)
                .map(|(i, b)| (*i, b.height))
                .collect();
            let chunk = layout.chunk((x, z));
            for (index, blade) in chunk.indices.iter().zip(&chunk.blades) {
                let (root, height) = (blade.root, blade.height);
                let was = before[index];
                // A cell in from the pad's rim and from the path's.
                if inside(edits::PAD, root, 0.3) && (root - path).xz().length() > 1.5 {
                    on_pad += 1;
                }
                // A cell in from the lawn's rim (the mask's cells are 0.25 m), each
                // blade at a fifth of its height (the mask keeps shares in 1/255ths).
                if inside(edits::LAWN, root, 0.3) {
                    assert!(
                        (height / was - 0.2).abs() <= 1.0 / 255.0,
                        "a lawn blade {height} of {was}"
                    );
                    mown += 1;
                } else if !inside(edits::PAD, root, -1.5) && !inside(edits::LAWN, root, -0.5) {
                    assert_eq!(height, was, "an unedited blade at {root}");
                    tall += 1;
                }
            }
        }
    }
    println!("edits: {on_pad} blades on the pad, {mown} mown, {tall} at full height");
    assert_eq!(on_pad, 0, "blades on the building's pad");
    assert!(mown > 100 && tall > 100, "{mown} mown, {tall} tall");
}

/// The multiplayer example headless, over UDP on localhost: a server to tick 90, a client
/// from the start and one that joins a second later. Both clients take tick 90 and say
/// the same last line as the server, its map's hash.
#[test]
fn the_multiplayer_examples_server_and_clients_end_on_the_same_line() {
    use std::time::Instant;
    let port = free_udp_port();
    let side = |server| {
        let args = multiplayer::Args {
            server,
            headless: true,
            ticks: Some(90),
            port,
        };
        let mut app = App::new();
        app.add_plugins((
            MinimalPlugins,
            bevy::state::app::StatesPlugin,
            TransformPlugin,
            multiplayer::Multiplayer(args),
        ));
        app.finish();
        app.cleanup();
        app
    };
    let line = |app: &App| app.world().resource::<multiplayer::LastLine>().0.clone();
    let mut server = side(true);
    let mut clients = vec![side(false)];
    let start = Instant::now();
    loop {
        server.update();
        for c in &mut clients {
            c.update();
        }
        if clients.len() == 1 && start.elapsed() > Duration::from_secs(1) {
            clients.push(side(false));
        }
        if clients.len() == 2 && clients.iter().all(|c| line(c).is_some()) {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the clients did not end"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let said = line(&server).expect("the server's last line");
    assert!(
        said.starts_with("tick 90 map ") && said.len() == "tick 90 map ".len() + 16,
        "{said}"
    );
    let map = server
        .world()
        .resource::<bevy_grass_wind::trample::TrampleMap>();
    assert!(map.len() > 20, "the walkers trampled {} cells", map.len());
    for c in &clients {
        assert_eq!(line(c).as_deref(), Some(said.as_str()));
    }
    assert_eq!(multiplayer::fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
}

#[test]
fn the_panel_examples_draw_grass_offscreen_under_their_panels() {
    let test = "examples::the_panel_examples_draw_grass_offscreen_under_their_panels";
    if !vulkan_driver() {
        return not_run(test, NO_DRIVER);
    }
    // Their panels are drawn and driven by the panel tests (`panel`, `beside_inspector`);
    // here the examples' own apps run offscreen and draw their moving grass.
    for (name, share) in [
        // The panel inside the game's own egui window, over the example's field.
        (
            "own_panel",
            green_share_with(
                (bevy_egui::EguiPlugin::default(), own_panel::OwnPanelExample),
                15.0,
                None,
                true,
            ),
        ),
        // This crate's panel beside the world inspector, one egui for both.
        (
            "beside_world_inspector",
            green_share_with(
                beside_world_inspector::BesideWorldInspectorExample,
                60.0,
                None,
                true,
            ),
        ),
    ] {
        shows_moving_grass(name, share);
    }
}

/// The README's first snippet (its first `rust` block), as the README gives it.
fn readme_first_snippet() -> &'static str {
    let readme = include_str!("../../README.md");
    let start = readme
        .find("```rust")
        .expect("the README has a Rust snippet");
    let body = &readme[start..];
    let body = &body[body.find('\n').expect("a fence line") + 1..];
    &body[..body.find("```").expect("the snippet ends")]
}

/// The mean brightness (the mean of R, G and B, 0 to 255) of a picture's lower half: the
/// meadow, under the horizon of the README's camera.
fn ground_brightness(data: &[u8]) -> f32 {
    let lower = &data[data.len() / 2..];
    let sum: u64 = lower
        .chunks_exact(4)
        .map(|px| u64::from(px[0]) + u64::from(px[1]) + u64::from(px[2]))
        .sum();
    sum as f32 / (3 * lower.len() / 4) as f32
}

#[test]
fn the_readmes_first_field_is_a_crate_of_its_own_that_draws_a_lit_meadow() {
    // Pasted: the crate's main.rs is the README's snippet, byte for byte.
    assert_eq!(
        readme_first_snippet(),
        include_str!("../first_field/src/main.rs"),
        "tests/first_field/src/main.rs is not the README's first snippet"
    );
    if !vulkan_driver() {
        not_run(
            "the_readmes_first_field_is_a_crate_of_its_own_that_draws_a_lit_meadow",
            NO_DRIVER,
        );
        return;
    }
    // Its `main` without the window: the same plugins, its `setup`, drawn offscreen.
    let (first, later) =
        pictures(first_field::readme, f32::MAX, None, false).expect("the meadow draws");
    shows_moving_grass("README's first field", share_and_change(&first, &later));
    // Lit by its sun: the same scene with the sun taken away is darker.
    let sunless = |app: &mut App| {
        first_field::readme(app);
        app.add_systems(
            PostStartup,
            |mut commands: Commands, suns: Query<Entity, With<DirectionalLight>>| {
                for sun in &suns {
                    commands.entity(sun).despawn();
                }
            },
        );
    };
    let (_, dark) = pictures(sunless, f32::MAX, None, false).expect("the sunless meadow draws");
    let (lit, unlit) = (ground_brightness(&later), ground_brightness(&dark));
    println!(
        "README's first field: the meadow's brightness {lit:.1} lit, {unlit:.1} without its sun"
    );
    assert!(
        lit > 1.25 * unlit + 5.0,
        "the sun lights the meadow: {lit:.1} against {unlit:.1} without it"
    );
}
