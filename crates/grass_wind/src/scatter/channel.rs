/// Across its stratum along X.
pub const X: u32 = 0;
/// Across its stratum along Z.
pub const Z: u32 = 1;
/// Kept where below the density scale.
pub const KEEP: u32 = 2;
/// The turn about its axis.
pub const YAW: u32 = 3;
/// Height.
pub const HEIGHT: u32 = 4;
/// Width.
pub const WIDTH: u32 = 5;
/// Stiffness.
pub const STIFFNESS: u32 = 6;
/// Exponent.
pub const EXPONENT: u32 = 7;
/// Shade.
pub const SHADE: u32 = 8;
/// Where in a shadow's thinning range (`bevy_grass_wind`'s `FieldShadows::Near`) its
/// shadow goes.
pub const SHADOW: u32 = 9;
/// Where in a field's LOD band and fade (`bevy_grass_wind`'s `GrassField::blade_scale`)
/// it changes level or goes.
pub const LOD: u32 = 10;
/// Whether it is dead (`bevy_grass_wind`'s `FieldDryness::dead`).
pub const DRY: u32 = 11;
/// Whether an edit that clears a share of the blades clears it ([`EditMask`](super::EditMask)).
/// (12 and 13 are `bevy_grass_wind`'s: a blade's twist and its plant.)
pub const CLEAR: u32 = super::CLEAR_CHANNEL;
