//! Integration tests across the crates, in one binary: headless apps of the plugin.

mod alloc;
mod avian;
mod bad_input;
mod beside_inspector;
mod common;
mod examples;
mod field;
mod field_cull;
mod field_render;
mod field_shadows;
mod field_stream;
mod gpu;
mod gpu_trample;
mod hardening;
mod inspector;
mod meshes;
mod oracle_cases;
mod panel;
mod panel_style;
mod panel_trample;
mod plugin;
mod presets;
mod styles;
mod systems;
mod trample;
