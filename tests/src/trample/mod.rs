//! Trampling and cutting through the running plugin, held to docs/model.md's "Interaction"
//! section: its test vectors, random walks against the oracle crate's version of the
//! section (written from docs/model.md, not from the crates), determinism, bad input, and a
//! long session whose map returns to empty.

mod determinism;
mod refused;
mod sessions;
mod walks;

use bevy::prelude::*;
use bevy_grass_wind::prelude::*;
use bevy_grass_wind::trample::{GrassCutter, GrassTrampler, TrampleMap, TrampleSettings};

use crate::bad_input::Warnings;
use crate::common::*;

const STEP: f64 = 1.0 / 60.0;

/// A headless app on a manual clock at `t`.
fn app() -> App {
    let mut app = headless_app(STEP, GrassWindPlugin::default());
    app.insert_resource(GrassClock::Manual(0.0));
    app
}

/// Runs one tick at wind time `t`.
pub(crate) fn tick(app: &mut App, t: f64) {
    app.insert_resource(GrassClock::Manual(t));
    app.update();
}

/// Puts `entity` at (x, 0, z).
pub(crate) fn place(app: &mut App, entity: Entity, x: f32, z: f32) {
    app.world_mut()
        .entity_mut(entity)
        .insert(Transform::from_xyz(x, 0.0, z));
}

fn v3(v: Vec3) -> V3 {
    oracle_point(v)
}
