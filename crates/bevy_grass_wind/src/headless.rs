//! Not API: a headless app of the plugin with a grid of blades, what `grass-wind bench` and the
//! benchmarks run, so that what they measure is what a game runs.

use std::time::Duration;

use bevy::app::{TaskPoolOptions, TaskPoolPlugin};
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;

use crate::blade::Blade;
use crate::plugin::GrassWindPlugin;
use crate::settings::{GrassWindSettings, Solver};
use crate::wind::Wind;

/// How to build a [`grid_app`].
#[derive(Debug, Clone, PartialEq)]
pub struct GridOptions {
    /// How many blades, laid out in a square grid 0.1 apart.
    pub blades: usize,
    /// Segments per blade.
    pub segments: u32,
    /// Threads of the compute pool, which runs the parallel pose updates (`None`:
    /// Bevy's default share of the machine's cores). With 1, poses are updated on the
    /// calling thread alone.
    pub threads: Option<usize>,
    /// The solver.
    pub solver: Solver,
    /// Seconds of virtual time per update.
    pub step: f64,
}

impl Default for GridOptions {
    fn default() -> Self {
        Self {
            blades: 10_000,
            segments: 8,
            threads: None,
            solver: Solver::Fast,
            step: 1.0 / 60.0,
        }
    }
}

/// `MinimalPlugins` (with `threads` workers), `TransformPlugin` and [`GrassWindPlugin`],
/// the default [`Wind`], and `blades` blades of height 1 in a grid, time stepped by hand.
/// The app is finished and ready for `update()`.
pub fn grid_app(options: &GridOptions) -> App {
    let pool = match options.threads {
        Some(n) => {
            let mut options = TaskPoolOptions::default();
            options.compute.min_threads = n.max(1);
            options.compute.max_threads = n.max(1);
            options.min_total_threads = n.max(1) + 2;
            options.max_total_threads = n.max(1) + 2;
            TaskPoolPlugin {
                task_pool_options: options,
            }
        }
        None => TaskPoolPlugin::default(),
    };
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins.set(pool),
        TransformPlugin,
        GrassWindPlugin::default(),
    ))
    .insert_resource(GrassWindSettings {
        solver: options.solver,
    })
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
        options.step,
    )));
    app.world_mut().spawn(Wind::default());
    let side = (options.blades as f64).sqrt().ceil().max(1.0) as usize;
    let blades: Vec<_> = (0..options.blades)
        .map(|i| {
            let (x, z) = ((i % side) as f32 * 0.1, (i / side) as f32 * 0.1);
            (
                Blade::new(1.0, options.segments),
                Transform::from_xyz(x, 0.0, z),
            )
        })
        .collect();
    app.world_mut().spawn_batch(blades);
    app.finish();
    app.cleanup();
    app
}
