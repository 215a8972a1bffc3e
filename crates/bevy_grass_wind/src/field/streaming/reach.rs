//! How far the cameras' lights throw shadows, and which chunks a camera's view, widened
//! for them, meets: a chunk that no camera's does is not posed (the shadow maps draw the
//! cameras' blades alone, so none of its blades would be drawn anywhere).

use bevy::camera::primitives::{Aabb, Frustum};
use bevy::ecs::system::SystemParam;
use bevy::math::Vec3A;
use bevy::prelude::*;

/// How far, in a blade's heights, a shadow a point or spot light casts into a camera's
/// view may fall from the blade that casts it: blades that far out of the view are kept
/// for the camera's shadow maps.
pub const POINT_SHADOW_REACH: f32 = 2.0;

/// The most [`shadow_reach`] gives: a light this low (under about 7° above the horizon)
/// throws shadows longer than the cull keeps blades for.
pub const MAX_SHADOW_REACH: f32 = 8.0;

/// How far, in a blade's heights, a directional light shining along `direction` throws a
/// blade's shadow on level ground (its run over its fall), with a quarter more for
/// sloped ground, at most [`MAX_SHADOW_REACH`].
pub fn shadow_reach(direction: Vec3) -> f32 {
    let run = direction.xz().length();
    let fall = direction.y.abs();
    if !(run.is_finite() && fall.is_finite()) {
        return MAX_SHADOW_REACH;
    }
    if run <= 0.0 {
        return 0.0;
    }
    (1.25 * run / fall).min(MAX_SHADOW_REACH)
}

/// The active cameras' frusta, and the lights that throw shadows into them.
#[derive(SystemParam)]
pub(crate) struct CameraReach<'w, 's> {
    cameras: Query<'w, 's, (&'static Camera, &'static Frustum), With<Camera3d>>,
    suns: Query<'w, 's, (&'static DirectionalLight, &'static GlobalTransform)>,
    points: Query<'w, 's, &'static PointLight>,
    spots: Query<'w, 's, &'static SpotLight>,
}

impl CameraReach<'_, '_> {
    /// How far, in a blade's heights, the lights with shadows throw them: the most of
    /// [`shadow_reach`] over the suns, [`POINT_SHADOW_REACH`] for a point or spot light.
    pub(crate) fn reach(&self) -> f32 {
        let suns = self
            .suns
            .iter()
            .filter(|(sun, _)| sun.shadow_maps_enabled)
            .map(|(_, t)| shadow_reach(t.forward().as_vec3()));
        let lamps = self.points.iter().any(|p| p.shadow_maps_enabled)
            || self.spots.iter().any(|s| s.shadow_maps_enabled);
        suns.chain(lamps.then_some(POINT_SHADOW_REACH))
            .fold(0.0, f32::max)
    }

    /// Whether some active camera's frustum meets `aabb` (in the frame of `transform`)
    /// widened across the ground by `reach` of its height: as Bevy's visibility tests a
    /// mesh's box, the far plane left out.
    pub(crate) fn sees(&self, aabb: &Aabb, transform: &GlobalTransform, reach: f32) -> bool {
        let across = reach * 2.0 * aabb.half_extents.y;
        let widened = Aabb {
            center: aabb.center,
            half_extents: aabb.half_extents + Vec3A::new(across, 0.0, across),
        };
        let world = transform.affine();
        self.cameras
            .iter()
            .filter(|(camera, _)| camera.is_active)
            .any(|(_, frustum)| frustum.intersects_obb(&widened, &world, true, false))
    }
}
