//! Tramplers from physics (feature `avian`): a [`ColliderTrampler`] on an `avian3d`
//! [`Collider`] makes its footprint trample in the collider's shape, turned with the
//! body ([`body_footprint`]): a ball's disc, a capsule's axis laid on the ground, a box's
//! rectangle (trampled up to its edges and not beyond them); any other shape the disc
//! as wide as its world box across X and Z. It is swept from where it was last tick like
//! any [`GrassTrampler`]'s.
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

use crate::trample::{BodyFootprint, BodyShape, GrassTrampler, TramplerShape, body_footprint};

/// Makes a collider trample: each tick its [`GrassTrampler`]'s radius and its
/// [`TramplerShape`] are set from its [`Collider`]'s shape at its `GlobalTransform`
/// ([`body_footprint`]), and its strength to `strength`. A footprint past 64 m is
/// refused as any such trampler is: it tramples nothing, said once.
///
/// With [`max_height`](Self::max_height), a body whose lowest point is higher than that
/// above the ground (the nearest other collider straight below it) does not trample: its
/// [`GrassTrampler`] is taken off while it is in the air and put back, sized, when it
/// comes down, so it stamps from where it lands, with no line from where it left.
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default, Debug)]
#[require(GrassTrampler, TramplerShape)]
pub struct ColliderTrampler {
    /// How deep it tramples, in (0, 1] (default 1).
    pub strength: f32,
    /// How high above the ground its lowest point may be and still trample, in world
    /// units; `None` (the default): at any height.
    pub max_height: Option<f32>,
    /// Over how much of a box's width, in from its outline, the trample falls to
    /// nothing (default 0.25 m; at most half the box's narrower side).
    pub falloff: f32,
}

impl Default for ColliderTrampler {
    fn default() -> Self {
        Self {
            strength: 1.0,
            max_height: None,
            falloff: 0.25,
        }
    }
}

/// The shape of `collider` turned by `rotation`, as [`body_footprint`] reads it: a
/// ball, a capsule or a box as themselves, any other by the world box of it turned.
pub fn collider_shape(collider: &Collider, rotation: Quat) -> BodyShape {
    let shape = collider.shape_scaled();
    if let Some(ball) = shape.as_ball() {
        return BodyShape::Ball {
            radius: ball.radius,
        };
    }
    if let Some(capsule) = shape.as_capsule() {
        return BodyShape::Capsule {
            a: capsule.segment.a,
            b: capsule.segment.b,
            radius: capsule.radius,
        };
    }
    if let Some(cuboid) = shape.as_cuboid() {
        return BodyShape::Cuboid {
            half_size: cuboid.half_extents,
        };
    }
    let aabb = collider.aabb(Vec3::ZERO, rotation);
    BodyShape::Bound {
        half_size: footprint_radius(&aabb).map_or(Vec2::ZERO, |_| (aabb.max - aabb.min).xz() * 0.5),
        below: -aabb.min.y,
    }
}

/// A collider trampler's footprint where it is.
fn footprint_of(
    settings: &ColliderTrampler,
    collider: &Collider,
    at: &GlobalTransform,
) -> BodyFootprint {
    let (_, rotation, _) = at.to_scale_rotation_translation();
    body_footprint(
        collider_shape(collider, rotation),
        rotation,
        settings.falloff,
    )
}

/// Whether a collider trampler with a [`max_height`](ColliderTrampler::max_height) is in
/// the air: its lowest point more than that above the nearest other collider straight
/// below it, or none within that distance. A height that is not finite, or under 0,
/// counts as no limit.
fn airborne(
    spatial: &SpatialQuery,
    entity: Entity,
    center: Vec3,
    below: f32,
    max_height: f32,
) -> bool {
    if !(max_height.is_finite() && max_height >= 0.0) {
        return false;
    }
    let from = Vec3::new(center.x, center.y - below, center.z);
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
        let footprint = footprint_of(settings, collider, at);
        let up = settings.max_height.is_some_and(|max_height| {
            airborne(
                &spatial,
                entity,
                at.translation(),
                footprint.below,
                max_height,
            )
        });
        if up && tramples {
            commands.entity(entity).remove::<GrassTrampler>();
        } else if !up && !tramples {
            commands
                .entity(entity)
                .insert(footprint.trampler(settings.strength));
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

/// Sizes and shapes each collider trampler's footprint from its collider.
pub(crate) fn size_collider_tramplers(
    mut tramplers: Query<(
        &ColliderTrampler,
        &Collider,
        &GlobalTransform,
        &mut GrassTrampler,
        &mut TramplerShape,
    )>,
) {
    for (settings, collider, at, mut trampler, mut shape) in &mut tramplers {
        footprint_of(settings, collider, at).apply(settings.strength, &mut trampler, &mut shape);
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
