//! [`PoseLanes`]: up to [`LANES`] blades of one curve and N posed together in the world.

use glam::{Vec2, Vec3};

use super::fast_blade::FastBlade;
use super::kernel::{BLOCK, LANES, segment_step};
use super::simd::{Simd, dispatch, simd};

/// One segment of every lane of a [`PoseLanes`]: its end joint (world space) and its
/// step `(sin α, cos α)`, lane by lane.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SegmentLanes {
    /// The end joints' x, y and z.
    pub end: [[f32; LANES]; 3],
    /// sin α.
    pub sin: [f32; LANES],
    /// cos α.
    pub cos: [f32; LANES],
}

impl SegmentLanes {
    /// Lane `lane`'s end joint.
    #[inline(always)]
    pub fn end(&self, lane: usize) -> Vec3 {
        Vec3::new(self.end[0][lane], self.end[1][lane], self.end[2][lane])
    }

    /// Lane `lane`'s step `(sin α, cos α)`.
    #[inline(always)]
    pub fn step(&self, lane: usize) -> Vec2 {
        Vec2::new(self.sin[lane], self.cos[lane])
    }
}

/// One lane's inputs.
#[derive(Debug, Clone, Copy, Default)]
struct LaneBlade {
    root: Vec3,
    up: Vec3,
    x_axis: Vec3,
    wind: Vec3,
    length: f32,
    stiffness: f32,
}

/// Up to [`LANES`] blades of the same curve and N, gathered to be posed together in the
/// world: each lane is a blade's root, axes, wind and constants, as
/// [`FastBlade::world_pose_with`] takes them for one.
///
/// ```
/// use glam::{Quat, Vec3};
/// use grass_wind::batch::{FastBlade, PoseLanes};
/// use grass_wind::{BendPlane, BladeShape};
///
/// let short = FastBlade::new(&BladeShape::new(0.5, 4)?);
/// let tall = FastBlade::new(&BladeShape::new(2.0, 4)?);
/// let (up, x_axis) = BendPlane::axes(Quat::IDENTITY);
/// let mut lanes = PoseLanes::new();
/// lanes.push(&short, Vec3::ZERO, up, x_axis, Vec3::X * 0.5);
/// lanes.push(&tall, Vec3::new(3.0, 0.0, 0.0), up, x_axis, Vec3::Z * 0.5);
/// let mut tips = [Vec3::ZERO; 2];
/// lanes.pose(short.coefficients(), |first, block| {
///     assert_eq!((first, block.len()), (0, 4));
///     tips = [block[3].end(0), block[3].end(1)];
/// });
/// assert!(tips[0].x > 0.0 && tips[1].z > 0.0);
/// # Ok::<(), grass_wind::ModelError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct PoseLanes {
    count: usize,
    /// Each lane's inputs, a record a lane: `push` writes them whole and the kernel
    /// reads them a number at a time into its registers (a wide load of narrow
    /// stores just made would wait for them).
    blades: [LaneBlade; LANES],
    /// Where [`pose`](Self::pose) writes a block, kept so it is not cleared each time.
    block: [SegmentLanes; BLOCK],
}

impl PoseLanes {
    /// No lanes yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// The lanes filled.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether no lane is filled.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Whether every lane is filled.
    pub fn is_full(&self) -> bool {
        self.count == LANES
    }

    /// Empties every lane (lanes past [`len`](Self::len) keep old values, which
    /// [`pose`](Self::pose) computes but nobody reads).
    pub fn clear(&mut self) {
        self.count = 0;
    }

    /// Adds a blade at `root` with unit axes `up` and `x_axis` (see [`BendPlane::axes`](crate::pose::BendPlane::axes))
    /// under the wind vector `wind`, and returns its lane; `None` when every lane is
    /// filled. The blade must have the curve and N of the coefficients
    /// [`pose`](Self::pose) is given.
    pub fn push(
        &mut self,
        blade: &FastBlade,
        root: Vec3,
        up: Vec3,
        x_axis: Vec3,
        wind: Vec3,
    ) -> Option<usize> {
        let lane = self.count;
        if lane == LANES {
            return None;
        }
        // Field by field: a record built on the stack and copied whole would be read
        // back wider than it was written.
        let l = &mut self.blades[lane];
        l.root = root;
        l.up = up;
        l.x_axis = x_axis;
        l.wind = wind;
        l.length = blade.length();
        l.stiffness = blade.stiffness();
        self.count += 1;
        Some(lane)
    }

    /// Poses every lane: `emit(first, block)` for each block of up to [`BLOCK`]
    /// segments, `block[k]` being segment `first + k` (0 at the root) of every lane
    /// (lanes past [`len`](Self::len) hold nothing of use).
    ///
    /// `coefficients` are [`influence_coefficients`](super::influence_coefficients) of the lanes' curve and N. A lane
    /// gets the same bits as [`FastBlade::world_pose_with`] gives its blade alone.
    #[inline]
    pub fn pose(&mut self, coefficients: &[f32], emit: impl FnMut(usize, &[SegmentLanes])) {
        self.pose_with_simd(simd(), coefficients, emit);
    }

    /// [`pose`](Self::pose) with a chosen instruction set, for comparing them; one this
    /// CPU lacks falls back to `Simd::Baseline`. Not API: for tests and benches.
    #[doc(hidden)]
    pub fn pose_with_simd(
        &mut self,
        simd: Simd,
        coefficients: &[f32],
        mut emit: impl FnMut(usize, &[SegmentLanes]),
    ) {
        let simd = if simd.is_available() {
            simd
        } else {
            Simd::Baseline
        };
        dispatch!(simd, self.pose_kernel(coefficients, &mut emit));
    }

    // Index loops over the lanes: the form the compiler turns into SIMD registers.
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn pose_kernel(&mut self, coefficients: &[f32], emit: &mut impl FnMut(usize, &[SegmentLanes])) {
        let lanes = &self.blades;
        let gather =
            |f: fn(&LaneBlade) -> f32| -> [f32; LANES] { core::array::from_fn(|b| f(&lanes[b])) };
        let (ux, uy, uz) = (gather(|l| l.up.x), gather(|l| l.up.y), gather(|l| l.up.z));
        let (wx, wy, wz) = (
            gather(|l| l.wind.x),
            gather(|l| l.wind.y),
            gather(|l| l.wind.z),
        );
        let (xx, xy, xz) = (
            gather(|l| l.x_axis.x),
            gather(|l| l.x_axis.y),
            gather(|l| l.x_axis.z),
        );
        let root = [
            gather(|l| l.root.x),
            gather(|l| l.root.y),
            gather(|l| l.root.z),
        ];
        let (lengths, stiffnesses) = (gather(|l| l.length), gather(|l| l.stiffness));
        let up = [ux, uy, uz];
        // The bending planes, as `BendPlane::from_axes` makes them, lane by lane.
        let mut across = [[0.0f32; LANES]; 3];
        let mut kb = [0.0f32; LANES];
        for b in 0..LANES {
            let d = wx[b] * ux[b] + wy[b] * uy[b] + wz[b] * uz[b];
            let (ax, ay, az) = (wx[b] - ux[b] * d, wy[b] - uy[b] * d, wz[b] - uz[b] * d);
            let length_squared = ax * ax + ay * ay + az * az;
            let bends = length_squared > 1e-18 && length_squared <= f32::MAX;
            let length = length_squared.sqrt();
            // Selects, not branches, so the lanes stay in registers.
            across[0][b] = if bends { ax / length } else { xx[b] };
            across[1][b] = if bends { ay / length } else { xy[b] };
            across[2][b] = if bends { az / length } else { xz[b] };
            kb[b] = if bends {
                stiffnesses[b] * length.min(1.0)
            } else {
                0.0
            };
        }
        let mut across_l = [[0.0f32; LANES]; 3];
        let mut up_l = [[0.0f32; LANES]; 3];
        for axis in 0..3 {
            for b in 0..LANES {
                across_l[axis][b] = across[axis][b] * lengths[b];
                up_l[axis][b] = up[axis][b] * lengths[b];
            }
        }
        // Summed from the root, then placed, as the single-blade kernel does.
        let mut local = [[0.0f32; LANES]; 3];
        let block = &mut self.block;
        for (k, chunk) in coefficients.chunks(BLOCK).enumerate() {
            for (segment, &c) in block.iter_mut().zip(chunk) {
                for b in 0..LANES {
                    (segment.sin[b], segment.cos[b]) = segment_step(c, kb[b]);
                }
                for axis in 0..3 {
                    for b in 0..LANES {
                        local[axis][b] +=
                            across_l[axis][b] * segment.sin[b] + up_l[axis][b] * segment.cos[b];
                        segment.end[axis][b] = root[axis][b] + local[axis][b];
                    }
                }
            }
            emit(k * BLOCK, &block[..chunk.len()]);
        }
    }
}
