//! Shared set-up for the benchmarks: blades laid out the same way in every area.

use grass_wind::{BladeShape, Influence};

/// `count` blades of `segments` segments, heights 0.5–1.5, varied stiffness.
pub fn shapes(count: usize, segments: u32) -> Vec<BladeShape> {
    (0..count)
        .map(|i| {
            let h = 0.5 + (i % 101) as f32 / 100.0;
            let k = 0.5 + (i % 7) as f32 / 14.0;
            BladeShape::from_parts(h, segments, Influence::Linear, k)
                .expect("the benchmark's blades are valid")
        })
        .collect()
}

pub mod nodes {
    //! The design a user of a scene-graph engine builds first: one entity per segment,
    //! each a child of the one below, with the wind's angle set on every segment's local
    //! `Transform` and the engine's transform propagation doing the rest. The `layouts`
    //! bench measures it against this crate's `BladePose`.

    use std::f32::consts::FRAC_PI_2;
    use std::time::Duration;

    use bevy::prelude::*;
    use bevy::time::TimeUpdateStrategy;
    use grass_wind::WindNoise;

    /// One segment entity: its index's share of the angle.
    #[derive(Component)]
    pub struct SegmentNode {
        /// (π/2) · Influence(i/N) for this segment.
        coefficient: f32,
        /// The same for the segment below (0 for the first).
        below: f32,
    }

    fn bend_segments(time: Res<Time>, mut nodes: Query<(&SegmentNode, &mut Transform)>) {
        let omega = WindNoise::default().omega(time.elapsed_secs_f64()) as f32;
        nodes.par_iter_mut().for_each(|(node, mut transform)| {
            let alpha = (node.coefficient * omega).clamp(-FRAC_PI_2, FRAC_PI_2);
            let below = (node.below * omega).clamp(-FRAC_PI_2, FRAC_PI_2);
            // A local rotation relative to the segment below; bending toward +X turns
            // +Y about −Z.
            transform.rotation = Quat::from_rotation_z(-(alpha - below));
        });
    }

    /// A headless app with `blades` blades of `segments` segment entities each, in a grid.
    pub fn node_app(blades: usize, segments: u32) -> App {
        let mut app = App::new();
        app.add_plugins((MinimalPlugins, TransformPlugin))
            .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
                1.0 / 60.0,
            )))
            .add_systems(Update, bend_segments);
        let side = (blades as f64).sqrt().ceil().max(1.0) as usize;
        let length = 1.0 / segments as f32;
        for b in 0..blades {
            let (x, z) = ((b % side) as f32 * 0.1, (b / side) as f32 * 0.1);
            let mut parent = app.world_mut().spawn(Transform::from_xyz(x, 0.0, z)).id();
            let mut below = 0.0;
            for i in 1..=segments {
                let coefficient = FRAC_PI_2 * i as f32 / segments as f32;
                let offset = if i == 1 { 0.0 } else { length };
                parent = app
                    .world_mut()
                    .spawn((
                        SegmentNode { coefficient, below },
                        Transform::from_xyz(0.0, offset, 0.0),
                        ChildOf(parent),
                    ))
                    .id();
                below = coefficient;
            }
        }
        app.finish();
        app.cleanup();
        app
    }
}
