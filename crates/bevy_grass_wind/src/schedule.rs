//! Where the plugin's systems run: the schedule [`GrassWindPlugin`](crate::GrassWindPlugin)
//! puts them in and their system sets, in a module of their own so that every other
//! module (fields, patches, presets) can order its systems against them without
//! depending on the plugin itself.

use bevy::ecs::schedule::{InternedScheduleLabel, ScheduleLabel};
use bevy::prelude::*;

/// The schedule [`GrassWindPlugin`](crate::GrassWindPlugin) runs its systems in, for the plugins that run
/// beside them (patch meshes, the panel's timing) to follow.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Eq)]
pub struct GrassWindSchedule(pub InternedScheduleLabel);

impl GrassWindSchedule {
    /// The schedule of the plugin added to `app`, or `PostUpdate`, its default, if none
    /// was added yet.
    pub fn of(app: &App) -> InternedScheduleLabel {
        app.world()
            .get_resource::<GrassWindSchedule>()
            .map_or_else(|| PostUpdate.intern(), |s| s.0)
    }
}

/// The plugin's system sets, in the order they run. All run after
/// [`TransformSystems::Propagate`].
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GrassWindSystems {
    /// Reads the clock and every [`Wind`](crate::Wind), and tabulates each wind's hashes for the tick
    /// into [`WindFrame`](crate::WindFrame).
    Winds,
    /// Takes in changed [`Blade`](crate::Blade)s (checks them, reports faults, caches their
    /// constants), then writes every [`BladePose`](crate::BladePose) that needs it, in parallel.
    Poses,
    /// Moves every [`BladeAttachment`](crate::BladeAttachment) to its point on its blade.
    Attachments,
}
