//! Footprints of any shape: the cells a trampler's swept footprint covers, each with its
//! distance δ and direction e. A footprint is every ground point within ρ of its
//! **core**, swept from where the trampler was last tick to where it is: the model's
//! footprint is a disc, whose core is a point (so δ is the distance from the swept
//! centre line). A capsule's core is a segment, a box's a rectangle: the body's print
//! on the ground shrunk by ρ, so that a cell's value q · (1 − Smooth(δ/ρ)) is q across
//! the core and falls to nothing at the body's outline, and nothing beyond it is
//! trampled. The shape is turned by its yaw and not turned along the sweep: a tick is
//! short.

use glam::{DVec2, Vec2};

use super::cells::StampReport;
use super::{MAX_RADIUS, MAX_STAMP_CELLS, MAX_SWEEP};
use crate::error::ModelError;

/// The core of a footprint on the ground (X, Z), about the trampler's position. A shape
/// is turned by `yaw` radians about +Y as Bevy turns a body: its local X is the ground
/// direction (cos yaw, −sin yaw).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "bevy_reflect", derive(bevy_reflect::Reflect))]
#[cfg_attr(feature = "bevy_reflect", reflect(Debug, PartialEq))]
pub enum FootprintShape {
    /// A point: the footprint is a disc of radius ρ, the model's.
    #[default]
    Point,
    /// A segment from −`half_length` to +`half_length` along the local X: with ρ, a
    /// capsule lying on the ground.
    Segment {
        /// Half the segment's length.
        half_length: f32,
        /// Its turn about +Y, in radians.
        yaw: f32,
    },
    /// A rectangle of `half_size` (local X, local Z): with ρ, a box's print with
    /// corners rounded by ρ.
    Rect {
        /// Half its sides along its local X and Z.
        half_size: Vec2,
        /// Its turn about +Y, in radians.
        yaw: f32,
    },
}

impl FootprintShape {
    /// The footprint of a box of `half_size` (X, Z) turned by `yaw`, whose value falls
    /// to nothing at the box's outline over `falloff` (or over the box's half width, if
    /// that is smaller): its shape and its ρ.
    pub fn of_box(half_size: Vec2, yaw: f32, falloff: f32) -> (Self, f32) {
        let rho = falloff.min(half_size.x).min(half_size.y);
        let core = (half_size - Vec2::splat(rho)).max(Vec2::ZERO);
        (
            Self::Rect {
                half_size: core,
                yaw,
            },
            rho,
        )
    }

    /// The footprint of a capsule lying along its local X (`half_length` its segment's,
    /// `radius` its), turned by `yaw`: its shape and its ρ.
    pub fn of_capsule(half_length: f32, radius: f32, yaw: f32) -> (Self, f32) {
        (Self::Segment { half_length, yaw }, radius)
    }

    /// Checks the shape: its lengths finite, in [0, [`MAX_RADIUS`]], and its yaw finite.
    pub fn check(&self) -> Result<(), ModelError> {
        let length = |name: &'static str, v: f32| {
            if (0.0..=MAX_RADIUS).contains(&v) {
                Ok(())
            } else {
                Err(ModelError::new(
                    name,
                    v,
                    format!("must be in [0, {MAX_RADIUS}]"),
                ))
            }
        };
        let yaw = |v: f32| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(ModelError::new("yaw", v, "must be finite"))
            }
        };
        match *self {
            Self::Point => Ok(()),
            Self::Segment {
                half_length,
                yaw: y,
            } => {
                length("half_length", half_length)?;
                yaw(y)
            }
            Self::Rect { half_size, yaw: y } => {
                length("half_size.x", half_size.x)?;
                length("half_size.y", half_size.y)?;
                yaw(y)
            }
        }
    }

    /// The core's corners about the trampler (one, two or four, the rest zero), turned,
    /// and how many there are.
    fn corners(&self) -> ([DVec2; 4], usize) {
        let turn = |yaw: f32, u: f64, v: f64| {
            let (s, c) = f64::from(yaw).sin_cos();
            DVec2::new(u * c + v * s, -u * s + v * c)
        };
        match *self {
            Self::Point => ([DVec2::ZERO; 4], 1),
            Self::Segment { half_length, yaw } => {
                let l = f64::from(half_length);
                (
                    [
                        turn(yaw, -l, 0.0),
                        turn(yaw, l, 0.0),
                        DVec2::ZERO,
                        DVec2::ZERO,
                    ],
                    2,
                )
            }
            Self::Rect { half_size, yaw } => {
                let (x, z) = (f64::from(half_size.x), f64::from(half_size.y));
                (
                    [
                        turn(yaw, -x, -z),
                        turn(yaw, x, -z),
                        turn(yaw, x, z),
                        turn(yaw, -x, z),
                    ],
                    4,
                )
            }
        }
    }
}

/// The most points a swept core's hull has: its four corners where it was and where it
/// is.
const MOST: usize = 8;

/// A convex polygon of at most [`MOST`] points, counter-clockwise, kept on the stack (a
/// stamp allocates nothing).
#[derive(Clone, Copy, Debug)]
struct Hull {
    points: [DVec2; 2 * MOST],
    len: usize,
}

impl Hull {
    fn as_slice(&self) -> &[DVec2] {
        &self.points[..self.len]
    }
}

/// The convex hull of `points` (at most [`MOST`]), counter-clockwise, without repeated
/// or collinear points (one point, or two for a segment).
fn hull(input: &[DVec2]) -> Hull {
    let mut points = [DVec2::ZERO; MOST];
    let n = input.len().min(MOST);
    points[..n].copy_from_slice(&input[..n]);
    let points = &mut points[..n];
    points.sort_unstable_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    let mut unique = 0;
    for i in 0..n {
        if unique == 0 || points[i] != points[unique - 1] {
            points[unique] = points[i];
            unique += 1;
        }
    }
    let points = &points[..unique];
    let mut out = Hull {
        points: [DVec2::ZERO; 2 * MOST],
        len: 0,
    };
    if points.len() < 3 {
        out.points[..points.len()].copy_from_slice(points);
        out.len = points.len();
        return out;
    }
    let cross = |o: DVec2, a: DVec2, b: DVec2| (a - o).perp_dot(b - o);
    for pass in 0..2 {
        let start = out.len;
        for j in 0..points.len() {
            let p = if pass == 0 {
                points[j]
            } else {
                points[points.len() - 1 - j]
            };
            while out.len >= start + 2
                && cross(out.points[out.len - 2], out.points[out.len - 1], p) <= 0.0
            {
                out.len -= 1;
            }
            out.points[out.len] = p;
            out.len += 1;
        }
        out.len -= 1;
    }
    if out.len < 2 {
        // All points on one line: its two ends.
        out.points[0] = points[0];
        out.points[1] = points[points.len() - 1];
        out.len = 2;
    }
    out
}

/// The point of segment [a, b] nearest `p`.
fn nearest_on(a: DVec2, b: DVec2, p: DVec2) -> DVec2 {
    let m = b - a;
    let l = m.length_squared();
    let s = if l > 0.0 {
        ((p - a).dot(m) / l).clamp(0.0, 1.0)
    } else {
        0.0
    };
    a + m * s
}

/// The point of the convex polygon `hull` (counter-clockwise) nearest `p`: `p` itself
/// inside it.
fn nearest_in(hull: &[DVec2], p: DVec2) -> DVec2 {
    match hull {
        [a] => *a,
        [a, b] => nearest_on(*a, *b, p),
        _ => {
            let edges = || (0..hull.len()).map(|i| (hull[i], hull[(i + 1) % hull.len()]));
            if edges().all(|(a, b)| (b - a).perp_dot(p - a) >= 0.0) {
                return p;
            }
            edges()
                .map(|(a, b)| nearest_on(a, b, p))
                .min_by(|x, y| x.distance_squared(p).total_cmp(&y.distance_squared(p)))
                .unwrap_or(p)
        }
    }
}

/// The cells a footprint of `shape` and `radius` swept from `from` to `to` (ground X, Z)
/// covers, with the share δ/ρ of each center's distance from the swept core and the unit
/// vector from the core's nearest point to the center (the motion's direction where that
/// is zero, +X where both are). Work is bounded by [`MAX_STAMP_CELLS`]: a sweep past it
/// stamps only the footprint where it ends, and a footprint past it nothing. A point's
/// footprint is the model's disc, computed as its formula says.
pub(super) fn footprint(
    cell_size: f32,
    (from, to): (Vec2, Vec2),
    shape: FootprintShape,
    radius: f32,
    mut visit: impl FnMut((i32, i32), f64, Vec2),
) -> StampReport {
    let mut report = StampReport::default();
    let (mut a, b) = (from.as_dvec2(), to.as_dvec2());
    if !(a.is_finite() && b.is_finite() && radius > 0.0 && radius <= MAX_RADIUS)
        || shape.check().is_err()
    {
        return report;
    }
    if a.distance(b) > f64::from(MAX_SWEEP) {
        a = b;
        report.teleported = true;
    }
    let h = f64::from(cell_size);
    let rho = f64::from(radius);
    let (corners, count) = shape.corners();
    let corners = &corners[..count];
    // The footprint's box of cells, from `a` to `b`.
    let cells_of = |a: DVec2| {
        let (mut lo, mut hi) = (a.min(b), a.max(b));
        for c in corners {
            lo = lo.min(a.min(b) + *c);
            hi = hi.max(a.max(b) + *c);
        }
        let (lo, hi) = (lo - rho, hi + rho);
        let (i0, i1) = ((lo.x / h - 0.5).ceil(), (hi.x / h - 0.5).floor());
        let (k0, k1) = ((lo.y / h - 0.5).ceil(), (hi.y / h - 0.5).floor());
        let count = (i1 - i0 + 1.0).max(0.0) * (k1 - k0 + 1.0).max(0.0);
        ([i0, i1, k0, k1], count)
    };
    let (mut bounds, mut count) = cells_of(a);
    if count > MAX_STAMP_CELLS as f64 {
        report.over_budget = count.min(usize::MAX as f64) as usize;
        (a, (bounds, count)) = (b, cells_of(b));
        if count > MAX_STAMP_CELLS as f64 {
            report.refused = true;
            return report;
        }
    }
    let motion = b - a;
    let [i0, i1, k0, k1] = bounds;
    if !(i0.abs() < 2e9 && i1.abs() < 2e9 && k0.abs() < 2e9 && k1.abs() < 2e9) {
        return report;
    }
    let length_squared = motion.length_squared();
    // The swept core: the hull of the core where it was and where it is.
    let swept = match shape {
        FootprintShape::Point => None,
        _ => {
            let mut ends = [DVec2::ZERO; MOST];
            for (i, c) in corners.iter().enumerate() {
                ends[2 * i] = a + *c;
                ends[2 * i + 1] = b + *c;
            }
            Some(hull(&ends[..2 * corners.len()]))
        }
    };
    for i in i0 as i32..=i1 as i32 {
        for k in k0 as i32..=k1 as i32 {
            report.cells += 1;
            let center = DVec2::new((f64::from(i) + 0.5) * h, (f64::from(k) + 0.5) * h);
            let nearest = match &swept {
                None => nearest_on(a, b, center),
                Some(hull) => nearest_in(hull.as_slice(), center),
            };
            let offset = center - nearest;
            let delta = offset.length();
            if delta >= rho {
                continue;
            }
            let direction = if delta > 0.0 {
                offset / delta
            } else if length_squared > 0.0 {
                motion / length_squared.sqrt()
            } else {
                DVec2::X
            };
            visit((i, k), delta / rho, direction.as_vec2());
        }
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hull_is_counter_clockwise_and_drops_inner_and_collinear_points() {
        let square = [
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 2.0),
            (0.0, 2.0),
            (1.0, 1.0),
            (1.0, 0.0),
        ]
        .map(|(x, y)| DVec2::new(x, y));
        let h = hull(&square);
        let h = h.as_slice();
        assert_eq!(h.len(), 4, "{h:?}");
        for i in 0..4 {
            let (a, b, c) = (h[i], h[(i + 1) % 4], h[(i + 2) % 4]);
            assert!((b - a).perp_dot(c - b) > 0.0, "turns left: {h:?}");
        }
        let line = hull(&[DVec2::ZERO, DVec2::X, DVec2::new(3.0, 0.0)]);
        assert_eq!(line.as_slice(), &[DVec2::ZERO, DVec2::new(3.0, 0.0)]);
    }

    #[test]
    fn the_nearest_point_of_a_polygon_is_the_point_inside_and_on_an_edge_outside() {
        let h =
            hull(&[(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (0.0, 1.0)].map(|(x, y)| DVec2::new(x, y)));
        let h = h.as_slice();
        let inside = DVec2::new(1.5, 0.5);
        assert_eq!(nearest_in(h, inside), inside);
        assert_eq!(nearest_in(h, DVec2::new(1.0, 3.0)), DVec2::new(1.0, 1.0));
        assert_eq!(nearest_in(h, DVec2::new(4.0, -1.0)), DVec2::new(2.0, 0.0));
    }

    #[test]
    fn a_turned_box_s_corners_turn_as_bevy_turns_a_body() {
        // A quarter turn about +Y takes local +X to world −Z.
        let c = FootprintShape::Rect {
            half_size: Vec2::new(2.0, 1.0),
            yaw: std::f32::consts::FRAC_PI_2,
        }
        .corners()
        .0;
        let far = c.iter().map(|p| p.y).fold(f64::MAX, f64::min);
        assert!((far + 2.0).abs() < 1e-6, "{c:?}");
        assert!(c.iter().all(|p| p.x.abs() <= 1.0 + 1e-6), "{c:?}");
    }

    #[test]
    fn bad_shapes_are_refused_by_name() {
        let e = FootprintShape::Rect {
            half_size: Vec2::new(f32::NAN, 1.0),
            yaw: 0.0,
        }
        .check()
        .unwrap_err();
        assert!(e.to_string().contains("half_size.x"), "{e}");
        let e = FootprintShape::Segment {
            half_length: 1.0,
            yaw: f32::INFINITY,
        }
        .check()
        .unwrap_err();
        assert!(e.to_string().contains("yaw"), "{e}");
        assert!(
            FootprintShape::Segment {
                half_length: 65.0,
                yaw: 0.0
            }
            .check()
            .is_err()
        );
    }

    /// A turned box standing still: each cell's depth is the model's rule with δ the
    /// distance, in the box's own frame, from the box shrunk by ρ (computed here
    /// independently, axis-aligned); q across the core, falling to 0 at the outline, and
    /// no cell beyond the outline stamped. A point is the model's disc, bit for bit.
    #[test]
    fn a_box_stamps_the_model_s_rule_inside_its_outline_and_nothing_beyond() {
        use super::super::{TrampleCells, TrampleParams};
        use crate::wind::smooth;
        let (half, yaw, q) = (Vec2::new(1.0, 0.5), 0.5_f32, 0.9_f32);
        let (shape, rho) = FootprintShape::of_box(half, yaw, 0.3);
        assert_eq!(rho, 0.3);
        let at = Vec2::new(2.1, -0.7);
        let mut map = TrampleCells::new(TrampleParams::default()).expect("defaults");
        map.stamp_shape((at, at), shape, rho, q, 1.0);
        let h = 0.25_f64;
        let (s, c) = f64::from(yaw).sin_cos();
        let (mut inside, mut edge) = (0, 0);
        for i in -20..30 {
            for k in -20..20 {
                let center = DVec2::new((f64::from(i) + 0.5) * h, (f64::from(k) + 0.5) * h);
                let d = center - at.as_dvec2();
                // Into the box's frame: undo the turn (local X is (cos, −sin)).
                let local = DVec2::new(d.x * c - d.y * s, d.x * s + d.y * c);
                let core = (half.as_dvec2() - 0.3_f32 as f64).max(DVec2::ZERO);
                let out = (local.abs() - core).max(DVec2::ZERO);
                let delta = out.length() / f64::from(rho);
                let depth = map.cell(i, k).map_or(0.0, |cell| cell.depth);
                if delta >= 1.0 {
                    assert_eq!(depth, 0.0, "cell ({i}, {k}) beyond the outline");
                    continue;
                }
                let want = f64::from(q) * (1.0 - smooth(delta));
                assert!(
                    (depth - want).abs() < 1e-9,
                    "({i}, {k}): {depth} against {want}"
                );
                inside += 1;
                edge += usize::from(delta > 0.5);
                let beyond = local.abs().cmpgt(half.as_dvec2() + 1e-9);
                assert!(!beyond.any(), "a stamped cell outside the box: {local}");
            }
        }
        assert!(
            inside > 20 && edge > 5,
            "{inside} cells stamped, {edge} near the edge"
        );
        // A point's footprint is the disc's, cell for cell.
        let (mut disc, mut point) = (
            TrampleCells::new(TrampleParams::default()).expect("defaults"),
            TrampleCells::new(TrampleParams::default()).expect("defaults"),
        );
        disc.stamp(Vec2::ZERO, Vec2::new(1.3, 0.4), 0.6, 1.0, 0.5);
        point.stamp_shape(
            (Vec2::ZERO, Vec2::new(1.3, 0.4)),
            FootprintShape::Point,
            0.6,
            1.0,
            0.5,
        );
        assert_eq!(disc.cells(), point.cells());
    }
}
