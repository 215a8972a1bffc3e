//! Tramplers from physics (feature `avian`): a ball rolling across avian3d ground
//! leaves a trail as wide as itself in the trample map, through the plugin's systems.

use avian3d::prelude::*;
use bevy::prelude::*;
use bevy_grass_wind::avian::{ColliderTrampler, footprint_radius};
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::trample::{FootprintShape, GrassTrampler, TrampleMap, TramplerShape};

/// A headless app with the plugin and avian's physics, and static ground whose top is
/// the plane y = 0.
fn app_on_ground() -> App {
    let mut app = grass_wind_tests::headless_app(
        1.0 / 60.0,
        (GrassWindPlugin::default(), PhysicsPlugins::default()),
    );
    app.world_mut().spawn((
        RigidBody::Static,
        Collider::cuboid(200.0, 0.2, 200.0),
        Transform::from_xyz(0.0, -0.1, 0.0),
    ));
    app
}

#[test]
fn a_rolling_ball_tramples_a_trail_as_wide_as_itself() {
    let mut app = app_on_ground();
    let ball = app
        .world_mut()
        .spawn((
            RigidBody::Dynamic,
            Collider::sphere(0.4),
            LinearVelocity(Vec3::new(3.0, 0.0, 0.0)),
            ColliderTrampler {
                strength: 0.9,
                ..default()
            },
            Transform::from_xyz(0.0, 0.4, 0.0),
        ))
        .id();
    for _ in 0..90 {
        app.update();
    }
    let world = app.world();
    let trampler = *world.get::<GrassTrampler>(ball).expect("required");
    assert!(
        (trampler.radius - 0.4).abs() < 0.02 && trampler.strength == 0.9,
        "{trampler:?}"
    );
    let end = world
        .get::<GlobalTransform>(ball)
        .expect("placed")
        .translation();
    assert!(end.x > 2.0, "the ball rolled to {end}");
    let map = world.resource::<TrampleMap>();
    assert!(!map.is_empty());
    // Behind the ball, within its radius of its path: trampled, pushed away from the
    // path; a ball's width beside it: untouched.
    let behind = end.x - 0.6;
    let near = map.trample_at(Vec3::new(behind, 0.0, 0.2));
    assert!(near.y > 0.05, "beside the path: {near}");
    let far = map.trample_at(Vec3::new(behind, 0.0, 1.0));
    assert_eq!(far, Vec2::ZERO, "a ball's width away: {far}");
    // The box's footprint, and a box that is not one.
    assert_eq!(
        footprint_radius(&ColliderAabb::new(Vec3::ZERO, Vec3::new(0.5, 3.0, 1.5))),
        Some(1.5)
    );
    assert_eq!(footprint_radius(&ColliderAabb::INVALID), None);
    // Wider than a trampler may be: the radius as it is, for the trampler to refuse.
    assert_eq!(
        footprint_radius(&ColliderAabb::new(Vec3::ZERO, Vec3::splat(1e6))),
        Some(1e6)
    );
}

/// A collider wider than 128 m is refused (its print past 64 m), not clamped to 64 m: it
/// tramples nothing, where a clamped one would have stamped a 64 m box.
#[test]
fn a_collider_wider_than_a_trampler_may_be_tramples_nothing() {
    let mut app = grass_wind_tests::headless_app(
        1.0 / 60.0,
        (GrassWindPlugin::default(), PhysicsPlugins::default()),
    );
    let wide = app
        .world_mut()
        .spawn((
            RigidBody::Kinematic,
            Collider::cuboid(130.0, 1.0, 20.0),
            ColliderTrampler::default(),
            Transform::from_xyz(0.0, 0.5, 0.0),
        ))
        .id();
    for _ in 0..5 {
        app.update();
    }
    let world = app.world();
    // Its print's core, 64.75 m by 9.75 m across its half, is past the limit.
    let shape = world.get::<TramplerShape>(wide).expect("required").0;
    match shape {
        FootprintShape::Rect { half_size, .. } => {
            assert!((half_size.x - 64.75).abs() < 0.01, "{shape:?}")
        }
        other => panic!("{other:?}"),
    }
    assert!(
        world.resource::<TrampleMap>().is_empty(),
        "refused: nothing trampled"
    );
}

/// A body higher above the ground than its `max_height` leaves the grass as it was; come
/// down, it tramples where it lands, with no line from where it was in the air.
#[test]
fn a_body_above_its_max_height_tramples_nothing_until_it_comes_down() {
    let mut app = app_on_ground();
    // A box 1 m a side, its lowest point 2 m up, flying along +X.
    let body = app
        .world_mut()
        .spawn((
            RigidBody::Kinematic,
            Collider::cuboid(1.0, 1.0, 1.0),
            ColliderTrampler {
                max_height: Some(0.5),
                ..default()
            },
            Transform::from_xyz(-5.0, 2.5, 0.0),
        ))
        .id();
    for i in 0..30 {
        app.world_mut()
            .get_mut::<Transform>(body)
            .expect("placed")
            .translation
            .x = -5.0 + i as f32 * 0.1;
        app.update();
    }
    assert!(
        app.world().resource::<TrampleMap>().is_empty(),
        "in the air: nothing trampled"
    );
    assert!(app.world().get::<GrassTrampler>(body).is_none());
    // Down on the ground at x = 3: it tramples there, and not along its flight.
    app.world_mut()
        .get_mut::<Transform>(body)
        .expect("placed")
        .translation = Vec3::new(3.0, 0.5, 0.0);
    for _ in 0..5 {
        app.update();
    }
    let world = app.world();
    let trampler = world
        .get::<GrassTrampler>(body)
        .expect("back on the ground");
    // A box's footprint: its rectangle, falling to nothing over the last 0.25 m.
    assert!((trampler.radius - 0.25).abs() < 1e-4, "{trampler:?}");
    let map = world.resource::<TrampleMap>();
    assert!(!map.is_empty(), "on the ground: trampled");
    assert_ne!(map.trample_at(Vec3::new(3.3, 0.0, 0.0)), Vec2::ZERO);
    assert_eq!(
        map.trample_at(Vec3::new(-2.0, 0.0, 0.0)),
        Vec2::ZERO,
        "no line from where it flew"
    );
}

/// A box turned about +Y tramples its own rectangle: every cell inside its outline, up
/// to its edges, and none beyond them.
#[test]
fn a_turned_box_tramples_its_rectangle_up_to_its_edges_and_not_beyond() {
    let mut app = app_on_ground();
    let yaw = 0.5;
    app.world_mut().spawn((
        RigidBody::Kinematic,
        Collider::cuboid(2.0, 1.0, 1.2),
        ColliderTrampler::default(),
        Transform::from_xyz(3.0, 0.5, -1.0).with_rotation(Quat::from_rotation_y(yaw)),
    ));
    for _ in 0..10 {
        app.update();
    }
    let map = app.world().resource::<TrampleMap>();
    let (trampled, edge) =
        crate::bodies::check_box_print(map, Vec2::new(3.0, -1.0), Vec2::new(1.0, 0.6), yaw, 0.25);
    eprintln!("avian: a turned 2 × 1.2 m box tramples {trampled} cells, {edge} along its edges");
}
