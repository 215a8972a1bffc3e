//! What follows the cameras each frame, in the main world: which chunks exist near them,
//! their slots of the field's instances, each camera's detail, the room each view has
//! for its kept blades, the winds and the trample map uploaded for the GPU, and what an
//! adapter needs to draw fields at all.

pub(super) mod cameras;
pub(super) mod drawn;
pub(super) mod previous;
pub(super) mod reach;
pub(super) mod slots;
pub(super) mod stream;
pub(super) mod support;
pub(super) mod trample;
pub(super) mod winds;
