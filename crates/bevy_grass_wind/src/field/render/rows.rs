//! The cameras the field cull keeps blades for, as the rows of its views: each camera's
//! frustum, its position and how far its lights throw shadows; which camera each shadow
//! map draws the blades of; and the order a camera's chunks are given their room in.

use bevy::camera::primitives::Frustum;
use bevy::prelude::*;
use bevy::render::camera::ExtractedCamera;
use bevy::render::sync_world::MainEntity;
use bevy::render::view::ExtractedView;

use crate::field::drawn::MAX_FIELD_VIEWS;
use crate::field::layout::FieldLayout;
use crate::field::reach::{POINT_SHADOW_REACH, shadow_reach};

/// The shadows a camera's lights throw, as the cull widens a caster's bound for them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Throw {
    /// No light throws a shadow into the view.
    None,
    /// One sun, shining along the unit direction: a blade's shadow runs from its root
    /// along it, at most this many of the blade's heights (its run over its fall and a
    /// quarter more, held to [`MAX_SHADOW_REACH`](crate::field::reach::MAX_SHADOW_REACH) across the ground).
    Along(Vec3, f32),
    /// Other lights, or several: as far as this many heights every way.
    Around(f32),
}

impl Throw {
    /// The throw of one more light: a sun along `direction`, else a point or spot light.
    fn and(self, sun: Option<Vec3>) -> Self {
        let around = |t: Throw| match t {
            Throw::None => 0.0,
            Throw::Along(d, _) => shadow_reach(d),
            Throw::Around(r) => r,
        };
        match (self, sun) {
            (Throw::None, Some(d)) => {
                let run = d.xz().length();
                let reach = shadow_reach(d);
                if !(run.is_finite() && d.is_normalized()) {
                    return Throw::Around(reach);
                }
                // The run across the ground is `reach` heights: the path along the light
                // is that over the light's share across it.
                Throw::Along(d, if run > 0.0 { reach / run } else { 0.0 })
            }
            (Throw::Along(a, k), Some(d)) if a == d => Throw::Along(a, k),
            (t, Some(d)) => Throw::Around(around(t).max(shadow_reach(d))),
            (t, None) => Throw::Around(around(t).max(POINT_SHADOW_REACH)),
        }
    }
}

/// A camera's row for the shader: its frustum's half-spaces (the far one left out, as
/// Bevy's visibility leaves it out), its position and how far shadows may fall every way
/// (`w`), and the sun's direction and how far along it (`w`, 0 for none: then the
/// shadows fall every way).
fn view_row(frustum: &Frustum, eye: Vec3, throw: Throw) -> [Vec4; 8] {
    let mut row = [Vec4::ZERO; 8];
    for (i, half) in frustum.half_spaces.iter().enumerate() {
        row[i] = half.normal_d();
    }
    row[5] = Vec4::new(0.0, 0.0, 0.0, f32::MAX);
    let (around, along) = match throw {
        Throw::None => (0.0, Vec4::ZERO),
        Throw::Along(d, k) => (0.0, d.extend(k)),
        Throw::Around(r) => (r, Vec4::ZERO),
    };
    row[6] = eye.extend(around);
    row[7] = along;
    row
}

/// The center of chunk number `chunk` of `layout`, at the height of the field's center,
/// in the world.
pub(super) fn chunk_center(layout: &FieldLayout, chunk: u32) -> Vec3 {
    let spec = &layout.spec;
    let columns = spec.grid().0.max(1);
    let cell = Vec2::new((chunk % columns) as f32, (chunk / columns) as f32);
    let middle = -spec.half_size + (cell + 0.5) * spec.chunk_size;
    layout.to_world(Vec3::new(middle.x, 0.0, middle.y))
}

/// The bit of a chunk's place in a view's order that rejects it for the view.
pub(super) const REJECTED: u32 = 1 << 31;

/// Whether the world box `(center, half)` (half its extents) is outside the view of
/// `row` for every blade it may hold, as the cull tests a blade: each blade's sphere
/// about its root (in the box) of at most `radius`, and where `casts` (the tallest
/// blade's height), that sphere widened for its shadow by the row's throw every way and
/// swept along its sun. A box meeting some half-space only within rounding is kept.
pub(super) fn box_outside(
    row: &[Vec4; 8],
    (center, half): (Vec3, Vec3),
    radius: f32,
    casts: Option<f32>,
) -> bool {
    let (around, light) = (row[6].w, row[7]);
    row[..6].iter().any(|plane| {
        let n = plane.truncate();
        let mut reach = n.abs().dot(half) + radius;
        if let Some(height) = casts {
            reach += around * height + light.w * height * n.dot(light.truncate()).max(0.0);
        }
        let inside = n.dot(center) + plane.w + reach;
        inside + 1e-3 * (1.0 + reach + center.abs().max_element()) <= 0.0
    })
}

/// For each of `eyes`, the places of `centers` nearest first (ties in order): the order
/// the cull gives chunks their room in.
pub(super) fn nearest_first(centers: &[Vec3], eyes: &[Vec3]) -> Vec<u32> {
    let mut order = Vec::with_capacity(centers.len() * eyes.len());
    for eye in eyes {
        let mut ranked: Vec<(f32, u32)> = centers
            .iter()
            .enumerate()
            .map(|(i, c)| (c.distance_squared(*eye), i as u32))
            .collect();
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        order.extend(ranked.into_iter().map(|(_, i)| i));
    }
    order
}

/// A view as the cull reads it: its entity, its view, its camera (none for a shadow
/// map) and its frustum.
pub(super) type ViewItem<'a> = (
    Entity,
    &'a ExtractedView,
    Option<&'a ExtractedCamera>,
    Option<&'a Frustum>,
);

/// The cull's rows this frame: each camera's (its view entity and its row for the
/// shader), each camera's main-world entity in the same order, and the row each shadow
/// map draws.
pub(super) struct CameraRows {
    pub rows: Vec<(Entity, [Vec4; 8])>,
    pub cameras: Vec<MainEntity>,
    pub shadows: Vec<(Entity, u32)>,
}

/// The cameras among `views` (at most `room` of them and [`MAX_FIELD_VIEWS`], by
/// entity), each with the views that draw its blades: its own, and its shadow maps (a
/// directional light's cascades name their camera; a point or spot light's shadow maps,
/// which serve every camera, draw the first camera's blades); none without a camera.
pub(super) fn camera_rows<'a>(
    views: impl Iterator<Item = ViewItem<'a>>,
    room: u32,
) -> Option<CameraRows> {
    let mut cameras: Vec<(Entity, MainEntity, Vec3, &Frustum)> = Vec::new();
    let mut shadows: Vec<(Entity, Option<MainEntity>, Vec3)> = Vec::new();
    for (entity, view, camera, frustum) in views {
        let Some(frustum) = frustum else {
            continue;
        };
        if camera.is_some() {
            cameras.push((
                entity,
                view.retained_view_entity.main_entity,
                view.world_from_view.translation(),
                frustum,
            ));
        } else {
            let aux = view.retained_view_entity.auxiliary_entity;
            let of = (aux != MainEntity::from(Entity::PLACEHOLDER)).then_some(aux);
            shadows.push((entity, of, view.world_from_view.forward().as_vec3()));
        }
    }
    cameras.sort_by_key(|(entity, ..)| *entity);
    cameras.truncate(room.min(MAX_FIELD_VIEWS) as usize);
    if cameras.is_empty() {
        return None;
    }
    let mut reach = vec![Throw::None; cameras.len()];
    let mut shadow_rows = Vec::with_capacity(shadows.len());
    for (entity, of, direction) in shadows {
        let row = match of {
            Some(camera) => cameras.iter().position(|(_, main, ..)| *main == camera),
            None => Some(0),
        };
        let Some(row) = row else {
            continue;
        };
        reach[row] = reach[row].and(of.map(|_| direction));
        shadow_rows.push((entity, row as u32));
    }
    Some(CameraRows {
        rows: cameras
            .iter()
            .zip(&reach)
            .map(|((entity, _, eye, frustum), reach)| (*entity, view_row(frustum, *eye, *reach)))
            .collect(),
        cameras: cameras.iter().map(|(_, main, ..)| *main).collect(),
        shadows: shadow_rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::reach::MAX_SHADOW_REACH;

    #[test]
    fn a_sun_throws_a_shadow_its_run_over_its_fall_and_a_quarter_more() {
        // 45°: a blade's own height, and a quarter more.
        assert!((shadow_reach(Vec3::new(1.0, -1.0, 0.0)) - 1.25).abs() < 1e-6);
        // Straight down: no reach; along the ground or not a number: the most.
        assert_eq!(shadow_reach(Vec3::NEG_Y), 0.0);
        assert_eq!(shadow_reach(Vec3::X), MAX_SHADOW_REACH);
        assert_eq!(
            shadow_reach(Vec3::new(f32::NAN, -1.0, 0.0)),
            MAX_SHADOW_REACH
        );
        // A low sun is held at the most.
        assert_eq!(shadow_reach(Vec3::new(20.0, -1.0, 0.0)), MAX_SHADOW_REACH);
    }

    /// A row looking down -Z from the origin: its side planes at 45°, no far plane.
    fn row_down_z(throw: Throw) -> [Vec4; 8] {
        let s = std::f32::consts::FRAC_1_SQRT_2;
        let mut row = [Vec4::ZERO; 8];
        row[0] = Vec4::new(s, 0.0, -s, 0.0);
        row[1] = Vec4::new(-s, 0.0, -s, 0.0);
        row[2] = Vec4::new(0.0, s, -s, 0.0);
        row[3] = Vec4::new(0.0, -s, -s, 0.0);
        // Near plane at 0.1.
        row[4] = Vec4::new(0.0, 0.0, -1.0, -0.1);
        row[5] = Vec4::new(0.0, 0.0, 0.0, f32::MAX);
        let (around, along) = match throw {
            Throw::None => (0.0, Vec4::ZERO),
            Throw::Along(d, k) => (0.0, d.extend(k)),
            Throw::Around(r) => (r, Vec4::ZERO),
        };
        row[6] = Vec3::ZERO.extend(around);
        row[7] = along;
        row
    }

    #[test]
    fn a_box_is_rejected_only_where_no_blade_it_holds_could_be_kept() {
        let row = row_down_z(Throw::None);
        let half = Vec3::new(1.0, 0.5, 1.0);
        // In front: kept. Behind the eye: rejected.
        assert!(!box_outside(
            &row,
            (Vec3::new(0.0, 0.0, -10.0), half),
            0.5,
            None
        ));
        assert!(box_outside(
            &row,
            (Vec3::new(0.0, 0.0, 10.0), half),
            0.5,
            None
        ));
        // Beside the view, 10 m out to the right at 5 m ahead: the right plane's
        // distance is (10 - 5)·s ≈ 3.54 past it.
        let beside = Vec3::new(10.0, 0.0, -5.0);
        assert!(box_outside(&row, (beside, half), 0.5, None));
        // A sphere of 3 more reaches into the view: kept.
        assert!(!box_outside(&row, (beside, half), 3.5, None));
        // A blade's point test, as the cull's: no sphere about a root of the box is in the
        // view where the box is rejected.
        for x in [-0.9f32, 0.0, 0.9] {
            for z in [-0.9f32, 0.0, 0.9] {
                let root = beside + Vec3::new(x, 0.0, z);
                let kept = row[..6]
                    .iter()
                    .all(|p| p.truncate().dot(root) + p.w + 0.5 > 0.0);
                assert!(!kept, "{root}");
            }
        }
        // Shadows thrown 3 heights every way, of blades 1 m tall: kept.
        let around = row_down_z(Throw::Around(3.0));
        assert!(!box_outside(&around, (beside, half), 0.5, Some(1.0)));
        assert!(box_outside(&around, (beside, half), 0.5, None));
        // A sun shining along -X sweeps the shadows from the right into the view: kept;
        // along +X, away from it: rejected.
        let into = row_down_z(Throw::Along(Vec3::NEG_X, 6.0));
        assert!(!box_outside(&into, (beside, half), 0.5, Some(1.0)));
        let away = row_down_z(Throw::Along(Vec3::X, 6.0));
        assert!(box_outside(&away, (beside, half), 0.5, Some(1.0)));
    }

    #[test]
    fn chunks_are_ranked_nearest_first_for_each_eye_ties_in_order() {
        let centers = [
            Vec3::new(4.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(-1.0, 0.0, 0.0),
            Vec3::new(9.0, 0.0, 0.0),
        ];
        let order = nearest_first(&centers, &[Vec3::ZERO, Vec3::new(10.0, 0.0, 0.0)]);
        assert_eq!(order, [1, 2, 0, 3, 3, 0, 1, 2]);
    }
}
