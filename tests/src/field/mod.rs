//! GPU fields built in an app without a renderer (Bevy's `backends: None`), so these run
//! on any machine: chunks and their levels of detail, density and height images, and
//! anchors that make a CPU twin of a drawn blade.

mod anchors;
mod edits;
mod horizon;
mod images;
mod levels;
mod mesh;
mod quality;
mod reports;
mod turned;

use std::time::Duration;

use bevy::asset::RenderAssetUsages;
use bevy::camera::primitives::Aabb;
use bevy::camera::visibility::VisibilityRange;
use bevy::mesh::{MeshTag, VertexAttributeValues};
use bevy::prelude::*;
use bevy::render::RenderPlugin;
use bevy::render::render_resource::{Extent3d, TextureDimension, TextureFormat};
use bevy::render::settings::WgpuSettings;
use bevy::time::TimeUpdateStrategy;
use bevy_grass_wind::field::{
    FieldBladeAnchor, FieldBlades, FieldChunkCell, FieldChunkOf, FieldHeightmap, FieldLayout,
    FieldLevel, FieldLod, GrassField, GrassFieldPlugin, NO_SLOT,
};
use bevy_grass_wind::grass_wind::gpu::FieldBlade;
use bevy_grass_wind::grass_wind::scatter::{BladeId, FieldSpec};
use bevy_grass_wind::prelude::*;

/// Bevy's default plugins without a renderer or a window, the grass and field plugins,
/// the clock at `time`.
pub(crate) fn app(time: f64) -> App {
    app_with(time, ())
}

/// [`app`] with more plugins.
pub(crate) fn app_with<M>(time: f64, plugins: impl bevy::app::Plugins<M>) -> App {
    let mut app = windless_app(time, plugins);
    app.world_mut().spawn(Wind::default());
    app
}

/// [`app_with`] without its wind.
pub(crate) fn windless_app<M>(time: f64, plugins: impl bevy::app::Plugins<M>) -> App {
    windless_app_with(time, plugins, AssetPlugin::default())
}

/// [`windless_app`] with its assets as `assets` says (a folder, watched or not).
pub(crate) fn windless_app_with<M>(
    time: f64,
    plugins: impl bevy::app::Plugins<M>,
    assets: AssetPlugin,
) -> App {
    windless_app_before(time, plugins, assets, |_| {})
}

/// [`windless_app_with`], with `before` run on the app before any plugin is added (to
/// register asset sources).
pub(crate) fn windless_app_before<M>(
    time: f64,
    plugins: impl bevy::app::Plugins<M>,
    assets: AssetPlugin,
    before: impl FnOnce(&mut App),
) -> App {
    grass_wind_tests::init_pools();
    let mut app = App::new();
    before(&mut app);
    app.add_plugins(
        grass_wind_tests::windowless_plugins()
            .set(RenderPlugin {
                render_creation: WgpuSettings {
                    backends: None,
                    ..default()
                }
                .into(),
                ..default()
            })
            .set(assets),
    )
    .add_plugins((GrassWindPlugin::default(), GrassFieldPlugin))
    .add_plugins(plugins)
    .insert_resource(GrassClock::Manual(time))
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(
        16,
    )));
    app.finish();
    app.cleanup();
    app
}

fn small_field() -> GrassField {
    GrassField {
        spec: FieldSpec {
            half_size: Vec2::new(6.0, 4.0),
            density: 30.0,
            chunk_size: 4.0,
            segments: 6,
            ..FieldSpec::default()
        },
        ..GrassField::default()
    }
}

/// Every blade of a built field, made again from its layout.
pub(crate) fn built_blades(world: &World, field: Entity) -> Vec<FieldBlade> {
    let layout = world.get::<FieldLayout>(field).expect("built");
    layout.blades().into_iter().map(|(_, b)| b).collect()
}

/// A `w` × `h` RGBA8 image whose red channel is `red(x, y)` (0 to 255).
pub(crate) fn image(w: u32, h: u32, red: impl Fn(u32, u32) -> u8) -> Image {
    let mut data = Vec::new();
    for y in 0..h {
        for x in 0..w {
            data.extend_from_slice(&[red(x, y), 0, 0, 255]);
        }
    }
    Image::new(
        Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        data,
        TextureFormat::Rgba8Unorm,
        RenderAssetUsages::default(),
    )
}
