//! Tramplers from physics (feature `rapier`): bevy_rapier3d colliders trample in their
//! shape through the plugin's systems, as avian3d's do: a ball a trail as wide as itself,
//! a turned box its own rectangle up to its edges and not beyond them, and a body above
//! its `max_height` nothing until it comes down.

use bevy::prelude::*;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::rapier::ColliderTrampler;
use bevy_grass_wind::trample::{GrassTrampler, TrampleMap};
use bevy_rapier3d::prelude::*;

/// A headless app with the plugin and Rapier's physics, and static ground whose top is
/// the plane y = 0.
fn app_on_ground() -> App {
    let mut app = grass_wind_tests::headless_app(
        1.0 / 60.0,
        (
            GrassWindPlugin::default(),
            RapierPhysicsPlugin::<NoUserData>::default(),
        ),
    );
    app.world_mut().spawn((
        RigidBody::Fixed,
        Collider::cuboid(100.0, 0.1, 100.0),
        Transform::from_xyz(0.0, -0.1, 0.0),
    ));
    app
}

#[test]
fn a_rapier_ball_tramples_a_trail_as_wide_as_itself() {
    let mut app = app_on_ground();
    let ball = app
        .world_mut()
        .spawn((
            RigidBody::KinematicPositionBased,
            Collider::ball(0.4),
            ColliderTrampler {
                strength: 0.9,
                ..default()
            },
            Transform::from_xyz(0.0, 0.4, 0.0),
        ))
        .id();
    for i in 0..60 {
        app.world_mut()
            .get_mut::<Transform>(ball)
            .expect("placed")
            .translation
            .x = i as f32 * 0.05;
        app.update();
    }
    let world = app.world();
    let trampler = *world.get::<GrassTrampler>(ball).expect("required");
    assert!(
        (trampler.radius - 0.4).abs() < 1e-5 && trampler.strength == 0.9,
        "{trampler:?}"
    );
    let map = world.resource::<TrampleMap>();
    let near = map.trample_at(Vec3::new(2.0, 0.0, 0.2));
    assert!(near.y > 0.05, "beside the path: {near}");
    let far = map.trample_at(Vec3::new(2.0, 0.0, 1.0));
    assert_eq!(far, Vec2::ZERO, "a ball's width away: {far}");
}

#[test]
fn a_turned_rapier_box_tramples_its_rectangle_up_to_its_edges_and_not_beyond() {
    let mut app = app_on_ground();
    let yaw = -0.7;
    app.world_mut().spawn((
        RigidBody::KinematicPositionBased,
        // Rapier's cuboid takes half extents: a box 2 m by 1.2 m across.
        Collider::cuboid(1.0, 0.5, 0.6),
        ColliderTrampler::default(),
        Transform::from_xyz(-2.0, 0.5, 1.5).with_rotation(Quat::from_rotation_y(yaw)),
    ));
    for _ in 0..10 {
        app.update();
    }
    let map = app.world().resource::<TrampleMap>();
    let (trampled, edge) =
        crate::bodies::check_box_print(map, Vec2::new(-2.0, 1.5), Vec2::new(1.0, 0.6), yaw, 0.25);
    eprintln!("rapier: a turned 2 × 1.2 m box tramples {trampled} cells, {edge} along its edges");
}

/// A body higher above the ground than its `max_height` leaves the grass as it was; come
/// down, it tramples where it lands, with no line from where it was in the air.
#[test]
fn a_rapier_body_above_its_max_height_tramples_nothing_until_it_comes_down() {
    let mut app = app_on_ground();
    let body = app
        .world_mut()
        .spawn((
            RigidBody::KinematicPositionBased,
            Collider::cuboid(0.5, 0.5, 0.5),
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
