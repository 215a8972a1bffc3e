//! What a box's footprint must be, whichever physics engine gives the box: read from the
//! trample map's cells, every cell whose centre is inside the box's outline by more than
//! a hair is trampled, cells in the band along its edges are trampled too (the footprint
//! reaches its outline), and no cell whose centre is outside the outline is. The box's
//! frame is undone here with its own turn, not with the plugin's code.

use bevy::prelude::*;
use bevy_grass_wind::trample::TrampleMap;

/// Checks the map against a box of `half` (X, Z) at `center` (ground X, Z) turned by
/// `yaw` about +Y, standing still; returns the cells trampled, and those of them within
/// `band` of its outline.
pub(crate) fn check_box_print(
    map: &TrampleMap,
    center: Vec2,
    half: Vec2,
    yaw: f32,
    band: f32,
) -> (usize, usize) {
    let h = map.cells().params().cell_size;
    let (s, c) = yaw.sin_cos();
    let (mut trampled, mut edge, mut inside) = (0, 0, 0);
    let reach = (half.length() / h).ceil() as i32 + 3;
    let (ci, ck) = ((center.x / h).floor() as i32, (center.y / h).floor() as i32);
    for i in ci - reach..=ci + reach {
        for k in ck - reach..=ck + reach {
            let p = Vec2::new((i as f32 + 0.5) * h, (k as f32 + 0.5) * h) - center;
            // The box's local X is (cos, −sin) on the ground (X, Z).
            let local = Vec2::new(p.x * c - p.y * s, p.x * s + p.y * c).abs();
            let depth = map.cells().cell(i, k).map_or(0.0, |cell| cell.depth);
            let out = local.cmpgt(half + Vec2::splat(1e-4)).any();
            let deep = local.cmplt(half - Vec2::splat(0.02)).all();
            if out {
                assert_eq!(
                    depth, 0.0,
                    "cell ({i}, {k}) outside the box, at {local} of {half}"
                );
            } else if deep {
                inside += 1;
                assert!(
                    depth > 0.0,
                    "cell ({i}, {k}) inside the box, at {local}, untrampled"
                );
            }
            if depth > 0.0 {
                trampled += 1;
                if (half - local).min_element() < band {
                    edge += 1;
                }
            }
        }
    }
    assert!(inside > 10, "{inside} cells inside the box");
    assert!(edge > 4, "{edge} trampled cells along the box's edges");
    (trampled, edge)
}
