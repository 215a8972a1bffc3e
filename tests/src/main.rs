//! Integration tests across the crates, in one binary: headless apps of the plugin.

mod alloc;
mod inspector;
mod meshes;
mod plugin;
mod presets;
mod systems;
