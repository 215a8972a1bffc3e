//! What a game sets on a field: the spec and its checks ([`GrassField`](super::GrassField)),
//! the look (colour patches, plants, twist, light) and its styles, how blades thin out
//! with distance, and what draws them (the material, the ribbon mesh, the ground).

pub(super) mod component;
pub(super) mod ground;
pub(super) mod horizon;
pub(super) mod look;
pub(super) mod material;
pub(super) mod mesh;
pub(super) mod quality;
#[cfg(feature = "presets")]
pub(super) mod style;
#[cfg(feature = "presets")]
pub(super) mod style_apply;
pub(super) mod thin;
pub(super) mod variety;
