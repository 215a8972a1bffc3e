//! Tramplers from physics (feature `rapier`): a [`ColliderTrampler`] on a
//! `bevy_rapier3d` [`Collider`] makes its footprint trample in the collider's shape,
//! turned with the body ([`body_footprint`]): a ball's disc, a capsule's axis laid on
//! the ground, a box's rectangle (trampled up to its edges and not beyond them); any
//! other shape the disc as wide as its box across X and Z. It is swept from where it was
//! last tick like any [`GrassTrampler`]'s. The same as the `avian` feature's, for the
//! other engine.
//!
//! ```no_run
//! use bevy::prelude::*;
//! use bevy_grass_wind::prelude::*;
//! use bevy_grass_wind::rapier::ColliderTrampler;
//! use bevy_rapier3d::prelude::*;
//!
//! App::new()
//!     .add_plugins((
//!         DefaultPlugins,
//!         RapierPhysicsPlugin::<NoUserData>::default(),
//!         GrassWindPlugin::default(),
//!     ))
//!     .add_systems(Startup, |mut commands: Commands| {
//!         // A crate sliding over the meadow flattens a path as wide as itself.
//!         commands.spawn((
//!             RigidBody::Dynamic,
//!             Collider::cuboid(0.5, 0.5, 0.5),
//!             Velocity::linear(Vec3::new(3.0, 0.0, 0.0)),
//!             ColliderTrampler::default(),
//!             Transform::from_xyz(0.0, 0.5, 0.0),
//!         ));
//!     })
//!     .run();
//! ```

use bevy::prelude::*;
use bevy_rapier3d::prelude::{Collider, QueryFilter, ReadRapierContext};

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
/// ball, a capsule or a box as themselves, any other by the world box of its own box.
pub fn collider_shape(collider: &Collider, rotation: Quat) -> BodyShape {
    if let Some(ball) = collider.as_ball() {
        return BodyShape::Ball {
            radius: ball.radius(),
        };
    }
    if let Some(capsule) = collider.as_capsule() {
        let segment = capsule.segment();
        return BodyShape::Capsule {
            a: segment.a(),
            b: segment.b(),
            radius: capsule.radius(),
        };
    }
    if let Some(cuboid) = collider.as_cuboid() {
        return BodyShape::Cuboid {
            half_size: cuboid.half_extents(),
        };
    }
    let local = collider.raw.compute_local_aabb();
    let (lo, hi) = (
        Vec3::new(local.mins.x, local.mins.y, local.mins.z),
        Vec3::new(local.maxs.x, local.maxs.y, local.maxs.z),
    );
    let (mut min, mut max) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for corner in 0..8 {
        let p = Vec3::new(
            if corner & 1 == 0 { lo.x } else { hi.x },
            if corner & 2 == 0 { lo.y } else { hi.y },
            if corner & 4 == 0 { lo.z } else { hi.z },
        );
        let p = rotation * p;
        (min, max) = (min.min(p), max.max(p));
    }
    BodyShape::Bound {
        half_size: (max - min).xz() * 0.5,
        below: -min.y,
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

/// Takes the [`GrassTrampler`] off each collider trampler in the air (its lowest point
/// more than its `max_height` above the nearest other collider straight below it, or
/// none within that distance), and puts it back, sized, on each that has come down. A
/// height that is not finite, or under 0, counts as no limit. Without Rapier's physics
/// in the app (no context to cast a ray in), a body with a `max_height` does not
/// trample.
pub(crate) fn ground_collider_tramplers(
    mut commands: Commands,
    context: ReadRapierContext,
    tramplers: Query<(
        Entity,
        &ColliderTrampler,
        &Collider,
        &GlobalTransform,
        Has<GrassTrampler>,
    )>,
) {
    let context = context.single().ok();
    for (entity, settings, collider, at, tramples) in &tramplers {
        let footprint = footprint_of(settings, collider, at);
        let up = settings.max_height.is_some_and(|max_height| {
            let center = at.translation();
            let from = Vec3::new(center.x, center.y - footprint.below, center.z);
            // Without Rapier's context there is no ground to be near.
            let Some(context) = context.as_ref() else {
                return true;
            };
            max_height.is_finite()
                && max_height >= 0.0
                && from.is_finite()
                && context
                    .cast_ray(
                        from,
                        Vec3::NEG_Y,
                        max_height,
                        true,
                        QueryFilter::default().exclude_collider(entity),
                    )
                    .is_none()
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

/// Registers the component and adds the systems before the stamps of the tick.
pub(crate) fn build(app: &mut App, schedule: bevy::ecs::schedule::InternedScheduleLabel) {
    let systems = (ground_collider_tramplers, size_collider_tramplers)
        .chain()
        // Only where there is one: an app without them asks Rapier for nothing.
        .run_if(any_with_component::<ColliderTrampler>)
        .in_set(crate::GrassWindSystems::Winds)
        .before(crate::trample::stamp_tramplers);
    // With both engines, one after the other: they write the same components.
    #[cfg(feature = "avian")]
    let systems = systems.after(crate::avian::size_collider_tramplers);
    app.register_type::<ColliderTrampler>()
        .add_systems(schedule, systems);
}
