//! A camera's horizon: its fog, its sky and the ground past the fields, made when the
//! horizon is put on, following the camera, the ground in its field's far colour, and
//! gone with the horizon.

use super::*;
use bevy::pbr::{DistanceFog, FogFalloff};
use bevy_grass_wind::field::{FieldGroundExtension, FieldHorizon};

/// The entities named `name`.
fn named(app: &mut App, name: &str) -> Vec<Entity> {
    let world = app.world_mut();
    world
        .query::<(Entity, &Name)>()
        .iter(world)
        .filter(|(_, n)| n.as_str() == name)
        .map(|(e, _)| e)
        .collect()
}

#[test]
fn a_horizon_fogs_its_camera_and_keeps_a_sky_and_a_ground_around_it() {
    let mut app = app(1.0);
    let field = app.world_mut().spawn(small_field()).id();
    let camera = app
        .world_mut()
        .spawn((
            Camera3d::default(),
            Transform::from_xyz(3.0, 2.0, 5.0),
            FieldHorizon::of_field(field),
        ))
        .id();
    app.update();
    app.update();
    let horizon = FieldHorizon::default();
    let fog = app.world().get::<DistanceFog>(camera).expect("a fog");
    assert_eq!(fog.color, horizon.horizon);
    assert!(matches!(
        fog.falloff,
        FogFalloff::Linear { start, end } if start == horizon.fog_start && end == horizon.fog_end
    ));
    let (sky, ground) = (
        named(&mut app, "horizon sky"),
        named(&mut app, "horizon ground"),
    );
    assert_eq!((sky.len(), ground.len()), (1, 1), "one sky and one ground");
    // Around the camera, reaching the fog's end; the ground under it, 2 cm below 0.
    let at = |app: &App, e: Entity| *app.world().get::<Transform>(e).expect("placed");
    assert_eq!(at(&app, sky[0]).translation, Vec3::new(3.0, 2.0, 5.0));
    assert_eq!(at(&app, sky[0]).scale, Vec3::splat(700.0));
    assert_eq!(at(&app, ground[0]).translation, Vec3::new(3.0, -0.02, 5.0));
    // The ground past the field in the field's far colour.
    let far = {
        let world = app.world();
        let f = world.get::<GrassField>(field).expect("a field");
        let layout = world.get::<FieldLayout>(field).expect("built");
        FieldGroundExtension::for_field(f, layout.center)
            .settings
            .far_color
    };
    let material = app
        .world()
        .get::<MeshMaterial3d<StandardMaterial>>(ground[0])
        .expect("a material")
        .0
        .clone();
    let color = app
        .world()
        .resource::<Assets<StandardMaterial>>()
        .get(&material)
        .expect("made")
        .base_color
        .to_linear();
    assert_eq!([color.red, color.green, color.blue], [far.x, far.y, far.z]);
    // The camera moves: they follow.
    app.world_mut()
        .get_mut::<Transform>(camera)
        .expect("placed")
        .translation = Vec3::new(-10.0, 4.0, 1.0);
    for _ in 0..2 {
        app.update();
    }
    assert_eq!(at(&app, sky[0]).translation, Vec3::new(-10.0, 4.0, 1.0));
    assert_eq!(
        at(&app, ground[0]).translation,
        Vec3::new(-10.0, -0.02, 1.0)
    );
    // The sky: the horizon's colour at and below the horizon, the zenith's straight up.
    assert_eq!(horizon.sky_at(-0.5), horizon.horizon);
    assert_eq!(horizon.sky_at(0.0), horizon.horizon);
    assert_eq!(horizon.sky_at(1.0), horizon.zenith);
    // Taken away: the sky and the ground go (and with a renderer, the fog; this app has
    // none, and Bevy cannot take a fog off without one).
    app.world_mut().entity_mut(camera).remove::<FieldHorizon>();
    app.update();
    app.update();
    assert!(named(&mut app, "horizon sky").is_empty());
    assert!(named(&mut app, "horizon ground").is_empty());
}
