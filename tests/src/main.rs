//! Integration tests across the crates, in one binary: headless apps of the plugin.

mod alloc;
mod field;
mod field_render;
mod gpu;
mod inspector;
mod meshes;
mod plugin;
mod presets;
mod systems;
