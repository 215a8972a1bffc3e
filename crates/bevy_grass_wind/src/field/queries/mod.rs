//! The CPU's answers about drawn blades: where a field's blade is and how it is posed
//! ([`GrassFields`](super::GrassFields)), and a CPU twin that follows one
//! ([`FieldBladeAnchor`](super::FieldBladeAnchor)).

pub(super) mod anchor;
pub(super) mod query;
