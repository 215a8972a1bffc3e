//! Dry tips and dead blades, read back from the field's own shader: the colour
//! `field_vertex` gives every joint of every blade is the CPU's
//! [`GrassField::blade_color`] times the blade's shade.

use bevy::prelude::*;
use bevy_grass_wind::field::{FieldDryness, FieldLayout, GrassField};

use super::Gpu;

#[test]
fn dry_tips_and_dead_blades_are_coloured_as_the_cpu_says() {
    let Some(gpu) =
        Gpu::for_test("gpu::colors::dry_tips_and_dead_blades_are_coloured_as_the_cpu_says")
    else {
        return;
    };
    let dryness = [
        FieldDryness::default(),
        FieldDryness {
            tips: 0.4,
            dead: 0.2,
            ..FieldDryness::default()
        },
        // Refused: reported, and drawn with no dry grass.
        FieldDryness {
            tips: f32::NAN,
            dead: 0.5,
            ..FieldDryness::default()
        },
    ];
    let (app, fields) = super::row_app(
        dryness
            .into_iter()
            .enumerate()
            .map(|(i, dryness)| GrassField {
                dryness,
                ..super::small_field(40 + i as u64, 5)
            })
            .collect(),
    );
    for field in fields {
        let world = app.world();
        let spec = world.get::<GrassField>(field).expect("a field").clone();
        let blades = world.get::<FieldLayout>(field).expect("built").blades();
        let drawn = gpu.field_joints(&app, field);
        let n = spec.spec.segments as usize;
        let tip_green = spec.tip_color.to_linear().to_vec4();
        let (mut worst, mut dead, mut dry_tips) = (0.0f32, 0, 0);
        for (id, blade) in &blades {
            let got = drawn.colors(*id);
            for (j, got) in got.iter().enumerate().take(n + 1) {
                let s = j as f32 / n as f32;
                let want = spec.blade_color(*id, s)
                    * Vec4::new(blade.shade, blade.shade, blade.shade, 1.0);
                let error = (*got - want).abs().max_element();
                worst = worst.max(error);
                assert!(
                    error <= 1e-5,
                    "{:?} blade {id:?} joint {j}: shader {got}, CPU {want}",
                    spec.dryness
                );
            }
            let root = spec.blade_color(*id, 0.0);
            if root != spec.root_color.to_linear().to_vec4() {
                dead += 1;
            } else if spec.blade_color(*id, 1.0) != tip_green {
                dry_tips += 1;
            }
        }
        eprintln!(
            "{:?}: {} blades, worst colour {worst:e}, {dead} dead, {dry_tips} with dry tips",
            spec.dryness,
            blades.len()
        );
        let share = dead as f32 / blades.len() as f32;
        if spec.dryness.dead == 0.2 {
            assert!((0.15..0.25).contains(&share), "{share} dead");
            assert_eq!(
                dead + dry_tips,
                blades.len(),
                "every living blade's tip is dry"
            );
        } else {
            assert_eq!((dead, dry_tips), (0, 0), "no dry grass");
        }
    }
}
