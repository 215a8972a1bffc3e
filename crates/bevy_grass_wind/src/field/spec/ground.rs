//! The ground under a field: the standard material, turning to the field's colour with
//! the distance from the camera inside the field's rectangle, so that where the blades
//! thin out and fade away the ground carries their colour on instead of showing bare
//! soil.

use bevy::pbr::{ExtendedMaterial, MaterialExtension};
use bevy::prelude::*;
use bevy::render::render_resource::{AsBindGroup, ShaderType};
use bevy::shader::ShaderRef;

use crate::field::component::GrassField;
use crate::field::layout::FieldLayout;
use crate::shader::FIELD_GROUND_SHADER_PATH;

/// A ground's material: the standard material (its base colour the soil's), turning to
/// [`FieldGroundExtension`]'s far colour with distance.
pub type FieldGroundMaterial = ExtendedMaterial<StandardMaterial, FieldGroundExtension>;

/// What a ground's fragment shader reads: where and how far it turns to the field's
/// colour ([`color_at`](Self::color_at) says how).
#[derive(Asset, AsBindGroup, Reflect, Debug, Clone, Copy, PartialEq)]
pub struct FieldGroundExtension {
    /// The settings, as the shader reads them.
    #[uniform(100)]
    pub settings: FieldGroundUniform,
}

/// A [`FieldGroundExtension`]'s settings as the shader reads them.
#[derive(ShaderType, Reflect, Debug, Clone, Copy, PartialEq)]
pub struct FieldGroundUniform {
    /// The colour the ground turns to, linear RGBA: the field's, seen from afar.
    pub far_color: Vec4,
    /// The colour of the ground under the blades, linear RGBA, which the rectangle's
    /// ground takes [`under`](Self::under) of near the camera (the litter and shade
    /// between the roots).
    pub under_color: Vec4,
    /// How much of `under_color` the ground under the blades takes, in [0, 1].
    pub under: f32,
    /// Where it starts turning, in units from the camera.
    pub near: f32,
    /// Where it has turned all the way (over `near`).
    pub far: f32,
    /// The field's rectangle on the ground (world X, Z): its lowest corner.
    pub min: Vec2,
    /// Its highest corner.
    pub max: Vec2,
}

impl FieldGroundExtension {
    /// The ground for `field`, centerd at `center`: its far colour the blades' colour
    /// two thirds of the way up at their mean shade, turning from where the far level
    /// of detail starts (20 units without one) to where the fade ends (40 units on
    /// without one); under the blades, half of their root colour at 0.6 of its
    /// brightness.
    pub fn for_field(field: &GrassField, center: Vec3) -> Self {
        let spec = &field.spec;
        let root = field.root_color.to_linear().to_vec4();
        let tip = field.tip_color.to_linear().to_vec4();
        let shade = 0.5 * (spec.shade.start + spec.shade.end);
        let color = (root + (tip - root) * (2.0 / 3.0)) * Vec4::new(shade, shade, shade, 1.0);
        let near = field.lod.map_or(20.0, |l| l.distance).max(0.0);
        let far = field
            .fade_start
            .map_or(near + 40.0, |f| f + field.fade_distance)
            .max(near + 1.0);
        let at = Vec2::new(center.x, center.z);
        Self {
            settings: FieldGroundUniform {
                far_color: color.clamp(Vec4::ZERO, Vec4::ONE),
                under_color: (root * Vec4::new(0.6, 0.6, 0.6, 1.0)).clamp(Vec4::ZERO, Vec4::ONE),
                under: 0.5,
                near,
                far,
                min: at - spec.half_size,
                max: at + spec.half_size,
            },
        }
    }

    /// The colour the shader gives a point of the ground at `point` whose own colour
    /// is `base` (linear), seen from `eye`, before the lighting: inside the rectangle
    /// `under` of the way to the colour under the blades, then turned to the far colour
    /// by the smoothstep of its distance from `near` to `far`; outside it, its own.
    pub fn color_at(&self, base: Vec4, point: Vec3, eye: Vec3) -> Vec4 {
        let s = &self.settings;
        let p = Vec2::new(point.x, point.z);
        if !(p.cmpge(s.min).all() && p.cmple(s.max).all()) {
            return base;
        }
        let t = ((point.distance(eye) - s.near) / (s.far - s.near)).clamp(0.0, 1.0);
        let t = t * t * (3.0 - 2.0 * t);
        let under = base + (s.under_color - base) * s.under;
        under + (s.far_color - under) * t
    }
}

/// Keeps the [`FieldGroundExtension`] of this entity's `MeshMaterial3d<FieldGroundMaterial>` the
/// one [`FieldGroundExtension::for_field`] makes for the field on the entity named, whenever the
/// field changes (a style applied or hot-reloaded, the panel's tuning): the ground's
/// far colour, its colour under the blades and its distances follow the field's. The
/// material's base (the soil) is left as it is.
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq, Eq)]
#[reflect(Component, Debug, PartialEq)]
pub struct FieldGroundOf(pub Entity);

/// Gives each [`FieldGroundOf`] ground its field's [`FieldGroundExtension`] where it differs.
pub(crate) fn follow_field_grounds(
    grounds: Query<(&FieldGroundOf, &MeshMaterial3d<FieldGroundMaterial>)>,
    fields: Query<(&GrassField, &crate::field::layout::FieldLayout)>,
    mut materials: ResMut<Assets<FieldGroundMaterial>>,
) {
    for (of, material) in &grounds {
        let Ok((field, layout)) = fields.get(of.0) else {
            continue;
        };
        let want = FieldGroundExtension::for_field(field, layout.center);
        if materials
            .get(&material.0)
            .is_some_and(|m| m.extension != want)
            && let Some(mut m) = materials.get_mut(&material.0)
        {
            m.extension = want;
        }
    }
}

impl MaterialExtension for FieldGroundExtension {
    fn fragment_shader() -> ShaderRef {
        FIELD_GROUND_SHADER_PATH.into()
    }
}

/// Ground under the [`GrassField`] on the same entity, made by the plugin: a mesh over
/// the field's rectangle raised by the heights its blades stand on (its heightmap or
/// height function, as the field reads them), drawn with a [`FieldGroundMaterial`] of
/// this soil color that follows the field ([`FieldGroundOf`]). Made again whenever the
/// field is built again. An entity of its own, placed where the field is. A field on a
/// mesh ([`GrassField::mesh_ground`]) has none: its mesh is its ground.
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
pub struct FieldSoil {
    /// The soil's color where no blade covers it.
    pub color: Color,
    /// The material's roughness.
    pub roughness: f32,
}

impl Default for FieldSoil {
    fn default() -> Self {
        Self {
            color: Color::srgb(0.23, 0.19, 0.11),
            roughness: 0.95,
        }
    }
}

/// The most quads a side of a [`FieldSoil`]'s mesh has.
pub const MAX_SOIL_QUADS: u32 = 256;

impl FieldLayout {
    /// A mesh of the field's ground, relative to its center: its rectangle in
    /// `quads` × `quads` quads (1 to [`MAX_SOIL_QUADS`]), each vertex at the height the
    /// field's blades stand on there, with smooth normals.
    pub fn soil_mesh(&self, quads: u32) -> Mesh {
        let quads = quads.clamp(1, MAX_SOIL_QUADS);
        let half = self.spec.half_size;
        let half = if half.is_finite() {
            half.max(Vec2::ZERO)
        } else {
            Vec2::ZERO
        };
        let mut mesh = Plane3d::default()
            .mesh()
            .size(2.0 * half.x, 2.0 * half.y)
            .subdivisions(quads - 1)
            .build();
        if let Some(grid) = &self.heights
            && let Some(bevy::mesh::VertexAttributeValues::Float32x3(positions)) =
                mesh.attribute_mut(Mesh::ATTRIBUTE_POSITION)
        {
            for p in positions.iter_mut() {
                p[1] = grid.at(half, Vec2::new(p[0], p[2]));
            }
            mesh.compute_normals();
        }
        mesh
    }
}

/// The entity that is a [`FieldSoil`]'s ground, and its field's. (Not the field's child:
/// the field's own transform places its blades, and the ground is placed the same way.)
#[derive(Component)]
pub(crate) struct SoilOf(Entity);

/// The fields with a soil whose layout or soil changed.
type ChangedSoils<'w, 's> = Query<
    'w,
    's,
    (
        Entity,
        &'static GrassField,
        &'static FieldLayout,
        &'static FieldSoil,
    ),
    Or<(Changed<FieldLayout>, Changed<FieldSoil>)>,
>;

/// Makes (or makes again) the ground of every field with a [`FieldSoil`] whose layout
/// is new or changed, or whose soil changed; removes the ground of a field that has no
/// soil any more.
pub(crate) fn make_field_soils(
    mut commands: Commands,
    fields: ChangedSoils,
    soiled: Query<(), With<FieldSoil>>,
    soils: Query<(Entity, &SoilOf)>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<FieldGroundMaterial>>,
) {
    for (soil, of) in &soils {
        if !soiled.contains(of.0) || fields.contains(of.0) {
            // Gone, or made again below.
            commands.entity(soil).despawn();
        }
    }
    for (entity, field, layout, soil) in &fields {
        if layout.mesh.is_some() {
            continue;
        }
        let quads = layout
            .heights
            .as_ref()
            .map_or(1, |g| g.size().0.max(g.size().1));
        let material = FieldGroundMaterial {
            base: StandardMaterial {
                base_color: soil.color,
                perceptual_roughness: soil.roughness,
                ..default()
            },
            extension: FieldGroundExtension::for_field(field, layout.center),
        };
        commands.spawn((
            SoilOf(entity),
            Mesh3d(meshes.add(layout.soil_mesh(quads))),
            MeshMaterial3d(materials.add(material)),
            FieldGroundOf(entity),
            // Placed, turned and scaled as the field's blades are.
            if layout.is_turned() {
                Transform::from_matrix(Mat4::from_mat3_translation(layout.basis, layout.center))
            } else {
                Transform::from_translation(layout.center)
            },
        ));
    }
}
