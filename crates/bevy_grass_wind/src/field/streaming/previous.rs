//! Whether the fields' instances keep the previous frame's pose
//! ([`FieldLayout::previous`](crate::field::FieldLayout::previous)): only while some view
//! needs it, so a frame with none poses and reads a blade's joints once.

use bevy::core_pipeline::prepass::MotionVectorPrepass;
use bevy::prelude::*;

use crate::field::readback::ReadDrawnBlades;
use crate::field::slots::FieldPassSettings;

/// Whether some camera needs the blades' previous pose: one with a motion-vector
/// prepass, one that reads its drawn blades back (which report it), or
/// [`FieldPassSettings::keep_previous`]. Every field is built again when it changes.
#[derive(Resource, Default, Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct KeepPrevious(pub bool);

/// The cameras that need the previous pose.
type MotionCameras<'w, 's> = Query<
    'w,
    's,
    (),
    (
        With<Camera>,
        Or<(With<MotionVectorPrepass>, With<ReadDrawnBlades>)>,
    ),
>;

/// Sets [`KeepPrevious`] from the cameras and the settings, marking it changed only when
/// it changes. Before the fields are built.
pub(crate) fn track_previous(
    motion: MotionCameras,
    settings: Option<Res<FieldPassSettings>>,
    mut keep: ResMut<KeepPrevious>,
) {
    let wants = !motion.is_empty() || settings.is_some_and(|s| s.keep_previous);
    keep.set_if_neq(KeepPrevious(wants));
}
