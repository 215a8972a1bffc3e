//! Tramplers from physics (feature `avian`): a [`ColliderTrampler`] on an `avian3d`
//! [`Collider`] makes its footprint trample, the disc as wide as the collider's world
//! bounding box across X and Z (its shape where it stands, not the box physics widens by
//! its speed), swept from where it was last tick like any [`GrassTrampler`].
//!
//! ```no_run
//! use avian3d::prelude::*;
//! use bevy::prelude::*;
//! use bevy_grass_wind::avian::ColliderTrampler;
//! use bevy_grass_wind::prelude::*;
//!
//! App::new()
//!     .add_plugins((DefaultPlugins, PhysicsPlugins::default(), GrassWindPlugin::default()))
//!     .add_systems(Startup, |mut commands: Commands| {
//!         // A rolling boulder leaves a trail as wide as itself.
//!         commands.spawn((
//!             RigidBody::Dynamic,
//!             Collider::sphere(0.6),
//!             LinearVelocity(Vec3::new(3.0, 0.0, 0.0)),
//!             ColliderTrampler::default(),
//!             Transform::from_xyz(0.0, 0.6, 0.0),
//!         ));
//!     })
//!     .run();
//! ```

use avian3d::collider_tree::ColliderTrees;
use avian3d::prelude::{Collider, ColliderAabb, SimpleCollider, SpatialQuery, SpatialQueryFilter};
use bevy::prelude::*;

use crate::trample::GrassTrampler;

/// Makes a collider trample: each tick its [`GrassTrampler`]'s radius is set to half the
/// larger side of its [`Collider`]'s world box across X and Z, at its `GlobalTransform`,
/// and its strength to `strength`. A collider wider than 128 m (a radius past
/// [`MAX_RADIUS`](grass_wind::trample::MAX_RADIUS)) is refused as any such trampler is:
/// it tramples nothing, said once. A collider whose box is empty or not finite keeps the
/// radius it had.
///
/// With [`max_height`](Self::max_height), a body whose lowest point is higher than that
/// above the ground (the nearest other collider straight below it) does not trample: its
/// [`GrassTrampler`] is taken off while it is in the air and put back, sized, when it
/// comes down, so it stamps from where it lands, with no line from where it left.
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default, Debug)]
#[require(GrassTrampler)]
pub struct ColliderTrampler {
    /// How deep it tramples, in (0, 1] (default 1).
    pub strength: f32,
    /// How high above the ground its lowest point may be and still trample, in world
    /// units; `None` (the default): at any height.
    pub max_height: Option<f32>,
}

impl Default for ColliderTrampler {
    fn default() -> Self {
        Self {
            strength: 1.0,
            max_height: None,
        }
    }
}

/// Whether a collider trampler with a [`max_height`](ColliderTrampler::max_height) is in
/// the air: its lowest point (its world box's) more than that above the nearest other
/// collider straight below it, or none within that distance. A height that is not
/// finite, or under 0, counts as no limit.
fn airborne(
    spatial: &SpatialQuery,
    entity: Entity,
    aabb: &ColliderAabb,
    center: Vec3,
    max_height: f32,
) -> bool {
    if !(max_height.is_finite() && max_height >= 0.0 && aabb.min.y.is_finite()) {
        return false;
    }
    let from = Vec3::new(center.x, aabb.min.y, center.z);
    if !from.is_finite() {
        return false;
    }
    let filter = SpatialQueryFilter::from_excluded_entities([entity]);
    spatial
        .cast_ray(from, Dir3::NEG_Y, max_height, true, &filter)
        .is_none()
}

/// Takes the [`GrassTrampler`] off each collider trampler in the air (past its
/// `max_height`), and puts it back, sized, on each that has come down.
pub(crate) fn ground_collider_tramplers(
    mut commands: Commands,
    spatial: SpatialQuery,
    tramplers: Query<(
        Entity,
        &ColliderTrampler,
        &Collider,
        &GlobalTransform,
        Has<GrassTrampler>,
    )>,
) {
    for (entity, settings, collider, at, tramples) in &tramplers {
        let Some(max_height) = settings.max_height else {
            if !tramples {
                commands.entity(entity).insert(GrassTrampler {
                    strength: settings.strength,
                    ..default()
                });
            }
            continue;
        };
        let (_, rotation, translation) = at.to_scale_rotation_translation();
        let aabb = collider.aabb(translation, rotation);
        let up = airborne(&spatial, entity, &aabb, translation, max_height);
        if up && tramples {
            commands.entity(entity).remove::<GrassTrampler>();
        } else if !up && !tramples {
            let radius = footprint_radius(&aabb).unwrap_or(GrassTrampler::default().radius);
            commands.entity(entity).insert(GrassTrampler {
                radius,
                strength: settings.strength,
            });
        }
    }
}

/// The footprint radius of a collider's world box: half its larger side across X and
/// Z (a radius past [`MAX_RADIUS`](grass_wind::trample::MAX_RADIUS) is the trampler's
/// to refuse); `None` for a box that is empty or not finite.
pub fn footprint_radius(aabb: &ColliderAabb) -> Option<f32> {
    let size = aabb.max - aabb.min;
    let radius = 0.5 * size.x.max(size.z);
    (radius.is_finite() && radius > 0.0).then_some(radius)
}

/// Sizes each collider trampler's footprint from its collider's box.
pub(crate) fn size_collider_tramplers(
    mut tramplers: Query<(
        &ColliderTrampler,
        &Collider,
        &GlobalTransform,
        &mut GrassTrampler,
    )>,
) {
    for (settings, collider, at, mut trampler) in &mut tramplers {
        let (_, rotation, translation) = at.to_scale_rotation_translation();
        let aabb = collider.aabb(translation, rotation);
        let radius = footprint_radius(&aabb).unwrap_or(trampler.radius);
        let wanted = GrassTrampler {
            radius,
            strength: settings.strength,
        };
        if *trampler != wanted {
            *trampler = wanted;
        }
    }
}

/// Registers the component and adds the system before the stamps of the tick.
pub(crate) fn build(app: &mut App, schedule: bevy::ecs::schedule::InternedScheduleLabel) {
    app.register_type::<ColliderTrampler>().add_systems(
        schedule,
        (
            // Only with avian's spatial queries (its physics plugins) in the app.
            ground_collider_tramplers.run_if(resource_exists::<ColliderTrees>),
            size_collider_tramplers,
        )
            .chain()
            .in_set(crate::GrassWindSystems::Winds)
            .before(crate::trample::stamp_tramplers),
    );
}
