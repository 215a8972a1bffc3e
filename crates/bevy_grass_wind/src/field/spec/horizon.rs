//! Ground to the horizon under a sky: [`FieldHorizon`] on a camera gives it a distance
//! fog, a sky of two colours around it, and ground past the fields (their far colour, as
//! if the meadow went on) that fades into the fog where the sky meets it, so the world
//! has no edge where a plane stops.

use bevy::camera::Projection;
use bevy::light::{NotShadowCaster, NotShadowReceiver};
use bevy::mesh::VertexAttributeValues;
use bevy::pbr::{DistanceFog, FogFalloff};
use bevy::prelude::*;
use bevy::render::renderer::RenderDevice;

use crate::field::component::GrassField;
use crate::field::ground::FieldGroundExtension;
use crate::field::layout::FieldLayout;

/// Ground to the horizon under a sky, for the camera it is on (put it on a `Camera3d`).
///
/// The camera gets a [`DistanceFog`] of the horizon's colour from
/// [`fog_start`](Self::fog_start) to [`fog_end`](Self::fog_end); around it, a sky from
/// [`horizon`](Self::horizon) at the horizon to [`zenith`](Self::zenith) straight up
/// (unlit, past the fog), and a disc of ground at [`ground_height`](Self::ground_height),
/// lit as any ground, reaching past the fog's end, that follows the camera. Its colour
/// is [`ground`](Self::ground), or the far colour of the field [`ground_of`]
/// names (its ground's colour seen from afar: the meadow goes on to the horizon). The
/// field's own ground (its [`FieldSoil`](crate::field::FieldSoil)) lies over it.
///
/// The sky and the ground reach [`fog_end`](Self::fog_end), or 95% of the camera's far
/// plane where that is nearer (Bevy's default far plane is 1000).
///
/// [`ground_of`]: Self::ground_of
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default, Debug, PartialEq)]
pub struct FieldHorizon {
    /// The sky straight up.
    pub zenith: Color,
    /// The sky at the horizon, and the fog's colour.
    pub horizon: Color,
    /// The ground's colour past the fields, where [`ground_of`](Self::ground_of) is
    /// `None`.
    pub ground: Color,
    /// The field whose far colour the ground past the fields takes, following it.
    pub ground_of: Option<Entity>,
    /// The height of the ground past the fields (it lies 2 cm under it, so that a
    /// field's own ground at that height covers it).
    pub ground_height: f32,
    /// Where the fog starts, in units from the camera.
    pub fog_start: f32,
    /// Where the fog hides everything, over `fog_start`: the sky and the ground reach
    /// this far.
    pub fog_end: f32,
}

impl Default for FieldHorizon {
    fn default() -> Self {
        Self {
            zenith: Color::srgb(0.2, 0.42, 0.85),
            horizon: Color::srgb(0.66, 0.78, 0.93),
            ground: Color::srgb(0.3, 0.4, 0.16),
            ground_of: None,
            ground_height: 0.0,
            fog_start: 60.0,
            fog_end: 700.0,
        }
    }
}

impl FieldHorizon {
    /// The horizon with its ground past the fields the far colour of `field`.
    pub fn of_field(field: Entity) -> Self {
        Self {
            ground_of: Some(field),
            ..default()
        }
    }

    /// The sky's colour in the direction whose height (its Y, of a unit vector) is `y`:
    /// the horizon's at and below 0, the zenith's at 1, between them by the square root of
    /// the height (the sky pales quickly towards the horizon).
    pub fn sky_at(&self, y: f32) -> Color {
        let t = y.clamp(0.0, 1.0).sqrt();
        self.horizon.mix(&self.zenith, t)
    }
}

/// The sky and the ground a [`FieldHorizon`] made for its camera.
#[derive(Component, Clone, Debug)]
pub(crate) struct HorizonParts {
    sky: Entity,
    ground: Entity,
    ground_material: Handle<StandardMaterial>,
}

/// A horizon's sky or ground: despawned with its camera's horizon.
#[derive(Component, Clone, Copy, Debug)]
pub(crate) struct HorizonOf(Entity);

/// A unit sphere whose vertices take the sky's colour by their height.
fn sky_mesh(horizon: &FieldHorizon) -> Mesh {
    let mut mesh = Sphere::new(1.0).mesh().uv(32, 18);
    let colors: Vec<[f32; 4]> = match mesh.attribute(Mesh::ATTRIBUTE_POSITION) {
        Some(VertexAttributeValues::Float32x3(positions)) => positions
            .iter()
            .map(|p| horizon.sky_at(p[1]).to_linear().to_f32_array())
            .collect(),
        _ => Vec::new(),
    };
    mesh.insert_attribute(Mesh::ATTRIBUTE_COLOR, colors);
    mesh
}

/// The ground past the fields' colour: the field's far colour where the horizon names
/// one that is built, else its own.
fn ground_color(horizon: &FieldHorizon, fields: &Query<(&GrassField, &FieldLayout)>) -> Color {
    horizon
        .ground_of
        .and_then(|f| fields.get(f).ok())
        .map_or(horizon.ground, |(field, layout)| {
            let far = FieldGroundExtension::for_field(field, layout.center)
                .settings
                .far_color;
            Color::linear_rgba(far.x, far.y, far.z, 1.0)
        })
}

/// The cameras whose [`FieldHorizon`] is new or changed, with their projection and what
/// their horizon made before.
type ChangedHorizons<'w, 's> = Query<
    'w,
    's,
    (
        Entity,
        &'static FieldHorizon,
        Option<&'static Projection>,
        Option<&'static HorizonParts>,
    ),
    Changed<FieldHorizon>,
>;

/// The fields changed this frame, or built again.
type ChangedFields<'w, 's> = Query<'w, 's, (), Or<(Changed<GrassField>, Changed<FieldLayout>)>>;

/// Gives each camera whose [`FieldHorizon`] is new or changed its fog, sky and ground.
pub(crate) fn make_horizons(
    mut commands: Commands,
    cameras: ChangedHorizons,
    fields: Query<(&GrassField, &FieldLayout)>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    for (camera, horizon, projection, old) in &cameras {
        if let Some(p) = old {
            commands.entity(p.sky).try_despawn();
            commands.entity(p.ground).try_despawn();
        }
        let far = match projection {
            Some(Projection::Perspective(p)) => p.far,
            Some(Projection::Orthographic(o)) => o.far,
            _ => 1000.0,
        };
        let start = horizon.fog_start.max(0.0);
        let end = horizon.fog_end.max(start + 1.0);
        let reach = end.min(0.95 * far).max(1.0);
        commands.entity(camera).insert(DistanceFog {
            color: horizon.horizon,
            falloff: FogFalloff::Linear { start, end },
            ..default()
        });
        let sky = commands
            .spawn((
                Name::new("horizon sky"),
                Mesh3d(meshes.add(sky_mesh(horizon))),
                MeshMaterial3d(materials.add(StandardMaterial {
                    base_color: Color::WHITE,
                    unlit: true,
                    fog_enabled: false,
                    cull_mode: None,
                    ..default()
                })),
                Transform::from_scale(Vec3::splat(reach)),
                NotShadowCaster,
                NotShadowReceiver,
                HorizonOf(camera),
            ))
            .id();
        let ground_material = materials.add(StandardMaterial {
            base_color: ground_color(horizon, &fields),
            perceptual_roughness: 0.95,
            ..default()
        });
        let ground = commands
            .spawn((
                Name::new("horizon ground"),
                Mesh3d(meshes.add(Circle::new(1.0).mesh().resolution(96).build())),
                MeshMaterial3d(ground_material.clone()),
                // The circle lies in X, Y facing +Z: turned to lie on the ground, facing up.
                Transform::from_rotation(Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2))
                    .with_scale(Vec3::splat(reach)),
                NotShadowCaster,
                HorizonOf(camera),
            ))
            .id();
        commands.entity(camera).insert(HorizonParts {
            sky,
            ground,
            ground_material,
        });
    }
}

/// Keeps each horizon's sky centred on its camera and its ground under it, and the
/// ground's colour its field's as the field changes.
pub(crate) fn follow_horizons(
    cameras: Query<(&GlobalTransform, &FieldHorizon, &HorizonParts)>,
    mut parts: Query<&mut Transform, With<HorizonOf>>,
    changed: ChangedFields,
    fields: Query<(&GrassField, &FieldLayout)>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    for (at, horizon, p) in &cameras {
        let eye = at.translation();
        if let Ok(mut sky) = parts.get_mut(p.sky) {
            sky.translation = eye;
        }
        if let Ok(mut ground) = parts.get_mut(p.ground) {
            ground.translation = Vec3::new(eye.x, horizon.ground_height - 0.02, eye.z);
        }
        if horizon.ground_of.is_some_and(|f| changed.contains(f)) {
            let want = ground_color(horizon, &fields);
            if materials
                .get(&p.ground_material)
                .is_some_and(|m| m.base_color != want)
                && let Some(mut m) = materials.get_mut(&p.ground_material)
            {
                m.base_color = want;
            }
        }
    }
}

/// Takes the fog off a camera whose [`FieldHorizon`] was removed.
pub(crate) fn unfog_lost_horizons(
    mut commands: Commands,
    mut removed: RemovedComponents<FieldHorizon>,
    parts: Query<&HorizonParts>,
    renderer: Option<Res<RenderDevice>>,
) {
    // (Their sky and ground go in `drop_lost_horizons`.) The fog is taken off only where
    // a renderer runs: without one, Bevy cannot take a fog off (it has nothing to sync it
    // to), and it draws nothing anyway.
    for camera in removed.read() {
        if parts.contains(camera)
            && let Ok(mut c) = commands.get_entity(camera)
        {
            c.remove::<HorizonParts>();
            if renderer.is_some() {
                c.remove::<DistanceFog>();
            }
        }
    }
}

/// Despawns the sky and the ground of a camera that has no [`FieldHorizon`] any more (it
/// was removed, or the camera despawned).
pub(crate) fn drop_lost_horizons(
    mut commands: Commands,
    parts: Query<(Entity, &HorizonOf)>,
    cameras: Query<(), With<FieldHorizon>>,
) {
    for (part, of) in &parts {
        if !cameras.contains(of.0) {
            commands.entity(part).try_despawn();
        }
    }
}
