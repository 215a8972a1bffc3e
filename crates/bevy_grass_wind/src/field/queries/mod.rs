//! The CPU's answers about drawn blades: where a field's blade is and how it is posed
//! ([`FieldBlades`](super::FieldBlades)), and a CPU twin that follows one
//! ([`FieldBladeAnchor`](super::FieldBladeAnchor)); and what a camera drew, read back
//! from the GPU ([`ReadDrawnBlades`](super::ReadDrawnBlades)).

pub(super) mod anchor;
pub(super) mod query;
pub(super) mod readback;
