//! The look of a field's blades, read back from the field's own shader: colour patches,
//! flowers and seed heads (their colours and their ribbons' widths), twist and rounded
//! normals are what the CPU's [`GrassField::blade_color`], `ribbon_half_width`,
//! `blade_twist` and `light.rounding` say, blade by blade and joint by joint.

use bevy::prelude::*;
use bevy_grass_wind::field::{
    FieldHues, FieldLayout, FieldLight, FieldPlant, FieldPlants, GrassField,
};
use bevy_grass_wind::grass_wind::scatter::{FieldClumps, FieldVariation};

use super::Gpu;

/// Clumps, patches of height and width, colour patches, twist, flowers, seed heads and
/// rounded normals all at once.
fn dressed(seed: u64) -> GrassField {
    let mut field = super::small_field(seed, 6);
    field.spec.clumps = Some(FieldClumps {
        size: 0.8,
        pull: 0.5,
    });
    field.spec.variation = Some(FieldVariation {
        size: 2.0,
        height: 0.3,
        shade: 0.2,
        width: 0.5,
        bare: 0.1,
    });
    GrassField {
        twist: 1.2,
        hues: Some(FieldHues {
            color: Color::srgb(0.2, 0.3, 0.9),
            size: 3.0,
            amount: 0.8,
            // Grass tips take half the turn flower heads take.
            grass: 0.5,
        }),
        plants: FieldPlants {
            flowers: 0.15,
            seed_heads: 0.2,
            flower_size: 0.06,
            ..FieldPlants::default()
        },
        light: FieldLight {
            rounding: 0.5,
            ..FieldLight::default()
        },
        ..field
    }
}

#[test]
fn colour_patches_plants_twist_and_rounding_are_drawn_as_the_cpu_says() {
    let Some(gpu) = Gpu::for_test(
        "gpu::look::colour_patches_plants_twist_and_rounding_are_drawn_as_the_cpu_says",
    ) else {
        return;
    };
    let refused = GrassField {
        // Refused: reported, and the whole look drawn as none.
        twist: f32::NAN,
        ..dressed(61)
    };
    let (app, fields) = super::row_app(vec![dressed(60), refused, super::small_field(62, 4)]);
    for (k, field) in fields.into_iter().enumerate() {
        let world = app.world();
        let spec = world.get::<GrassField>(field).expect("a field").clone();
        let look = spec.validate_look().is_ok();
        assert_eq!(look, k != 1, "field {k}: its look is checked");
        let blades = world.get::<FieldLayout>(field).expect("built").blades();
        let drawn = gpu.field_joints(&app, field);
        let n = spec.spec.segments as usize;
        let rounding = if look { spec.light.rounding } else { 0.0 };
        let (mut worst_color, mut worst_width, mut worst_turn) = (0.0f32, 0.0f32, 0.0f32);
        let mut plants = [0usize; 3];
        let mut twisted = 0;
        let mut hued = 0;
        for (id, blade) in &blades {
            let plant = spec.blade_plant(*id);
            plants[plant as usize] += 1;
            let joints = drawn.joints(*id).expect("drawn");
            let colors = drawn.colors(*id);
            let edges = drawn.edges(*id);
            let x_axis = blade.rotation() * Vec3::X;
            let twist = spec.blade_twist(*id);
            if twist.abs() > 0.3 {
                twisted += 1;
            }
            let plain_tip = GrassField {
                hues: None,
                ..spec.clone()
            }
            .blade_color(*id, 1.0);
            if (spec.blade_color(*id, 1.0) - plain_tip).abs().max_element() > 0.02 {
                hued += 1;
            }
            for j in 0..=n {
                let s = j as f32 / n as f32;
                let want = spec.blade_color(*id, s)
                    * Vec4::new(blade.shade, blade.shade, blade.shade, 1.0);
                let error = (colors[j] - want).abs().max_element();
                worst_color = worst_color.max(error);
                assert!(
                    error <= 1e-5,
                    "field {k}, {plant:?} {id:?} joint {j}: shader {}, CPU {want}",
                    colors[j]
                );
                // The ribbon's half width, at full width (seen from its own root).
                let edge = edges[j].xyz();
                let half = spec.ribbon_half_width(*id, blade.width, s);
                let error = (edge.length() - half).abs();
                worst_width = worst_width.max(error / blade.width);
                // Within a few steps of f32 at the vertices' coordinates.
                let ulps = 4.0 * f32::EPSILON * (blade.root.abs().max_element() + 1.0);
                assert!(
                    error <= 1e-5 * half + ulps,
                    "field {k}, {plant:?} {id:?} joint {j}: half width {}, CPU {half}",
                    edge.length()
                );
                // The normals of its two edges turned apart by twice the rounding.
                let dot = edges[j].w;
                assert!(
                    (dot - (2.0 * rounding).cos()).abs() <= 1e-4,
                    "field {k}, {id:?} joint {j}: normals' dot {dot}, rounding {rounding}"
                );
                // A flower's head: its last joint but one drawn a head's length below
                // the tip, along the tip's direction (so the twist is seen on the stem).
                let head = plant == FieldPlant::Flower && n >= 2 && j + 2 >= n;
                if head && j + 1 == n {
                    let long = joints[n].distance(joints[n - 1]);
                    let want = spec.plants.flower_size.min(blade.height / n as f32);
                    assert!(
                        (long - want).abs() <= 1e-5 + ulps,
                        "field {k}, flower {id:?}: head {long} long, CPU {want}"
                    );
                }
                if head {
                    continue;
                }
                // Turned about the spine by its share of the blade's twist, from the
                // ribbon's direction untwisted (the X axis, square to the spine).
                let before = if j > 0 {
                    joints[j] - joints[j - 1]
                } else {
                    Vec3::ZERO
                };
                let after = if j < n {
                    joints[j + 1] - joints[j]
                } else {
                    Vec3::ZERO
                };
                let along = (before + after).normalize();
                let flat = (x_axis - along * x_axis.dot(along)).normalize();
                let e = edge.normalize();
                assert!(
                    e.dot(along).abs() <= 1e-3,
                    "the edge is square to the spine"
                );
                let turn = flat.cross(e).dot(along).atan2(flat.dot(e));
                let error = (turn - twist * s).abs();
                worst_turn = worst_turn.max(error);
                // The vertices' rounding, seen across the ribbon's half width.
                assert!(
                    error <= 2e-4 + 4.0 * ulps / half,
                    "field {k}, {id:?} joint {j}: turned {turn}, CPU {}",
                    twist * s
                );
            }
        }
        eprintln!(
            "field {k}: {} blades ({} grass, {} flowers, {} seed heads), {twisted} twisted \
             over 0.3 rad, {hued} tips turned by the colour patches; worst colour \
             {worst_color:e}, half width {worst_width:e} of the width, turn {worst_turn:e} rad",
            blades.len(),
            plants[0],
            plants[1],
            plants[2]
        );
        let share = |c: usize| c as f32 / blades.len() as f32;
        if k == 0 {
            assert!((0.1..0.2).contains(&share(plants[FieldPlant::Flower as usize])));
            assert!((0.15..0.25).contains(&share(plants[FieldPlant::SeedHead as usize])));
            assert!(share(twisted) > 0.5, "{twisted} twisted");
            assert!(share(hued) > 0.2, "{hued} hued");
        } else {
            assert_eq!(plants[0], blades.len(), "field {k}: all grass");
            assert_eq!((twisted, hued), (0, 0), "field {k}: plain");
        }
    }
}
