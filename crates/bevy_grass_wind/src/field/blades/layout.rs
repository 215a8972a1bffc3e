//! [`FieldLayout`]: what a built field's blades are made from.

use std::sync::Arc;

use bevy::math::Vec3Swizzles;
use bevy::prelude::*;
use grass_wind::gpu::FieldBlade;
use grass_wind::scatter::{
    BladeId, EditMask, FieldChunk, FieldSpec, Grid, Ground, GroundTriangles,
};

use crate::field::material::GrassFieldMaterial;

/// A built field: what its blades are made from (its spec, center and ground), for
/// gameplay's questions ([`FieldBlades`](crate::field::FieldBlades)) and for the chunks that
/// draw it. No blade is stored: each is made from the seed when asked for, as the GPU
/// makes it.
#[derive(Component, Clone, Debug, PartialEq)]
pub struct FieldLayout {
    /// The spec the field was built from.
    pub spec: FieldSpec,
    /// Where the field's center is (its entity's translation when built).
    pub center: Vec3,
    /// The field's rotation and scale (its entity's, when built): a point `p` of the
    /// field's own frame (X and Z along its ground, Y up, relative to its center) stands
    /// at `center + basis · p`. The identity for a field neither turned nor scaled.
    pub basis: Mat3,
    /// The ground's heights above the center, from the heightmap or the height function
    /// (sampled, [`HEIGHT_FN_SPACING`]); `None` for flat ground.
    pub heights: Option<Arc<Grid>>,
    /// The ground's triangles, from the field's [`MeshGround`](crate::field::MeshGround),
    /// relative to the center; used instead of `heights` when set.
    pub mesh: Option<Arc<GroundTriangles>>,
    /// The density scale from the density map, if any.
    pub density: Option<Arc<Grid>>,
    /// The field's lasting edits ([`GrassFieldEdits`](crate::field::GrassFieldEdits)),
    /// if it has any: the blades they clear or mow, the GPU's as the CPU's.
    pub edits: Option<Arc<EditMask>>,
    /// The material every chunk of the field is drawn with.
    pub material: Handle<GrassFieldMaterial>,
    /// The GPU memory the field takes, in bytes: its ground (heights and density),
    /// whatever its size and number of blades.
    pub gpu_bytes: usize,
    /// Whether the spec is valid (else the field has no blade).
    pub valid: bool,
    /// Whether the blades' instances keep the previous frame's pose as well as this
    /// frame's: while some camera has a motion-vector prepass or reads its drawn blades
    /// back ([`ReadDrawnBlades`](crate::field::ReadDrawnBlades)), or
    /// [`FieldPassSettings::keep_previous`](crate::field::FieldPassSettings::keep_previous)
    /// asks for it. The fields are built again when this changes.
    pub previous: bool,
}

/// The spacing, in chunks, of the grid a height function is sampled on for the GPU (the
/// CPU reads the same grid): 1/32 of a chunk, at most [`MAX_GROUND_SAMPLES`] a side.
pub const HEIGHT_FN_SPACING: f32 = 1.0 / 32.0;

/// The most samples along a side of a height function's grid.
pub const MAX_GROUND_SAMPLES: u32 = 2048;

/// The world box of the box `min`..`max` of a field's own frame placed at `center` by
/// `basis`: the box of its eight corners.
pub(crate) fn placed_box(center: Vec3, basis: Mat3, min: Vec3, max: Vec3) -> (Vec3, Vec3) {
    let mut out = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for k in 0..8 {
        let corner = Vec3::new(
            if k & 1 == 0 { min.x } else { max.x },
            if k & 2 == 0 { min.y } else { max.y },
            if k & 4 == 0 { min.z } else { max.z },
        );
        let at = center + basis * corner;
        out = (out.0.min(at), out.1.max(at));
    }
    out
}

/// How far `basis` turns a field about +Y ([`FieldLayout::yaw`]); 0 for the identity.
pub(crate) fn frame_yaw(basis: Mat3) -> f32 {
    if basis == Mat3::IDENTITY {
        0.0
    } else {
        (-basis.x_axis.z).atan2(basis.x_axis.x)
    }
}

/// The mean scale of `basis` along a field's X and Z ([`FieldLayout::ground_scale`]).
pub(crate) fn frame_scale(basis: Mat3) -> f32 {
    if basis == Mat3::IDENTITY {
        1.0
    } else {
        0.5 * (basis.x_axis.length() + basis.z_axis.length())
    }
}

impl FieldLayout {
    /// The center and basis the transform `at` of a field's entity gives it: its
    /// translation (the origin if not finite), and its rotation and scale; or, with why,
    /// the identity for a rotation and scale that are not finite or cannot be undone (a
    /// scale of 0).
    pub fn frame_of(at: &GlobalTransform) -> (Vec3, Mat3, Option<String>) {
        let center = at.translation();
        let center = if center.is_finite() {
            center
        } else {
            Vec3::ZERO
        };
        let basis = Mat3::from(at.affine().matrix3);
        let det = basis.determinant();
        if basis.is_finite() && det.abs() > 1e-12 {
            (center, basis, None)
        } else {
            let why = format!(
                "its transform's rotation and scale cannot place a field (determinant {det}, \
                 which must be finite and not 0); built neither turned nor scaled"
            );
            (center, Mat3::IDENTITY, Some(why))
        }
    }

    /// Whether the field is turned or scaled: its [`basis`](Self::basis) is not the
    /// identity.
    pub fn is_turned(&self) -> bool {
        self.basis != Mat3::IDENTITY
    }

    /// The center the blades are made about: the field's own when it is not turned,
    /// else its frame's origin (and [`placed`](Self::placed) puts them in the world).
    fn made_about(&self) -> Vec3 {
        if self.is_turned() {
            Vec3::ZERO
        } else {
            self.center
        }
    }

    /// A point of the field's own frame (relative to its center) in the world.
    pub fn to_world(&self, local: Vec3) -> Vec3 {
        if self.is_turned() {
            self.center + self.basis * local
        } else {
            self.center + local
        }
    }

    /// A world point in the field's own frame.
    pub fn to_local(&self, world: Vec3) -> Vec3 {
        let d = world - self.center;
        if self.is_turned() {
            self.basis.inverse() * d
        } else {
            d
        }
    }

    /// How far the field is turned about +Y: the angle from the world's X axis to the
    /// field's own, in radians (each blade's yaw is its own plus this).
    pub fn yaw(&self) -> f32 {
        frame_yaw(self.basis)
    }

    /// What turns a normal of the field's own frame into the world: the inverse
    /// transpose of the basis.
    pub fn normal_basis(&self) -> Mat3 {
        self.basis.inverse().transpose()
    }

    /// The mean of the field's scale along its own X and Z: how much longer a length on
    /// its ground is in the world.
    pub fn ground_scale(&self) -> f32 {
        frame_scale(self.basis)
    }

    /// A blade made about [`made_about`](Self::made_about), in the world: its root
    /// through the basis, its up through the normal basis, its yaw turned by the field's.
    /// The shader does the same, in the same order.
    fn placed(&self, blade: FieldBlade) -> FieldBlade {
        self.placer()(blade)
    }

    /// [`placed`](Self::placed) for many blades: the normal basis and the yaw found
    /// once.
    fn placer(&self) -> impl Fn(FieldBlade) -> FieldBlade {
        let turned = self.is_turned().then(|| (self.normal_basis(), self.yaw()));
        let (center, basis) = (self.center, self.basis);
        move |mut blade| {
            if let Some((normal, yaw)) = turned {
                blade.root = center + basis * blade.root;
                blade.up = (normal * blade.up).normalize_or(Vec3::Y);
                blade.yaw += yaw;
            }
            blade
        }
    }

    /// Runs `f` with the field's ground and density scale.
    fn with_ground<R>(&self, f: impl FnOnce(&Ground, &dyn Fn(Vec2) -> f32) -> R) -> R {
        let half = self.spec.half_size;
        let heights = self
            .heights
            .as_deref()
            .map(|g| move |p: Vec2| g.at(half, p));
        let ground = match (&self.mesh, &heights) {
            (Some(mesh), _) => Ground::Mesh(mesh),
            (None, Some(h)) => Ground::Heights(h),
            (None, None) => Ground::Flat,
        };
        let density = |p: Vec2| self.density.as_deref().map_or(1.0, |g| g.at(half, p));
        f(&ground, &density)
    }

    /// Blade `id`, as the GPU makes it; `None` where the field has no such blade.
    pub fn blade(&self, id: BladeId) -> Option<FieldBlade> {
        if !self.valid {
            return None;
        }
        let about = self.made_about();
        self.with_ground(|ground, density| match &self.edits {
            Some(edits) => self.spec.blade_edited(id, about, ground, density, edits),
            None => self.spec.blade(id, about, ground, density),
        })
        .map(|b| self.placed(b))
    }

    /// The chunk at `cell`, with its blades.
    pub fn chunk(&self, cell: (u32, u32)) -> FieldChunk {
        let about = self.made_about();
        let mut chunk = self.with_ground(|ground, density| match &self.edits {
            Some(edits) => self.spec.chunk_edited(cell, about, ground, density, edits),
            None => self.spec.chunk_with(cell, about, ground, density),
        });
        if !self.valid {
            chunk.blades.clear();
            chunk.indices.clear();
        }
        if self.is_turned() {
            let place = self.placer();
            for blade in &mut chunk.blades {
                *blade = place(*blade);
            }
            (chunk.min, chunk.max) = self.world_box(chunk.min, chunk.max);
        }
        chunk
    }

    /// Every blade of the field with its id, chunk by chunk: made one by one, so for a
    /// small field (a test, a tool), not a large one.
    pub fn blades(&self) -> Vec<(BladeId, FieldBlade)> {
        if !self.valid {
            return Vec::new();
        }
        let (cx, cz) = self.spec.grid();
        let mut out = Vec::new();
        for z in 0..cz {
            for x in 0..cx {
                let chunk = self.chunk((x, z));
                out.extend((0..chunk.blades.len()).map(|k| (chunk.id(k), chunk.blades[k])));
            }
        }
        out
    }

    /// The blade whose root is nearest `point` by ground distance (X, Z), from the blades
    /// near it alone ([`FieldSpec::nearest`]).
    pub fn nearest(&self, point: Vec3) -> Option<(BladeId, FieldBlade)> {
        if !self.valid {
            return None;
        }
        let p = self.to_local(point).xz();
        let about = self.made_about();
        self.with_ground(|ground, density| match &self.edits {
            Some(edits) => self.spec.nearest_edited(p, about, ground, density, edits),
            None => self.spec.nearest(p, about, ground, density),
        })
        .map(|(id, b)| (id, self.placed(b)))
    }

    /// The world box that holds a box of the field's own frame (about its frame's
    /// origin, as [`made_about`](Self::made_about) makes it): the box of its eight
    /// corners placed.
    fn world_box(&self, min: Vec3, max: Vec3) -> (Vec3, Vec3) {
        let out = placed_box(self.center, self.basis, min, max);
        // Blades keep their size whatever the field's scale: room for the tallest bent
        // any way in the world, however the frame shrank the box's own.
        let tall = Vec3::splat(self.spec.tallest());
        (out.0 - tall, out.1 + tall)
    }

    /// The lowest and highest height of the field's ground above its center, in its
    /// own frame (0 for flat ground); `None` for a ground whose range is not finite.
    pub fn height_range(&self) -> Option<(f32, f32)> {
        let range = match (&self.mesh, &self.heights) {
            (Some(mesh), _) => mesh.y_range(),
            (None, Some(g)) => g
                .values()
                .iter()
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                }),
            (None, None) => (0.0, 0.0),
        };
        (range.0.is_finite() && range.1.is_finite()).then_some(range)
    }

    /// A box that holds every blade the chunk at `cell` may have, bent by any wind.
    pub fn chunk_box(&self, cell: (u32, u32)) -> (Vec3, Vec3) {
        let (lo, hi) = self.spec.chunk_rect(cell);
        // Clumps may pull a blade past its chunk's rectangle, onto higher ground.
        let shift = Vec2::splat(self.spec.clump_shift());
        let (lo, hi) = (lo - shift, hi + shift);
        let range = match (&self.mesh, &self.heights) {
            (Some(mesh), _) => mesh.range_over(lo, hi),
            (None, Some(g)) => g.range_over(self.spec.half_size, lo, hi),
            (None, None) => (0.0, 0.0),
        };
        let (min, max) = self.spec.chunk_box(cell, self.made_about(), range);
        if self.is_turned() {
            self.world_box(min, max)
        } else {
            (min, max)
        }
    }

    /// A chunk's number, its mesh tag: X + Z × columns.
    pub fn chunk_number(&self, cell: (u32, u32)) -> u32 {
        cell.0 + cell.1 * self.spec.grid().0
    }
}
