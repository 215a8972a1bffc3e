//! [`GrassWindPlugin`]: the plugin, which puts its systems in the sets and the schedule of
//! [`schedule`](crate::schedule).

use bevy::ecs::schedule::{InternedScheduleLabel, ScheduleLabel};
use bevy::prelude::*;

use crate::attachments::{BladeAttachment, BladeAttachments, follow_blades};
use crate::blade::Blade;
use crate::frame::{WindCover, WindFrame, update_wind_frame};
use crate::pose::BladePose;
use crate::poses::{prepare_blades, update_poses};
use crate::schedule::{GrassWindSchedule, GrassWindSystems};
use crate::settings::{GrassClock, GrassWindSettings, Solver};
use crate::wind::Wind;

/// Adds grass that bends in the wind: [`Blade`]s get a [`BladePose`] every tick from the
/// [`Wind`]s in the world.
///
/// By default the systems run in `PostUpdate`, after transform propagation, so a pose
/// uses the blade's transform of the same frame. [`GrassWindPlugin::new`] picks another
/// schedule; the crate's other plugins (patches, presets) and the panel follow it.
///
/// With the `render` feature, in an app that already has Bevy's PBR plugin (add
/// `DefaultPlugins` first), it adds [`GrassFieldPlugin`](crate::field::GrassFieldPlugin)
/// too, so [`GrassField`](crate::field::GrassField)s draw;
/// [`without_fields`](Self::without_fields) leaves it out. Added before Bevy's PBR
/// plugin, it says so once at start-up ([`FIELDS_AFTER_RENDERER`]).
#[derive(Debug, Clone)]
pub struct GrassWindPlugin {
    schedule: InternedScheduleLabel,
    fields: bool,
}

impl Default for GrassWindPlugin {
    fn default() -> Self {
        Self::new(PostUpdate)
    }
}

impl GrassWindPlugin {
    /// The plugin, its systems in `schedule`. Outside `PostUpdate` they are still ordered
    /// after [`TransformSystems::Propagate`] where that schedule has it; elsewhere a pose
    /// uses the blade's `GlobalTransform` as last propagated.
    pub fn new(schedule: impl ScheduleLabel) -> Self {
        Self {
            schedule: schedule.intern(),
            fields: true,
        }
    }

    /// The plugin without GPU fields: it does not add
    /// [`GrassFieldPlugin`](crate::field::GrassFieldPlugin) (feature `render`), which it
    /// otherwise adds to an app that has Bevy's PBR plugin (added before this one).
    pub fn without_fields(mut self) -> Self {
        self.fields = false;
        self
    }

    /// Whether the plugin adds the GPU fields' plugin where the app can draw them.
    pub fn adds_fields(&self) -> bool {
        self.fields
    }

    /// The schedule the systems run in.
    pub fn schedule(&self) -> InternedScheduleLabel {
        self.schedule
    }
}

impl Plugin for GrassWindPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<Blade>()
            .register_type::<Wind>()
            .register_type::<BladePose>()
            .register_type::<WindCover>()
            .register_type::<BladeAttachment>()
            .register_type::<BladeAttachments>()
            .register_type::<GrassClock>()
            .register_type::<grass_wind::WindModel>()
            .register_type::<grass_wind::WindNoise>()
            .register_type::<grass_wind::NoiseLayer>()
            .register_type::<grass_wind::Influence>()
            .register_type::<grass_wind::WindRegion>()
            .register_type::<grass_wind::RegionShape>()
            .register_type::<GrassWindSettings>()
            .register_type::<Solver>()
            .insert_resource(GrassWindSchedule(self.schedule))
            .add_plugins(crate::trample::build)
            .init_resource::<GrassClock>()
            .init_resource::<GrassWindSettings>()
            .init_resource::<WindFrame>()
            .configure_sets(
                self.schedule,
                (
                    GrassWindSystems::Winds,
                    GrassWindSystems::Poses,
                    GrassWindSystems::Attachments,
                )
                    .chain()
                    .after(TransformSystems::Propagate),
            )
            .add_systems(
                self.schedule,
                (
                    (update_wind_frame, crate::trample::stamp_tramplers)
                        .chain()
                        .in_set(GrassWindSystems::Winds),
                    (prepare_blades, update_poses)
                        .chain()
                        .in_set(GrassWindSystems::Poses),
                    follow_blades.in_set(GrassWindSystems::Attachments),
                ),
            );
        #[cfg(feature = "avian")]
        crate::avian::build(app, self.schedule);
        #[cfg(feature = "rapier")]
        crate::rapier::build(app, self.schedule);
        #[cfg(feature = "render")]
        if self.fields && app.is_plugin_added::<bevy::pbr::PbrPlugin>() {
            app.add_plugins(crate::field::GrassFieldPlugin);
        }
    }

    fn finish(&self, app: &mut App) {
        // Added before Bevy's renderer, the plugin could not add the fields' plugin: said
        // once, with what to do, rather than a field that silently draws nothing.
        #[cfg(feature = "render")]
        if self.fields
            && app.is_plugin_added::<bevy::pbr::PbrPlugin>()
            && !app.is_plugin_added::<crate::field::GrassFieldPlugin>()
        {
            warn!("{}", FIELDS_AFTER_RENDERER);
        }
        // Presets load wherever assets do: the loader and `ActivePreset` come with the
        // plugin, as the styles' loader comes with the fields.
        #[cfg(feature = "presets")]
        if app.world().contains_resource::<bevy::asset::AssetServer>() {
            crate::presets::install(app);
        }
        #[cfg(not(any(feature = "render", feature = "presets")))]
        let _ = app;
    }
}

/// What [`GrassWindPlugin`] says once where it was added before Bevy's `PbrPlugin` (as
/// part of `DefaultPlugins`) and so could not add the fields' plugin.
pub const FIELDS_AFTER_RENDERER: &str = "GrassWindPlugin was added before Bevy's PbrPlugin \
    (DefaultPlugins), so it could not add GrassFieldPlugin, and no GrassField will draw: add \
    DefaultPlugins before GrassWindPlugin, or add GrassFieldPlugin after them \
    (GrassWindPlugin::default().without_fields() silences this)";
