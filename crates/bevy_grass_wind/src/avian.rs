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

use avian3d::prelude::{Collider, ColliderAabb, SimpleCollider};
use bevy::prelude::*;

use crate::trample::GrassTrampler;

/// Makes a collider trample: each tick its [`GrassTrampler`]'s radius is set to half the
/// larger side of its [`Collider`]'s world box across X and Z, at its `GlobalTransform`,
/// and its strength to `strength`. A collider wider than 128 m (a radius past
/// [`MAX_RADIUS`](grass_wind::trample::MAX_RADIUS)) is refused as any such trampler is:
/// it tramples nothing, said once. A collider whose box is empty or not finite keeps the
/// radius it had. To stop trampling (a body in the air, say), remove the component and
/// its [`GrassTrampler`]: put back, it stamps from where it lands, with no line from
/// where it left.
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default, Debug)]
#[require(GrassTrampler)]
pub struct ColliderTrampler {
    /// How deep it tramples, in (0, 1] (default 1).
    pub strength: f32,
}

impl Default for ColliderTrampler {
    fn default() -> Self {
        Self { strength: 1.0 }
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
        size_collider_tramplers
            .in_set(crate::GrassWindSystems::Winds)
            .before(crate::trample::stamp_tramplers),
    );
}
