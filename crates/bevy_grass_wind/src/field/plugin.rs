//! [`GrassFieldPlugin`] and its system set.

use bevy::camera::visibility::VisibilitySystems;
use bevy::pbr::MaterialPlugin;
use bevy::prelude::*;
use bevy::render::renderer::{RenderAdapter, RenderAdapterInfo, RenderDevice};

use crate::schedule::{GrassWindSchedule, GrassWindSystems};

use super::anchor::{FieldBladeAnchor, anchor_field_blades};
use super::build::build_fields;
use super::cameras::{FieldCamera, FieldCameras, cull_chunks_for_detail, upload_field_cameras};
use super::component::{GrassField, cover_fields};
use super::drawn::{read_field_counts, size_field_drawn};
use super::edits::{
    EditAction, GrassBrush, GrassEdit, GrassFieldEdits, apply_grass_edits, upload_field_edits,
};
use super::ground::{
    FieldGroundExtension, FieldGroundMaterial, FieldGroundOf, FieldSoil, follow_field_grounds,
    make_field_soils,
};
use super::material::{GrassFieldExtension, GrassFieldMaterial};
use super::mesh::FieldMeshes;
use super::previous::{KeepPrevious, track_previous};
use super::quality::FieldQuality;
use super::readback::{DrawnBlades, ReadDrawnBlades, follow_drawn_readers};
use super::slots::{FieldPassSettings, assign_slots};
use super::stream::{FieldStats, FieldsUnsupported, stream_chunks};
use super::trample::{FieldTrample, FieldTrampleSettings, upload_trample};
use super::winds::{FieldWinds, upload_winds};

/// Draws every [`GrassField`](super::GrassField) on the GPU. Needs
/// [`GrassWindPlugin`](crate::GrassWindPlugin) (whose schedule it runs in) and Bevy's PBR
/// rendering.
///
/// [`GrassWindPlugin`](crate::GrassWindPlugin) adds it by itself in an app that has
/// Bevy's PBR plugin (unless built [`without_fields`](crate::GrassWindPlugin::without_fields)).
/// Adding it by hand as well does no harm: only the first one added does anything.
pub struct GrassFieldPlugin;

/// Whether a [`GrassFieldPlugin`] has been built, and finished: a second one added does
/// nothing.
#[derive(Resource, Default)]
struct FieldPluginAdded {
    finished: bool,
}

impl Plugin for GrassFieldPlugin {
    fn is_unique(&self) -> bool {
        // Added by GrassWindPlugin and perhaps by the game too: the second is a no-op.
        false
    }

    fn build(&self, app: &mut App) {
        if app.world().contains_resource::<FieldPluginAdded>() {
            return;
        }
        app.init_resource::<FieldPluginAdded>();
        crate::shader::load_field_shaders(app);
        app.add_plugins(MaterialPlugin::<GrassFieldMaterial>::default())
            .add_plugins(MaterialPlugin::<FieldGroundMaterial>::default())
            .register_type::<FieldGroundExtension>()
            .register_type::<FieldGroundOf>()
            .register_type::<FieldSoil>()
            .add_message::<GrassEdit>()
            .register_type::<GrassEdit>()
            .register_type::<GrassBrush>()
            .register_type::<EditAction>()
            .register_type::<GrassFieldEdits>()
            .register_type::<ReadDrawnBlades>()
            .register_type::<DrawnBlades>()
            .register_type::<GrassFieldExtension>()
            .register_type::<GrassField>()
            .register_type::<FieldQuality>()
            .register_type::<super::horizon::FieldHorizon>()
            .register_type::<FieldTrampleSettings>()
            .register_type::<FieldStats>()
            .init_resource::<FieldStats>()
            .register_type::<FieldPassSettings>()
            .init_resource::<FieldPassSettings>()
            .init_resource::<FieldMeshes>();
        super::render::build(app);
        #[cfg(feature = "presets")]
        super::style::build(app);
    }

    fn finish(&self, app: &mut App) {
        {
            let mut added = app.world_mut().resource_mut::<FieldPluginAdded>();
            if added.finished {
                return;
            }
            added.finished = true;
        }
        // An adapter that cannot run the field pass (WebGL2) draws no field: said once.
        let world = app.world();
        if let (Some(adapter), Some(device), Some(info)) = (
            world.get_resource::<RenderAdapter>(),
            world.get_resource::<RenderDevice>(),
            world.get_resource::<RenderAdapterInfo>(),
        ) && let Some(why) = super::support::unsupported(adapter, device)
        {
            warn!(
                "GPU grass fields are not drawn on this adapter ({}): {why}. Blades posed on \
                 the CPU (Blade) still draw.",
                info.name
            );
            app.insert_resource(FieldsUnsupported(why));
        }
        let schedule = GrassWindSchedule::of(app);
        app.init_resource::<FieldWinds>()
            .init_resource::<FieldTrample>()
            .init_resource::<KeepPrevious>()
            .register_type::<FieldBladeAnchor>()
            .configure_sets(
                schedule,
                GrassFieldSystems
                    .after(GrassWindSystems::Winds)
                    .before(GrassWindSystems::Poses),
            )
            .add_systems(
                schedule,
                cover_fields
                    .in_set(GrassWindSystems::Winds)
                    .before(crate::frame::update_wind_frame),
            )
            .init_resource::<FieldCameras>()
            .register_type::<FieldCamera>()
            .add_systems(
                PostUpdate,
                (
                    (
                        super::quality::apply_camera_quality,
                        upload_field_cameras,
                        cull_chunks_for_detail,
                    )
                        .chain()
                        .after(TransformSystems::Propagate)
                        .before(VisibilitySystems::CheckVisibility),
                    (size_field_drawn, assign_slots)
                        .chain()
                        .after(VisibilitySystems::MarkNewlyHiddenEntitiesInvisible),
                    read_field_counts,
                    follow_drawn_readers,
                    (
                        super::horizon::unfog_lost_horizons,
                        super::horizon::make_horizons,
                        super::horizon::drop_lost_horizons,
                        super::horizon::follow_horizons,
                    )
                        .chain()
                        .before(TransformSystems::Propagate),
                ),
            )
            .add_systems(
                schedule,
                (
                    apply_grass_edits,
                    super::quality::apply_field_quality,
                    track_previous,
                    build_fields,
                    upload_field_edits,
                    make_field_soils,
                    follow_field_grounds,
                    stream_chunks,
                    upload_winds,
                    // Before the asset events of the frame: a trample buffer made anew
                    // reaches the render world in the frame its first writes do.
                    upload_trample.before(bevy::asset::AssetEventSystems),
                    anchor_field_blades,
                )
                    .chain()
                    .in_set(GrassFieldSystems),
            );
        #[cfg(feature = "presets")]
        app.add_systems(
            schedule,
            super::style_apply::apply_field_styles
                .before(super::quality::apply_field_quality)
                .before(build_fields)
                .in_set(GrassFieldSystems),
        );
    }
}

/// The field systems: build changed fields, spawn the chunks near the cameras, upload the tick's winds and the trample
/// cells that changed, place the [`FieldBladeAnchor`]s. After the winds of the tick, before the poses.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct GrassFieldSystems;
