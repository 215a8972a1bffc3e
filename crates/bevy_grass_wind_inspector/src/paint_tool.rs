//! The Paint tool's settings and the cursor it paints with (the Paint section, in
//! `sections::paint`, shows and uses them).

use bevy::prelude::*;
use bevy_grass_wind::field::{EditAction, GrassBrush, GrassEdit};

/// What the Paint tool does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PaintAction {
    /// Clears the grass.
    Clear,
    /// Mows it to the tool's `keep`.
    Mow,
    /// Undoes every edit.
    Restore,
}

/// The Paint tool's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaintTool {
    /// Whether pressing on the ground paints.
    pub on: bool,
    /// The brush's radius, in units.
    pub radius: f32,
    /// Its fading rim, in units (at most the radius).
    pub falloff: f32,
    /// What it does.
    pub action: PaintAction,
    /// The share of height a mow keeps.
    pub keep: f32,
}

impl Default for PaintTool {
    fn default() -> Self {
        Self {
            on: false,
            radius: 1.0,
            falloff: 0.3,
            action: PaintAction::Clear,
            keep: 0.3,
        }
    }
}

impl PaintTool {
    /// The edit this tool makes at ground point `at` on `field`.
    pub fn edit(&self, field: Entity, at: Vec3) -> GrassEdit {
        GrassEdit {
            field,
            brush: GrassBrush::Circle {
                center: at,
                radius: self.radius,
                falloff: self.falloff.min(self.radius),
            },
            action: match self.action {
                PaintAction::Clear => EditAction::Clear,
                PaintAction::Mow => EditAction::Mow { keep: self.keep },
                PaintAction::Restore => EditAction::Restore,
            },
        }
    }
}

/// Where the cursor meets the ground, and whether it presses there (the left button held,
/// egui not using the pointer): kept by [`GrassWindInspectorPlugin`](crate::GrassWindInspectorPlugin)
/// each frame from the primary window's cursor, read by the Paint tool. A game that
/// draws the panel itself ([`panel_ui`](crate::panel_ui)) without that plugin sets it
/// from its own picking.
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq)]
pub struct PaintCursor {
    /// The ground point (the plane y = 0) under the cursor, if any.
    pub ground: Option<Vec3>,
    /// Whether it is pressed there.
    pub pressed: bool,
}
