//! [`GrassPatchPlugin`] and its system set.

use bevy::prelude::*;

use crate::schedule::{GrassWindSchedule, GrassWindSystems};

use super::components::{BladeLook, GrassPatch, InPatch, PatchBlades};
use super::mesh::{create_patch_mesh, write_patch_meshes};

/// Draws every [`GrassPatch`]'s blades. Needs [`GrassWindPlugin`](crate::GrassWindPlugin)
/// (whose schedule it runs in) and Bevy's PBR rendering.
pub struct GrassPatchPlugin;

impl Plugin for GrassPatchPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<GrassPatch>()
            .register_type::<BladeLook>()
            .register_type::<InPatch>()
            .register_type::<PatchBlades>()
            .add_observer(create_patch_mesh);
    }

    fn finish(&self, app: &mut App) {
        // In `finish`, so the grass plugin's schedule is known whatever the order the
        // plugins were added in.
        let schedule = GrassWindSchedule::of(app);
        app.configure_sets(
            schedule,
            GrassPatchSystems.after(GrassWindSystems::Attachments),
        )
        .add_systems(schedule, write_patch_meshes.in_set(GrassPatchSystems));
    }
}

/// The patch system: after the poses and attachments of the tick.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct GrassPatchSystems;
