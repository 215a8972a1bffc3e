//! [`GrassField`]: what a game spawns for a field of GPU-drawn grass.

use std::fmt;
use std::sync::Arc;

use bevy::prelude::*;
use grass_wind::Influence;
use grass_wind::scatter::FieldSpec;

use crate::field::variety::{FieldHues, FieldLight, FieldPlants};
use crate::frame::WindCover;

/// A field of grass drawn by the GPU: a rectangle on the ground of its entity's frame,
/// placed by the entity's whole transform at the time the field is built, filled with
/// blades as [`spec`](Self::spec) says. Changing it, or moving the entity, builds the
/// field again.
///
/// A turned field's rectangle, ground, chunks, culling, edits and queries turn with it;
/// a scaled one's are as much larger (its ground's heights too), while its blades keep
/// the sizes its spec draws (so a field scaled by 2 has a quarter of the blades a square
/// metre). A blade's yaw turns with the field.
///
/// Its entity carries a [`WindCover`] of the rectangle, kept by the field plugin, so the
/// wind tables of each tick cover every blade the field draws.
#[derive(Component, Reflect, Clone, Debug, PartialEq)]
#[reflect(Component, Default, Debug)]
#[require(Transform, Visibility, WindCover, crate::field::GrassFieldEdits)]
pub struct GrassField {
    /// The rectangle, the density, the seed, the segments and the ranges blades are
    /// drawn from.
    pub spec: FieldSpec,
    /// The influence curve of every blade (the exponent is drawn per blade from
    /// `spec.exponent`).
    pub curve: FieldCurve,
    /// The colour at the root.
    pub root_color: Color,
    /// The colour at the tip.
    pub tip_color: Color,
    /// How much of the width is left at the tip (0 a point, 1 no taper).
    pub tip_width: f32,
    /// The ground's height at each point, relative to the field's center; `None` for
    /// flat ground. Blades stand along its normal when `spec.follow_normal` is set. It is
    /// sampled once, when the field is built, on a grid of
    /// [`HEIGHT_FN_SPACING`](crate::field::HEIGHT_FN_SPACING) of a chunk, which the shader and
    /// the CPU both read. (Not seen by reflection: a function cannot be.)
    #[reflect(ignore, clone)]
    pub heights: Option<HeightFn>,
    /// The ground's height from an image laid over the rectangle; used instead of
    /// [`heights`](Self::heights) when set. The field is built once the image is loaded,
    /// and again when it changes.
    pub heightmap: Option<FieldHeightmap>,
    /// Ground made of a mesh's triangles, used instead of [`heights`](Self::heights) and
    /// [`heightmap`](Self::heightmap) when set: each blade stands on the highest triangle
    /// under it (along its normal when `spec.follow_normal` is set), and where the mesh
    /// covers no ground no blade stands. Baked once into a lookup grid that the shader and
    /// the CPU both read ([`GroundTriangles`](grass_wind::scatter::GroundTriangles)), when the mesh
    /// loads or changes, when its entity moves, or when the field is built again.
    pub mesh_ground: Option<MeshGround>,
    /// Scales the density by an image laid over the rectangle (its first channel, 0 no
    /// blades, 1 the full density), as [`FieldSpec::chunks_with`] says: painting it
    /// darker removes blades there and moves no other. Built once loaded, and again when
    /// it changes.
    ///
    /// [`FieldSpec::chunks_with`]: grass_wind::scatter::FieldSpec::chunks_with
    pub density_map: Option<Handle<Image>>,
    /// Far chunks drawn with fewer blades and segments; `None` draws every chunk in full.
    pub lod: Option<FieldLod>,
    /// Roughness of the field's material.
    pub roughness: f32,
    /// Whether the blades are lit (false: flat colour, for tests and stylised looks).
    pub lit: bool,
    /// From this distance to the camera blades fade out over `fade_distance`, blade by
    /// blade by the distance to their root: each shrinks to nothing at its own distance
    /// ([`blade_scale`](Self::blade_scale)); `None` draws every chunk in view.
    pub fade_start: Option<f32>,
    /// The distance over which far chunks fade out.
    pub fade_distance: f32,
    /// Which blades cast shadows (default all of them).
    pub shadows: FieldShadows,
    /// Dry tips and dead blades (default none).
    pub dryness: FieldDryness,
    /// How far each blade's ribbon may turn about its spine from root to tip, in
    /// radians in [0, π]: each blade draws its own turn ([`blade_twist`](Self::blade_twist));
    /// 0 none.
    pub twist: f32,
    /// Colour patches across the field; `None` for none.
    pub hues: Option<FieldHues>,
    /// Flowers and seed heads among the blades (default none).
    pub plants: FieldPlants,
    /// How the blades take the light (default flat blades, opaque, the ambient light
    /// even along them).
    pub light: FieldLight,
    /// The side of a cell of the field's lasting edits
    /// ([`GrassFieldEdits`](crate::field::GrassFieldEdits)), in units, in [1/64, 16]
    /// (default 0.25). Taken when the first edit is made; the mask keeps it until it is
    /// emptied.
    pub edit_cell: f32,
}

/// Dry grass in a field: the tips of living blades gone to a dry colour, and a share of
/// dead blades, dry from root to tip. Whether a blade is dead is its own draw from the
/// seed ([`channel::DRY`](grass_wind::scatter::channel::DRY)); the colour at each point
/// is [`GrassField::blade_color`]'s. Off (both shares 0, the default) it costs nothing.
#[derive(Clone, Copy, Debug, PartialEq, Reflect)]
pub struct FieldDryness {
    /// The colour of dry grass (a dead blade's at its tip; 0.7 of it at its root).
    pub color: Color,
    /// The share of each living blade's length, from its tip, that goes over to the
    /// dry colour, in [0, 1].
    pub tips: f32,
    /// The share of blades that are dead, in [0, 1].
    pub dead: f32,
}

impl Default for FieldDryness {
    fn default() -> Self {
        Self {
            color: Color::srgb(0.72, 0.63, 0.38),
            tips: 0.0,
            dead: 0.0,
        }
    }
}

impl FieldDryness {
    /// Checks both shares; the error names the bad one and its limit.
    pub fn validate(&self) -> Result<(), grass_wind::ModelError> {
        for (name, v) in [("dryness.tips", self.tips), ("dryness.dead", self.dead)] {
            if !(0.0..=1.0).contains(&v) {
                return Err(grass_wind::ModelError::new(name, v, "must be in [0, 1]"));
            }
        }
        Ok(())
    }
}

/// Which of a field's blades cast shadows. The shadow views measure a blade's distance
/// from the camera they serve, as the camera does, so a shadow fades with its blade's
/// LOD and fade and pops at no chunk or LOD boundary.
#[derive(Reflect, Clone, Copy, Debug, PartialEq, Default)]
#[reflect(Debug, Default)]
pub enum FieldShadows {
    /// No blade does: the chunks are not drawn in any shadow view.
    Off,
    /// The blades within this distance of the camera: past 3/4 of it each blade's
    /// shadow goes at its own distance, drawn from its seed, so shadows thin out evenly
    /// to none at the distance. It must be finite and over 0; otherwise it is reported
    /// and every blade casts.
    Near(f32),
    /// Every blade does.
    #[default]
    Full,
}

impl FieldShadows {
    /// The distances over which blades' shadows thin out (start, end), if they do, or why
    /// the value is refused.
    pub fn range(self) -> Result<Option<(f32, f32)>, grass_wind::ModelError> {
        match self {
            Self::Near(d) if !(d.is_finite() && d > 0.0) => Err(grass_wind::ModelError::new(
                "shadows",
                d,
                "FieldShadows::Near must be a finite distance > 0",
            )),
            Self::Near(d) => Ok(Some((0.75 * d, d))),
            Self::Off | Self::Full => Ok(None),
        }
    }
}

impl Default for GrassField {
    fn default() -> Self {
        Self {
            spec: FieldSpec::default(),
            curve: FieldCurve::Power,
            root_color: Color::srgb(0.12, 0.28, 0.06),
            tip_color: Color::srgb(0.55, 0.75, 0.25),
            tip_width: 0.1,
            heights: None,
            heightmap: None,
            mesh_ground: None,
            density_map: None,
            lod: None,
            roughness: 0.8,
            lit: true,
            fade_start: None,
            fade_distance: 10.0,
            shadows: FieldShadows::Full,
            dryness: FieldDryness::default(),
            twist: 0.0,
            hues: None,
            plants: FieldPlants::default(),
            light: FieldLight::default(),
            edit_cell: grass_wind::scatter::DEFAULT_EDIT_CELL,
        }
    }
}

impl GrassField {
    /// A field `size` wide (X) and deep (Z), centered on its entity, every other setting
    /// the default. (A size that is not finite and over 0 is refused when the field is
    /// built, with a warning, and nothing is drawn.)
    pub fn new(size: Vec2) -> Self {
        Self {
            spec: FieldSpec {
                half_size: size / 2.0,
                ..default()
            },
            ..default()
        }
    }

    /// The field with the ground's height at each point given by `f` (relative to the
    /// field's center), as [`heights`](Self::heights) says.
    pub fn with_heights(mut self, f: impl Fn(Vec2) -> f32 + Send + Sync + 'static) -> Self {
        self.heights = Some(HeightFn::new(f));
        self
    }

    /// The field standing on `mesh`, placed in the world by `placed_by`'s transform (the
    /// entity that draws it), as [`mesh_ground`](Self::mesh_ground) says.
    pub fn with_mesh_ground(mut self, mesh: Handle<Mesh>, placed_by: Option<Entity>) -> Self {
        self.mesh_ground = Some(MeshGround { mesh, placed_by });
        self
    }

    /// The field with `density` blades a square unit.
    pub fn with_density(mut self, density: f32) -> Self {
        self.spec.density = density;
        self
    }

    /// The field's level of detail, checked: its own values ([`FieldLod::validate`]), and
    /// a fade that starts no sooner than the LOD band ends: a fade starting inside the
    /// band (or before it) is refused, so the far level's blades are whole when they
    /// take over.
    pub fn checked_lod(&self) -> Result<Option<FieldLod>, grass_wind::ModelError> {
        let Some(lod) = self.lod else {
            return Ok(None);
        };
        lod.validate()?;
        let end = lod.distance + lod.margin;
        match self.fade_start {
            Some(start) if start.is_finite() && start >= 0.0 && start < end => {
                Err(grass_wind::ModelError::new(
                    "fade_start",
                    start,
                    format!(
                        "must be >= {end} (lod.distance + lod.margin): the fade may not start \
                         inside or before the LOD band ({} to {end})",
                        lod.distance
                    ),
                ))
            }
            _ => Ok(Some(lod)),
        }
    }
}

/// Ground made of a mesh, for a [`GrassField`] to stand on
/// ([`GrassField::mesh_ground`]).
///
/// The mesh must be a triangle list ([`PrimitiveTopology::TriangleList`], indexed or not)
/// that keeps its positions in the main world (`RenderAssetUsages::MAIN_WORLD`, the
/// default for a mesh made in code or loaded). A mesh that is not is reported once and
/// the field is built on flat ground. It takes at most
/// [`MAX_GROUND_TRIANGLES`](grass_wind::scatter::MAX_GROUND_TRIANGLES) triangles.
///
/// [`PrimitiveTopology::TriangleList`]: bevy::mesh::PrimitiveTopology::TriangleList
#[derive(Clone, Debug, PartialEq, Reflect)]
pub struct MeshGround {
    /// The mesh.
    pub mesh: Handle<Mesh>,
    /// The entity whose `GlobalTransform` places the mesh in the world (the one that
    /// draws it); `None`: the mesh's positions are world positions.
    pub placed_by: Option<Entity>,
}

/// A heightmap: an image laid over a field's rectangle (column 0 at −X, row 0 at −Z),
/// its first channel's stored value (0 to 1) times [`height`](Self::height) the ground's
/// height above the field's center, read bilinearly.
///
/// The image must keep its pixels in the main world (Bevy's default for loaded images,
/// `RenderAssetUsages::MAIN_WORLD`).
#[derive(Clone, Debug, PartialEq, Reflect)]
pub struct FieldHeightmap {
    /// The image.
    pub image: Handle<Image>,
    /// The height of a stored value of 1.
    pub height: f32,
}

/// Level of detail for far chunks. Each chunk is drawn twice over: in full near the
/// camera, and, from [`distance`](Self::distance) on, with the first
/// [`blades`](Self::blades) share of its blades (a chunk's blades are stratified, its
/// first ones spread over it, so that is an even thinning) and
/// [`segments`](Self::segments) segments through the same joints. Over `margin` the far
/// level takes over blade by blade, each blade the far level draws switching at its own
/// distance (so exactly one level draws it), while the others shrink away one by one; the
/// survivors widen as they go, to 1 / `blades` of their width past the band, so the field
/// keeps its cover ([`GrassField::blade_scale`]). The field cull decides this for each
/// blade, for each camera (its level and the share of its width it is drawn at, which
/// the vertex shader draws it by); no fragment is discarded.
#[derive(Clone, Copy, Debug, PartialEq, Reflect)]
pub struct FieldLod {
    /// The distance from the camera to a blade's root where the far level starts.
    pub distance: f32,
    /// The distance over which the far level takes over.
    pub margin: f32,
    /// The share of a chunk's blades drawn far away, in (0, 1].
    pub blades: f32,
    /// Segments a far blade is drawn with (at least 1; at most the field's).
    pub segments: u32,
}

impl Default for FieldLod {
    fn default() -> Self {
        Self {
            distance: 25.0,
            margin: 5.0,
            blades: 0.35,
            segments: 3,
        }
    }
}

impl FieldLod {
    /// Checks every value; the error names the first bad one and its limit.
    pub fn validate(&self) -> Result<(), grass_wind::ModelError> {
        use grass_wind::ModelError;
        if !(self.distance.is_finite() && self.distance >= 0.0) {
            return Err(ModelError::new(
                "lod.distance",
                self.distance,
                "must be finite and >= 0",
            ));
        }
        if !(self.margin.is_finite() && self.margin >= 0.0) {
            return Err(ModelError::new(
                "lod.margin",
                self.margin,
                "must be finite and >= 0",
            ));
        }
        if !(self.blades > 0.0 && self.blades <= 1.0) {
            return Err(ModelError::new(
                "lod.blades",
                self.blades,
                "must be in (0, 1]",
            ));
        }
        if self.segments == 0 {
            return Err(ModelError::new(
                "lod.segments",
                self.segments,
                "must be >= 1",
            ));
        }
        Ok(())
    }

    /// Of a chunk of `count` blades, how many the far level draws: the share, rounded,
    /// and at least 1 of a chunk that has any.
    pub fn far_blades(&self, count: u32) -> u32 {
        if count == 0 {
            return 0;
        }
        ((f64::from(count) * f64::from(self.blades)).round() as u32).clamp(1, count)
    }

    /// The joints (of the field's `segments`) that a far blade is drawn through: 0, the
    /// tip, and evenly between.
    pub fn far_joints(&self, segments: u32) -> Vec<u32> {
        let m = self.segments.clamp(1, segments.max(1));
        (0..=m)
            .map(|i| {
                ((u64::from(i) * u64::from(segments) + u64::from(m) / 2) / u64::from(m)) as u32
            })
            .collect()
    }
}

/// The influence curve of a field's blades.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Reflect)]
pub enum FieldCurve {
    /// `S`.
    Linear,
    /// `S^p`.
    #[default]
    Power,
    /// `S^p + S`.
    PowerPlusLinear,
}

impl FieldCurve {
    /// The curve's number in the shader (0, 1, 2).
    pub fn index(self) -> u32 {
        match self {
            FieldCurve::Linear => 0,
            FieldCurve::Power => 1,
            FieldCurve::PowerPlusLinear => 2,
        }
    }

    /// The curve with exponent `p`.
    pub fn with_exponent(self, p: f32) -> Influence {
        match self {
            FieldCurve::Linear => Influence::Linear,
            FieldCurve::Power => Influence::Power(p),
            FieldCurve::PowerPlusLinear => Influence::PowerPlusLinear(p),
        }
    }
}

/// A ground height function: height at a ground position (X, Z) relative to the field's
/// center.
#[derive(Clone)]
pub struct HeightFn(pub Arc<dyn Fn(Vec2) -> f32 + Send + Sync>);

impl HeightFn {
    /// The height function `f`.
    pub fn new(f: impl Fn(Vec2) -> f32 + Send + Sync + 'static) -> Self {
        Self(Arc::new(f))
    }
}

impl fmt::Debug for HeightFn {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("HeightFn")
    }
}

impl PartialEq for HeightFn {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// A field new, changed or moved.
type FieldMoved = Or<(
    Changed<GrassField>,
    Changed<GlobalTransform>,
    Changed<crate::field::FieldLayout>,
    Added<WindCover>,
)>;

/// Keeps each field's [`WindCover`] on its rectangle, where the field is built (placed
/// by its entity's transform, as [`GrassField`] says; for a turned field, the box of the
/// rectangle's corners at its ground's lowest and highest, as its layout has them once
/// built): the ground whose felt times the wind tables cover.
pub(crate) fn cover_fields(
    mut fields: Query<
        (
            &GrassField,
            &GlobalTransform,
            Option<&crate::field::FieldLayout>,
            &mut WindCover,
        ),
        FieldMoved,
    >,
) {
    for (field, transform, layout, mut cover) in &mut fields {
        let center = transform.translation();
        let center = if center.is_finite() {
            center
        } else {
            Vec3::ZERO
        };
        let half = field.spec.half_size;
        let half = Vec3::new(half.x, 0.0, half.y);
        let (_, basis, _) = crate::field::FieldLayout::frame_of(transform);
        let new = if !(half.is_finite() && half.cmpge(Vec3::ZERO).all()) {
            WindCover::default()
        } else if basis == Mat3::IDENTITY {
            WindCover::new(center - half, center + half)
        } else {
            // Heights lift the ground, and a tilted basis moves what it lifts sideways:
            // the ground's range once built, else the rectangle's size either way.
            let (low, high) = layout
                .and_then(|l| l.height_range())
                .unwrap_or((-half.length(), half.length()));
            let (lo, hi) = crate::field::layout::placed_box(
                center,
                basis,
                Vec3::new(-half.x, low, -half.z),
                Vec3::new(half.x, high, half.z),
            );
            WindCover::new(lo, hi)
        };
        cover.set_if_neq(new);
    }
}
