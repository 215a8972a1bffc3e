//! The panel's sections, one module each: each shows its controls in a `Ui` and
//! applies them to the `World`.

pub(crate) mod blades;
pub(crate) mod field;
pub(crate) mod paint;
pub(crate) mod plots;
pub(crate) mod presets;
pub(crate) mod stats;
pub(crate) mod time;
pub(crate) mod trample;
pub(crate) mod wind;
